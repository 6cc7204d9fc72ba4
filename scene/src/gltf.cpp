// load_gltf: file reading and GLB framing, the tinygltf parse, then the node hierarchy
// (instances, cameras, lights). Meshes and materials live in gltf_mesh.cpp / gltf_material.cpp.
#include "hm/scene/gltf.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <memory>
#include <set>

#include <dlfcn.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "file_io.h"
#include "hm/scene/animation.h"
#include "gltf_internal.h"
#include "gltf_json_patch.h"

namespace hm::scene {
namespace {

using gltf_detail::Context;
using gltf_detail::GltfNode;
using gltf_detail::GltfNodes;
using gltf_detail::label;
using gltf_detail::NodeArray;

constexpr auto kSupportedExtensions = std::to_array<std::string_view>(
    {"KHR_mesh_quantization", "KHR_draco_mesh_compression", "KHR_materials_emissive_strength", "KHR_texture_transform",
     "KHR_lights_punctual", "KHR_materials_ior", "KHR_materials_specular", "KHR_materials_unlit", "KHR_materials_clearcoat",
     "KHR_materials_sheen", "KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_dispersion", "KHR_materials_iridescence",
     "KHR_materials_anisotropy", "KHR_materials_diffuse_transmission", "KHR_materials_volume_scatter",
     // Decided at load (docs/gltf-extensions.md): converted or resolved before the renderer sees the scene.
     "KHR_materials_pbrSpecularGlossiness", "EXT_mesh_gpu_instancing", "KHR_node_visibility", "KHR_materials_variants", "EXT_texture_webp",
     "EXT_meshopt_compression", "KHR_meshopt_compression",
     // Animated through scene::evaluate (animation.h): node, material, light and camera properties.
     "KHR_animation_pointer"});

constexpr uint32_t kGlbMagic = 0x46546C67;      // "glTF"
constexpr uint32_t kGlbJsonChunk = 0x4E4F534A;  // "JSON"
constexpr uint32_t kGlbBinChunk = 0x004E4942;   // "BIN\0"
constexpr size_t kGlbHeaderBytes = 12;
constexpr size_t kGlbChunkHeaderBytes = 8;

uint32_t read_u32(std::span<const uint8_t> b, size_t offset) {
    uint32_t v;
    std::memcpy(&v, b.data() + offset, 4);
    return v;  // GLB is little-endian, as is every platform we build for
}

// tinygltf trusts some GLB chunk lengths it reads (it lets a BIN chunk end 8 bytes past the
// file), so the framing is validated here first and only a well-formed container reaches it.
// Returns the length to hand to tinygltf.
size_t validate_glb(const std::string& file, std::span<const uint8_t> b) {
    auto fail = [&](const std::string& what) { throw LoadError(file + ": " + what); };
    if (b.size() < kGlbHeaderBytes + kGlbChunkHeaderBytes) {
        fail("truncated GLB: the file has " + std::to_string(b.size()) + " bytes, fewer than the 20-byte header and JSON chunk header");
    }
    if (read_u32(b, 4) != 2) fail("GLB version " + std::to_string(read_u32(b, 4)) + " is not supported (2 is)");
    const uint64_t length = read_u32(b, 8);
    if (length > b.size()) {
        fail("truncated GLB: the header declares " + std::to_string(length) + " bytes but the file has " + std::to_string(b.size()));
    }
    const uint64_t json_length = read_u32(b, 12);
    if (read_u32(b, 16) != kGlbJsonChunk) fail("invalid GLB: the first chunk is not JSON");
    const uint64_t json_end = kGlbHeaderBytes + kGlbChunkHeaderBytes + json_length;
    if (json_length == 0 || json_end > length) {
        fail("truncated GLB: the JSON chunk claims " + std::to_string(json_length) + " bytes but only " + std::to_string(length - 20) +
             " follow its header");
    }
    if (json_end < length) {
        if (json_end + kGlbChunkHeaderBytes > length) {
            fail("truncated GLB: " + std::to_string(length - json_end) + " bytes after the JSON chunk, too few for a chunk header");
        }
        const uint64_t bin_length = read_u32(b, size_t(json_end));
        if (read_u32(b, size_t(json_end) + 4) == kGlbBinChunk && json_end + kGlbChunkHeaderBytes + bin_length > length) {
            fail("truncated GLB: the BIN chunk claims " + std::to_string(bin_length) + " bytes but only " +
                 std::to_string(length - json_end - kGlbChunkHeaderBytes) + " follow its header");
        }
    }
    return size_t(length);
}

// tinygltf's JSON parser recurses once per nesting level and overflows the stack near 20,000
// levels (a 40 KB file). Nesting is measured here first, in one linear pass that skips strings.
constexpr int kMaxJsonDepth = 128;

void check_json_depth(const std::string& file, std::string_view json) {
    int depth = 0;
    gltf_detail::scan_json_outside_strings(json, 0, [&](char c, size_t i) {
        if (c == '[' || c == '{') {
            if (++depth > kMaxJsonDepth) {
                throw LoadError(file + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels (at byte " +
                                std::to_string(i) + "); refused before parsing");
            }
        } else if (c == ']' || c == '}') {
            --depth;
        }
        return true;
    });
}

// State the tinygltf callbacks share with load_gltf.
struct CallbackState {
    std::vector<std::string> missing_files;
    uint64_t budget = kDefaultMemoryBudget;  // LoadOptions::memory_budget
    uint64_t read = 0;                       // bytes of external files read so far
};

// Not tinygltf::FileExists: it opens the file, and opening a FIFO blocks until a writer comes.
bool file_exists_recording(const std::string& abs_filename, void* user) {
    std::error_code ec;
    const bool found = std::filesystem::exists(abs_filename, ec);
    if (!found) static_cast<CallbackState*>(user)->missing_files.push_back(abs_filename);
    return found;
}

std::string expand_file_path(const std::string& path, void*) { return path; }

// Through detail::read_file, not tinygltf::ReadWholeFile: a uri that names a directory ("" or
// ".") or a device made tinygltf's reader trust a size it could not know (a fuzzer found a
// directory's tellg() turned into an allocation of 2^63 bytes).
bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    try {
        // External buffers and images count against the memory budget as they are read: a
        // small .gltf naming one large file many times must not read it many times over.
        auto& state = *static_cast<CallbackState*>(user);
        std::error_code ec;
        const uint64_t size = std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : 0;
        if (size > state.budget || state.read > state.budget - size)
            throw LoadError(path + ": reading it would bring the external files to " + std::to_string((state.read + size) >> 20) +
                            " MiB, over the memory budget of " + std::to_string(state.budget >> 20) + " MiB (--memory-budget)");
        *out = detail::read_file(path);
        state.read += out->size();
        return true;
    } catch (const LoadError& e) {
        if (err) *err += std::string(e.what()) + "\n";
        return false;
    }
}

bool write_whole_file(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err = "hm::scene never writes files";
    return false;
}

// Keeps encoded bytes instead of decoding: decoding happens in gltf_material.cpp, after size
// checks, and only for images a material uses. bufferView images are left empty here because
// tinygltf hands them over without checking the view's range; they are read through the
// checked buffer_view_bytes later.
bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes, int size,
                        void*) {
    image->as_is = true;
    if (image->bufferView < 0 && bytes && size > 0) image->image.assign(bytes, bytes + size);
    return true;
}

// "node 'Name'" or "node 3".
std::string node_label(const Context& ctx, int index) { return label("node", index, ctx.nodes->name_of((*ctx.nodes)[size_t(index)])); }

// The node's local transform as Scene keeps it (matrix, or TRS for animation to replace).
Node convert_node(const Context& ctx, const GltfNode& node, int index) {
    const std::string who = node_label(ctx, index);
    auto check = [&](std::span<const double> v, size_t n, const char* field) {
        if (!v.empty() && v.size() != n) {
            ctx.fail(who + " has " + std::to_string(v.size()) + " values in " + field + "; " + std::to_string(n) + " are required");
        }
        for (double d : v) {
            if (!std::isfinite(d)) ctx.fail(who + " has a NaN or Inf in " + field);
            // Within float's range (converted below); the message is made only for a failure.
            if (!(std::fabs(d) <= double(std::numeric_limits<float>::max()))) (void)ctx.to_float(d, who + " " + field);
        }
    };
    const GltfNodes& nodes = *ctx.nodes;
    const std::span<const double> matrix = nodes.array(node, NodeArray::Matrix), translation = nodes.array(node, NodeArray::Translation),
                                  rotation = nodes.array(node, NodeArray::Rotation), scale = nodes.array(node, NodeArray::Scale),
                                  weights = nodes.array(node, NodeArray::Weights);
    check(matrix, 16, "matrix");
    check(translation, 3, "translation");
    check(rotation, 4, "rotation");
    check(scale, 3, "scale");
    Node out;
    out.name = nodes.name_of(node);
    out.mesh = node.mesh;
    out.skin = node.skin;
    const std::span<const int> children = nodes.children_of(node);
    out.children.assign(children.begin(), children.end());
    for (double w : weights) out.weights.push_back(ctx.to_float(w, who + " weights"));
    if (!matrix.empty()) {
        out.has_matrix = true;
        for (int i = 0; i < 16; ++i) glm::value_ptr(out.matrix)[i] = float(matrix[size_t(i)]);  // column-major, like glTF
        return out;
    }
    if (!translation.empty()) out.translation = glm::vec3(translation[0], translation[1], translation[2]);
    if (!rotation.empty()) {
        // glTF stores x, y, z, w; glm's constructor takes w first.
        const glm::quat q{float(rotation[3]), float(rotation[0]), float(rotation[1]), float(rotation[2])};
        const float len = glm::length(q);
        if (len < 1e-6f) ctx.fail(who + " has a zero-length rotation quaternion");
        out.rotation = q / len;
    }
    if (!scale.empty()) out.scale = glm::vec3(scale[0], scale[1], scale[2]);
    return out;
}

// Parents must form disjoint trees: checked over all nodes (not only the default scene's) so a
// cycle anywhere is reported instead of looping or being silently unreachable.
std::vector<int> check_hierarchy(const Context& ctx) {
    const GltfNodes& nodes = *ctx.nodes;
    std::vector<int> parent(nodes.size(), -1);
    for (size_t i = 0; i < nodes.size(); ++i) {
        for (int child : nodes.children_of(nodes[i])) {
            if (child < 0 || size_t(child) >= nodes.size()) {
                ctx.fail(node_label(ctx, int(i)) + " has child " + std::to_string(child) + " but the file has " +
                         std::to_string(nodes.size()) + " nodes (index out of range)");
            }
            if (size_t(child) == i) ctx.fail(node_label(ctx, int(i)) + " is its own child (cycle)");
            if (parent[size_t(child)] != -1) {
                ctx.fail(node_label(ctx, child) + " has two parents (nodes " + std::to_string(parent[size_t(child)]) + " and " +
                         std::to_string(i) + "); the node hierarchy must be a set of trees");
            }
            parent[size_t(child)] = int(i);
        }
    }
    // With at most one parent each, a cycle is a parent chain that returns to itself. Each node's
    // chain is walked only until it meets a node already known to reach a root, so the whole
    // check is linear (walking every chain to its end took 10 s for a 100,000-node chain).
    enum : uint8_t { kUnseen, kOnPath, kRooted };
    std::vector<uint8_t> state(nodes.size(), kUnseen);
    std::vector<size_t> path;
    for (size_t i = 0; i < nodes.size(); ++i) {
        path.clear();
        int p = int(i);
        while (p != -1 && state[size_t(p)] == kUnseen) {
            state[size_t(p)] = kOnPath;
            path.push_back(size_t(p));
            p = parent[size_t(p)];
        }
        if (p != -1 && state[size_t(p)] == kOnPath) {
            ctx.fail(node_label(ctx, p) + " is its own ancestor (node cycle)");
        }
        for (size_t n : path) state[n] = kRooted;
    }
    return parent;
}

void place_camera(const Context& ctx, int index, const glm::mat4& world, int node) {
    const auto& cams = ctx.model->cameras;
    if (index < 0 || size_t(index) >= cams.size()) {
        ctx.fail("a node refers to camera " + std::to_string(index) + " but the file has " + std::to_string(cams.size()) +
                 " cameras (index out of range)");
    }
    const tinygltf::Camera& src = cams[size_t(index)];
    Camera cam;
    cam.name = src.name;
    cam.node = node;
    cam.gltf_camera = index;
    // The view matrix is inverse(world); scale in the camera's node would scale the view.
    cam.world = without_scale(world);
    if (src.type == "perspective") {
        cam.perspective = true;
        cam.yfov = ctx.to_float(src.perspective.yfov, label("camera", index, src.name) + " perspective.yfov");
        cam.aspect = ctx.to_float(src.perspective.aspectRatio, label("camera", index, src.name) + " perspective.aspectRatio");
        cam.znear = ctx.to_float(src.perspective.znear, label("camera", index, src.name) + " perspective.znear");
        cam.zfar = ctx.to_float(src.perspective.zfar, label("camera", index, src.name) + " perspective.zfar");
        if (!(cam.yfov > 0.0f) || !(cam.znear > 0.0f) || cam.zfar < 0.0f || (cam.zfar != 0.0f && cam.zfar <= cam.znear)) {
            ctx.fail(label("camera", index, src.name) + " has invalid perspective parameters (yfov " + std::to_string(cam.yfov) +
                     ", znear " + std::to_string(cam.znear) + ", zfar " + std::to_string(cam.zfar) + ")");
        }
    } else if (src.type == "orthographic") {
        cam.perspective = false;
        cam.xmag = ctx.to_float(src.orthographic.xmag, label("camera", index, src.name) + " orthographic.xmag");
        cam.ymag = ctx.to_float(src.orthographic.ymag, label("camera", index, src.name) + " orthographic.ymag");
        cam.znear = ctx.to_float(src.orthographic.znear, label("camera", index, src.name) + " orthographic.znear");
        cam.zfar = ctx.to_float(src.orthographic.zfar, label("camera", index, src.name) + " orthographic.zfar");
        if (cam.xmag == 0.0f || cam.ymag == 0.0f || cam.znear < 0.0f || !(cam.zfar > cam.znear)) {
            ctx.fail(label("camera", index, src.name) + " has invalid orthographic parameters");
        }
    } else {
        ctx.fail(label("camera", index, src.name) + " has type '" + src.type + "'; perspective or orthographic is required");
    }
    ctx.scene->cameras.push_back(cam);
}

void place_light(const Context& ctx, int index, const glm::mat4& world, int node, bool visible) {
    const auto& lights = ctx.model->lights;
    if (index < 0 || size_t(index) >= lights.size()) {
        ctx.fail("a node refers to KHR_lights_punctual light " + std::to_string(index) + " but the file has " +
                 std::to_string(lights.size()) + " lights (index out of range)");
    }
    const tinygltf::Light& src = lights[size_t(index)];
    const std::string who = label("light", index, src.name);
    glm::vec3 color(1.0f);
    if (!src.color.empty()) {
        if (src.color.size() != 3) ctx.fail(who + " color must have 3 components");
        color = glm::vec3(src.color[0], src.color[1], src.color[2]);
    }
    // Lights shine down their node's local -Z.
    const glm::vec3 dir = light_direction(world);
    if (src.type == "directional") {
        DirectionalLight light;
        light.node = node;
        light.gltf_light = index;
        light.direction = dir;
        light.color = color;
        light.intensity = ctx.to_float(src.intensity, "light " + std::to_string(index) + " intensity");
        light.visible = visible;
        ctx.scene->directional_lights.push_back(light);
        return;
    }
    PunctualLight light;
    light.name = src.name;
    light.node = node;
    light.gltf_light = index;
    light.position = glm::vec3(world[3]);
    light.direction = dir;
    light.color = color;
    light.intensity = ctx.to_float(src.intensity, "light " + std::to_string(index) + " intensity");
    light.range = ctx.to_float(src.range, "light " + std::to_string(index) + " range");
    light.visible = visible;
    if (src.type == "point") {
        light.type = PunctualLightType::Point;
    } else if (src.type == "spot") {
        light.type = PunctualLightType::Spot;
        light.inner_cone = ctx.to_float(src.spot.innerConeAngle, "light " + std::to_string(index) + " spot.innerConeAngle");
        light.outer_cone = ctx.to_float(src.spot.outerConeAngle, "light " + std::to_string(index) + " spot.outerConeAngle");
    } else {
        ctx.fail(who + " has type '" + src.type + "'; directional, point or spot is required");
    }
    ctx.scene->punctual_lights.push_back(light);
}

// EXT_mesh_gpu_instancing: one transform per instance, Translation * Rotation * Scale from the
// TRANSLATION (VEC3 float), ROTATION (VEC4 float or normalized BYTE / SHORT) and SCALE (VEC3
// float) accessors, all of one count, as the text requires. Empty: the node has no extension.
std::vector<glm::mat4> instance_transforms(const Context& ctx, const GltfNode& node, int index) {
    const tinygltf::ExtensionMap& extensions = ctx.nodes->extensions_of(node);
    auto ext = extensions.find("EXT_mesh_gpu_instancing");
    if (ext == extensions.end()) return {};
    const std::string who = node_label(ctx, index) + " EXT_mesh_gpu_instancing";
    // tinygltf drops an empty "attributes" object: missing and empty read the same.
    if (!ext->second.IsObject() || !ext->second.Has("attributes"))
        ctx.fail(who + " has no attributes (none of TRANSLATION, ROTATION, SCALE)");
    const tinygltf::Value& attributes = ext->second.Get("attributes");
    if (!attributes.IsObject()) ctx.fail(who + " attributes is not a JSON object");
    struct Attribute {
        const char* name;
        int components;
        gltf_detail::AttributeRules rules;
        std::vector<float> values;
        bool present = false;
    };
    using gltf_detail::AttributeRules;
    Attribute attrs[3] = {{"TRANSLATION", 3, AttributeRules::Float, {}},
                          {"ROTATION", 4, AttributeRules::Direction, {}},  // float, or normalized signed byte / short
                          {"SCALE", 3, AttributeRules::Float, {}}};
    size_t count = 0;
    const char* first = nullptr;
    int accessors[3] = {-1, -1, -1};
    for (int k = 0; k < 3; ++k) {
        Attribute& a = attrs[k];
        if (!attributes.Has(a.name)) continue;
        const std::string what = who + " " + a.name;
        accessors[k] = ctx.to_index(attributes.Get(a.name), what + " accessor");
        const size_t n = gltf_detail::accessor_count(ctx, accessors[k], what);
        if (first && n != count) {
            ctx.fail(what + " has " + std::to_string(n) + " elements but " + first + " has " + std::to_string(count) +
                     "; every attribute must have the same count");
        }
        count = n;
        first = a.name;
    }
    if (!first) ctx.fail(who + " has none of TRANSLATION, ROTATION, SCALE");
    if (count == 0) ctx.fail(who + " " + first + " has count 0");
    // Each element is an instance, charged with the others by charge_nodes before any is made.
    for (int k = 0; k < 3; ++k) {
        if (accessors[k] < 0) continue;
        attrs[k].values =
            gltf_detail::read_float_accessor(ctx, accessors[k], attrs[k].components, attrs[k].rules, who + " " + attrs[k].name);
        attrs[k].present = true;
    }
    std::vector<glm::mat4> out(count);
    for (size_t i = 0; i < count; ++i) {
        glm::vec3 t(0.0f), sc(1.0f);
        glm::quat r(1.0f, 0.0f, 0.0f, 0.0f);
        if (attrs[0].present) t = glm::make_vec3(&attrs[0].values[i * 3]);
        if (attrs[1].present) {
            const float* q = &attrs[1].values[i * 4];
            r = glm::quat(q[3], q[0], q[1], q[2]);  // glTF: x, y, z, w
            const float len = glm::length(r);
            if (len < 1e-6f) ctx.fail(who + " ROTATION " + std::to_string(i) + " is a zero-length quaternion");
            r = r / len;
        }
        if (attrs[2].present) sc = glm::make_vec3(&attrs[2].values[i * 3]);
        out[i] = glm::translate(glm::mat4(1.0f), t) * glm::mat4_cast(r) * glm::scale(glm::mat4(1.0f), sc);
    }
    return out;
}

// KHR_node_visibility's `visible` (default true).
bool node_visibility(const Context& ctx, const GltfNode& node, int index) {
    const tinygltf::ExtensionMap& extensions = ctx.nodes->extensions_of(node);
    auto ext = extensions.find("KHR_node_visibility");
    if (ext == extensions.end()) return true;
    const std::string who = node_label(ctx, index) + " KHR_node_visibility";
    if (!ext->second.IsObject()) ctx.fail(who + " is not a JSON object");
    if (!ext->second.Has("visible")) return true;
    const tinygltf::Value& v = ext->second.Get("visible");
    if (!v.IsBool()) ctx.fail(who + " visible is not a boolean (true or false)");
    return v.Get<bool>();
}

// The nodes whose KHR_node_visibility a KHR_animation_pointer channel animates (read from the
// raw channels: convert_animations, which checks them, runs after the nodes are converted).
std::vector<bool> visibility_animated(const tinygltf::Model& m, size_t nodes) {
    std::vector<bool> out(nodes, false);
    const std::string head = "/nodes/", tail = "/extensions/KHR_node_visibility/visible";
    for (const auto& a : m.animations)
        for (const auto& c : a.channels) {
            auto ext = c.target_extensions.find("KHR_animation_pointer");
            if (c.target_path != "pointer" || ext == c.target_extensions.end() || !ext->second.Has("pointer") ||
                !ext->second.Get("pointer").IsString())
                continue;
            const std::string& p = ext->second.Get("pointer").Get<std::string>();
            if (p.size() <= head.size() + tail.size() || p.compare(0, head.size(), head) != 0 ||
                p.compare(p.size() - tail.size(), tail.size(), tail) != 0)
                continue;
            const std::string digits = p.substr(head.size(), p.size() - head.size() - tail.size());
            if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
            const size_t n = std::stoul(digits);
            if (n < out.size()) out[n] = true;
        }
    return out;
}

// How many instances a mesh node makes: one, or its EXT_mesh_gpu_instancing count (the first
// attribute's; instance_transforms checks the rest). 0 where the extension names no attribute
// (instance_transforms then fails).
uint64_t node_instance_count(const Context& ctx, const GltfNode& node, int index) {
    const tinygltf::ExtensionMap& extensions = ctx.nodes->extensions_of(node);
    auto ext = extensions.find("EXT_mesh_gpu_instancing");
    if (ext == extensions.end()) return 1;
    if (!ext->second.IsObject() || !ext->second.Has("attributes") || !ext->second.Get("attributes").IsObject()) return 0;
    const tinygltf::Value& attributes = ext->second.Get("attributes");
    const std::string who = node_label(ctx, index) + " EXT_mesh_gpu_instancing";
    for (const char* name : {"TRANSLATION", "ROTATION", "SCALE"}) {
        if (!attributes.Has(name)) continue;
        const std::string what = who + " " + name;
        return gltf_detail::accessor_count(ctx, ctx.to_index(attributes.Get(name), what + " accessor"), what);
    }
    return 0;
}

// Charges what the file's nodes and instances cost, on the CPU and in the renderer's GPU
// buffers (render_cost in scene.h), part by part, before any of it is made: a file that asks
// for more than the budget is refused naming the part, its bytes and the budget. Mesh nodes
// outside the default scene and hidden ones count too (an upper bound). Returns the mesh
// instances charged.
uint64_t charge_nodes(const Context& ctx) {
    namespace rc = render_cost;
    const tinygltf::Model& m = *ctx.model;
    const std::vector<Mesh>& meshes = ctx.scene->meshes;
    const std::vector<Material>& materials = ctx.scene->materials;
    std::vector<uint64_t> per_mesh(meshes.size(), 0);  // instances of each mesh
    uint64_t instances = 0, deformed_vertices = 0, deformed = 0, point = 0, spot = 0;
    bool directional = false;
    const GltfNodes& nodes = *ctx.nodes;
    for (size_t i = 0; i < nodes.size(); ++i) {
        const GltfNode& node = nodes[i];
        const tinygltf::ExtensionMap& extensions = nodes.extensions_of(node);
        if (auto ext = extensions.find("KHR_lights_punctual"); ext != extensions.end() && ext->second.Has("light")) {
            const tinygltf::Value& v = ext->second.Get("light");
            const double l = v.IsNumber() ? v.GetNumberAsDouble() : -1.0;
            if (l >= 0.0 && l < double(m.lights.size())) {
                const std::string& type = m.lights[size_t(l)].type;
                directional = directional || type == "directional";
                point += type == "point" ? 1 : 0;
                spot += type == "spot" ? 1 : 0;
            }
        }
        if (node.mesh < 0 || size_t(node.mesh) >= meshes.size()) continue;  // a bad index fails in convert_nodes
        const uint64_t n = node_instance_count(ctx, node, int(i));
        per_mesh[size_t(node.mesh)] += n;
        instances += n;
        const Mesh& mesh = meshes[size_t(node.mesh)];
        bool morphed = false;
        uint64_t vertices = 0;
        for (const Primitive& p : mesh.primitives) {
            morphed = morphed || !p.targets.empty();
            vertices += p.vertices.size();
        }
        if (node.skin >= 0 || morphed) {
            deformed += n;
            deformed_vertices += n * vertices;
        }
    }
    // The renderer's records: one per (instance, primitive). Clusters of GPU culling: at most
    // kCullClusterSize instances of one draw each; a primitive's instances are at most two draws
    // (mirrored or not), a BLEND or transmissive material's one draw per instance.
    uint64_t records = 0, clusters = 0;
    for (size_t k = 0; k < meshes.size(); ++k) {
        const uint64_t n = per_mesh[k];
        if (n == 0) continue;
        for (const Primitive& p : meshes[k].primitives) {
            records += n;
            const bool one_per_instance = p.material >= 0 && size_t(p.material) < materials.size() &&
                                          (materials[size_t(p.material)].alpha_mode == AlphaMode::Blend ||
                                           (materials[size_t(p.material)].ext.used & MaterialExtensions::kTransmission) != 0u);
            clusters += one_per_instance ? n : (n + rc::kCullClusterSize - 1) / rc::kCullClusterSize + 1;
        }
    }
    const uint64_t views = 1 + (directional ? rc::kCascadeViews : 0) + std::min<uint64_t>(6 * point + spot, rc::kPunctualShadowLayers);
    const auto each = [](uint64_t count, const char* what, uint64_t bytes) {
        return std::to_string(count) + " " + what + " of " + std::to_string(bytes) + " bytes";
    };
    ctx.charge(uint64_t(nodes.size()) * sizeof(Node), "the file's nodes: " + each(nodes.size(), "nodes", sizeof(Node)));
    ctx.charge(instances * sizeof(Instance), "the scene's instances: " + each(instances, "mesh instances", sizeof(Instance)));
    ctx.charge(records * rc::kInstanceRecord,
               "the renderer's instance buffer: " + each(records, "records (one per instance and primitive)", rc::kInstanceRecord) +
                   " (GPUInstanceData)");
    ctx.charge(records * rc::kInstanceCpu, "the renderer's CPU lists of the instances: " + each(records, "records", rc::kInstanceCpu) +
                                               " (sort item, staging record, culling bounds)");
    const uint64_t cull = records * (rc::kCullBox + views * rc::kCullSlot) +
                          clusters * (rc::kCullCluster + rc::kCullBox + views * rc::kDrawRecord) + views * rc::kCullCounters;
    ctx.charge(cull, "GPU culling's buffers for " + std::to_string(views) + " views: " + each(records, "boxes", rc::kCullBox) + ", " +
                         each(views * records, "visible-list slots", rc::kCullSlot) + ", " +
                         each(clusters, "clusters and their union boxes", rc::kCullCluster + rc::kCullBox) + ", " +
                         each(views * clusters, "indirect draw records", rc::kDrawRecord) + ", " +
                         each(views, "per-view counters", rc::kCullCounters));
    if (deformed)
        ctx.charge(deformed_vertices * sizeof(Vertex),
                   "the posed vertices of " + std::to_string(deformed) +
                       " skinned or morphed instances (a copy of their mesh each): " + each(deformed_vertices, "vertices", sizeof(Vertex)));
    return instances;
}

void convert_nodes(const Context& ctx) {
    const tinygltf::Model& m = *ctx.model;
    const GltfNodes& nodes = *ctx.nodes;
    const std::vector<int> parent = check_hierarchy(ctx);
    const uint64_t instances = charge_nodes(ctx);
    detail::reserve_huge(ctx.scene->nodes, nodes.size());
    detail::reserve_huge(ctx.scene->instances, size_t(instances));  // within the budget: charged above
    for (size_t i = 0; i < nodes.size(); ++i) {
        ctx.scene->nodes.push_back(convert_node(ctx, nodes[i], int(i)));
        ctx.scene->nodes.back().parent = parent[i];
    }
    std::vector<int> roots;
    int scene_index = m.defaultScene >= 0 ? m.defaultScene : (nodes.scenes.empty() ? -1 : 0);
    if (scene_index >= int(nodes.scenes.size())) {
        ctx.fail("default scene " + std::to_string(scene_index) + " is out of range (the file has " + std::to_string(nodes.scenes.size()) +
                 " scenes)");
    }
    if (scene_index >= 0) {
        const gltf_detail::GltfScene& s = nodes.scenes[size_t(scene_index)];
        ctx.scene->name = s.name;
        for (int n : s.nodes) {
            if (n < 0 || size_t(n) >= nodes.size()) {
                ctx.fail(label("scene", scene_index, s.name) + " refers to node " + std::to_string(n) + " but the file has " +
                         std::to_string(nodes.size()) + " nodes (index out of range)");
            }
            if (parent[size_t(n)] != -1) {
                ctx.fail(label("scene", scene_index, s.name) + " lists node " + std::to_string(n) +
                         " as a root, but it is a child of node " + std::to_string(parent[size_t(n)]));
            }
            roots.push_back(n);
        }
    } else {
        for (size_t i = 0; i < nodes.size(); ++i) {
            if (parent[i] == -1) roots.push_back(int(i));
        }
    }

    // Iterative so a deep (but acyclic) hierarchy cannot exhaust the stack.
    struct Pending {
        int index;
        glm::mat4 parent_world;
        bool parent_visible;  // KHR_node_visibility: every ancestor is visible
        bool parent_kept;     // no ancestor is hidden for good (hidden, and its visibility not animated)
    };
    const std::vector<bool> animated_visibility = visibility_animated(m, nodes.size());
    std::vector<Pending> stack;
    std::vector<bool> visited(nodes.size(), false);
    // One root at a time (the order of pushing them all, reversed, without a stack entry per
    // root: 10^6 root nodes made a 76 MB stack).
    for (size_t r = 0; r < roots.size(); ++r) {
        stack.push_back({roots[r], glm::mat4(1.0f), true, true});
        while (!stack.empty()) {
            const auto [index, parent_world, parent_visible, parent_kept] = stack.back();
            stack.pop_back();
            if (visited[size_t(index)]) {
                ctx.fail(node_label(ctx, index) + " is reached twice from the scene roots");
            }
            visited[size_t(index)] = true;
            const GltfNode& node = nodes[size_t(index)];
            const std::span<const int> children = nodes.children_of(node);
            const tinygltf::ExtensionMap& extensions = nodes.extensions_of(node);
            Node& kept = ctx.scene->nodes[size_t(index)];
            const glm::mat4 world = parent_world * local_matrix(kept);
            kept.world = world;
            kept.in_scene = true;
            kept.visible = node_visibility(ctx, node, index);
            // The text: a node is visible only if it and all its parents are; a hidden node's
            // meshes and lights are not rendered, its cameras are unaffected.
            const bool visible = parent_visible && kept.visible;
            // A hidden subtree whose visibility an animation may turn on keeps its instances and
            // lights, hidden (evaluate() shows them); one hidden for good makes none.
            const bool keep = parent_kept && (kept.visible || animated_visibility[size_t(index)]);
            if (!keep) {
                // Checked as for a visible node, so hiding a node never hides a broken reference.
                if (node.mesh >= 0 && size_t(node.mesh) >= ctx.scene->meshes.size()) {
                    ctx.fail(node_label(ctx, index) + " refers to mesh " + std::to_string(node.mesh) + " but the file has " +
                             std::to_string(ctx.scene->meshes.size()) + " meshes (index out of range)");
                }
                if (node.camera >= 0) place_camera(ctx, node.camera, world, index);
                for (auto c = children.rbegin(); c != children.rend(); ++c) stack.push_back({*c, world, false, false});
                continue;
            }
            if (node.mesh >= 0) {
                if (size_t(node.mesh) >= ctx.scene->meshes.size()) {
                    ctx.fail(node_label(ctx, index) + " refers to mesh " + std::to_string(node.mesh) + " but the file has " +
                             std::to_string(ctx.scene->meshes.size()) + " meshes (index out of range)");
                }
                const Mesh& mesh = ctx.scene->meshes[size_t(node.mesh)];
                const size_t targets = mesh.primitives.empty() ? 0 : mesh.primitives[0].targets.size();
                if (kept.weights.empty()) kept.weights = mesh.weights;
                if (!kept.weights.empty() && kept.weights.size() != targets) {
                    ctx.fail(node_label(ctx, index) + " has " + std::to_string(kept.weights.size()) + " morph weights but its " +
                             label("mesh", node.mesh, mesh.name) + " has " + std::to_string(targets) + " morph targets");
                }
                if (kept.weights.empty()) kept.weights.assign(targets, 0.0f);
                const std::vector<glm::mat4> transforms = instance_transforms(ctx, node, index);
                if (transforms.empty()) {
                    ctx.scene->instances.push_back(Instance{node.mesh, world, index, node.skin, kept.weights, glm::mat4(1.0f), visible});
                } else {
                    // The text: the mesh is drawn once per instance and not on its own.
                    for (const glm::mat4& t : transforms)
                        ctx.scene->instances.push_back(Instance{node.mesh, world * t, index, node.skin, kept.weights, t, visible});
                }
            } else if (extensions.count("EXT_mesh_gpu_instancing")) {
                ctx.warn(node_label(ctx, index) + " has EXT_mesh_gpu_instancing but no mesh; the text defines nothing for it, ignored");
            }
            if (node.camera >= 0) place_camera(ctx, node.camera, world, index);
            if (auto ext = extensions.find("KHR_lights_punctual"); ext != extensions.end()) {
                if (!ext->second.Has("light") || !ext->second.Get("light").IsNumber()) {
                    ctx.fail(node_label(ctx, index) + " has KHR_lights_punctual without a light index");
                }
                place_light(ctx, ctx.to_index(ext->second.Get("light"), node_label(ctx, index) + " KHR_lights_punctual light"), world,
                            index, visible);
            }
            for (auto c = children.rbegin(); c != children.rend(); ++c) stack.push_back({*c, world, visible, true});
        }
    }
}

// KHR_materials_variants: the file's variant names into Scene::variants, and the index of the
// one LoadOptions names (absent from the file: an error listing those it has).
void select_variant(Context& ctx, const std::string& wanted) {
    const tinygltf::Model& m = *ctx.model;
    if (auto ext = m.extensions.find("KHR_materials_variants"); ext != m.extensions.end()) {
        const std::string who = "KHR_materials_variants";
        if (!ext->second.IsObject() || !ext->second.Has("variants") || !ext->second.Get("variants").IsArray())
            ctx.fail(who + " has no variants array");
        const tinygltf::Value& vs = ext->second.Get("variants");
        for (size_t i = 0; i < vs.ArrayLen(); ++i) {
            const tinygltf::Value& v = vs.Get(int(i));
            if (!v.IsObject() || !v.Has("name") || !v.Get("name").IsString())
                ctx.fail(who + " variant " + std::to_string(i) + " has no name (a string is required)");
            ctx.scene->variants.push_back(v.Get("name").Get<std::string>());
        }
    }
    const std::vector<std::string>& names = ctx.scene->variants;
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "'" : ", '") + n + "'";
    if (!wanted.empty()) {
        for (size_t i = 0; i < names.size() && ctx.variant < 0; ++i) {
            if (names[i] == wanted) ctx.variant = int(i);
        }
        if (ctx.variant < 0) {
            ctx.fail("has no material variant '" + wanted + "' (" +
                     (names.empty() ? std::string("the file has no KHR_materials_variants") : "its variants: " + list) + ")");
        }
    } else if (!names.empty()) {
        ctx.warn("has material variants " + list + "; the default materials are shown (hm_render --variant NAME)");
    }
}

// Debian's libdraco exports its own, layout-incompatible tinygltf. If a binary links it
// shared (or in the wrong order), tinygltf calls land there and silently corrupt memory; turn
// that into a clear error instead. See scene/CMakeLists.txt.
void check_tinygltf_binding(const std::string& file) {
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&tinygltf::FileExists), &info) == 0 || info.dli_fname == nullptr) return;
    const std::string library = std::filesystem::path(info.dli_fname).filename().string();
    if (library.find("tinygltf") == std::string::npos) {
        throw LoadError(file + ": cannot parse glTF: tinygltf symbols resolve to " + library +
                        " instead of libtinygltf (libdraco bundles an incompatible tinygltf); "
                        "link hm_scene's draco::draco_static after TinyGLTF and never libdraco.so");
    }
}

// Removes the elements of the arrays read_nodes read from `text` (the JSON starting at byte
// `at`), keeping their brackets. `aligned` (GLB): only whole 4-byte words are removed, the rest
// of each array becomes spaces, so the chunks stay aligned. Returns the bytes removed.
template <class Text>
size_t empty_arrays(Text& text, size_t at, const gltf_detail::ReadNodes& read, bool aligned) {
    size_t removed = 0;
    for (auto a = read.arrays.rbegin(); a != read.arrays.rend(); ++a) {  // from the back: earlier offsets stay valid
        const size_t from = at + a->begin + 1, n = a->end - a->begin - 2, cut = aligned ? n & ~size_t(3) : n;
        text.erase(text.begin() + std::ptrdiff_t(from), text.begin() + std::ptrdiff_t(from + cut));
        std::fill(text.begin() + std::ptrdiff_t(from), text.begin() + std::ptrdiff_t(from + n - cut), ' ');
        removed += cut;
    }
    return removed;
}

// Returns freed heap pages to the system after a large file's parse (glibc keeps them otherwise).
void trim_heap(size_t file_bytes) {
#if defined(__GLIBC__)
    if (file_bytes >= (size_t(8) << 20)) malloc_trim(0);
#else
    (void)file_bytes;
#endif
}

}  // namespace

bool is_supported_gltf_extension(std::string_view name) {
    for (std::string_view s : kSupportedExtensions) {
        if (s == name) return true;
    }
    return false;
}

namespace {
Scene load_bytes(std::span<const uint8_t> bytes, const std::filesystem::path& path, const LoadOptions& options,
                 std::vector<uint8_t>* owned);
}

Scene load_gltf(const std::filesystem::path& path, const LoadOptions& options) {
    std::vector<uint8_t> bytes = detail::read_file(path);  // "<path>: file not found"
    return load_bytes(bytes, path, options, &bytes);       // frees the file once parsed
}

Scene load_gltf_from_memory(std::span<const uint8_t> bytes, const std::filesystem::path& path, const LoadOptions& options) {
    return load_bytes(bytes, path, options, nullptr);
}

namespace {
// `owned`: the vector `bytes` views, when the loader may free it once tinygltf has parsed it
// (tinygltf copies what it keeps; nothing after the parse reads the file's bytes).
Scene load_bytes(std::span<const uint8_t> bytes, const std::filesystem::path& path, const LoadOptions& options,
                 std::vector<uint8_t>* owned) {
    const std::string file = path.filename().string();
    const bool is_glb = bytes.size() >= 4 && read_u32(bytes, 0) == kGlbMagic;
    std::string ext = path.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".glb" && !is_glb) {
        throw LoadError(file + ": not a GLB file (the first 4 bytes are not 'glTF'; truncated or mislabelled?)");
    }

    check_tinygltf_binding(file);
    CallbackState state;
    state.budget = options.memory_budget;
    tinygltf::TinyGLTF parser;
    parser.SetFsCallbacks(tinygltf::FsCallbacks{&file_exists_recording, &expand_file_path, &read_whole_file, &write_whole_file, &state});
    parser.SetImageLoader(&keep_encoded_image, nullptr);
    auto model_owner = std::make_unique<tinygltf::Model>();  // freed once converted (see the end)
    tinygltf::Model& model = *model_owner;
    std::string err, warn;
    const std::string base_dir = path.parent_path().string();
    bool ok = false;
    std::vector<gltf_detail::NonObjectExtension> non_objects;
    const size_t file_bytes = bytes.size();
    // The nodes and scenes, read here unless read_nodes declines the document (then tinygltf
    // reads them). tinygltf gets the document with those arrays empty: `owned` bytes are edited
    // in place, other bytes are copied first.
    std::optional<gltf_detail::ReadNodes> read;
    const auto has_arrays = [&] {
        if (read)
            for (const auto& a : read->arrays)
                if (a.end - a.begin > 2) return true;
        return false;
    };
    // Both containers' JSON: the nesting check, the scans that need the raw text, tinygltf's
    // patch (nullopt: none needed) and the node reader over what tinygltf will parse.
    const auto prepare = [&](std::string_view json) {
        check_json_depth(file, json);
        non_objects = gltf_detail::non_object_material_extensions(json);
        std::optional<std::string> patched = gltf_detail::patch_for_tinygltf(json, is_glb);
        read = gltf_detail::read_nodes(patched ? std::string_view(*patched) : json);
        return patched;
    };
    // The arrays the reader took, emptied in the patched copy (made from `json` if none yet).
    const auto empty_in_copy = [&](std::optional<std::string>& patched, std::string_view json) {
        if (!patched) patched = std::string(json);
        empty_arrays(*patched, 0, *read, false);
    };
    // tinygltf reports most problems through `err`, but some inputs make it throw (a fuzzer
    // found std::out_of_range from a vector::at inside LoadFromString): every exception from the
    // parse becomes a LoadError that names the file.
    try {
        if (is_glb) {
            size_t length = validate_glb(file, bytes);
            const size_t json_length = read_u32(bytes, 12);
            const size_t json_end = kGlbHeaderBytes + kGlbChunkHeaderBytes + json_length;
            const std::string_view json(reinterpret_cast<const char*>(bytes.data()) + 20, json_length);
            std::optional<std::string> patched = prepare(json);
            if (has_arrays() && !patched && owned) {
                // In place, keeping the chunks 4-byte aligned; the header's lengths follow.
                const size_t cut = empty_arrays(*owned, 20, *read, true);
                length -= cut;
                const uint32_t total = uint32_t(length), chunk = uint32_t(json_length - cut);
                std::memcpy(owned->data() + 8, &total, 4);
                std::memcpy(owned->data() + 12, &chunk, 4);
                bytes = *owned;
            } else if (has_arrays()) {
                empty_in_copy(patched, json);
            }
            if (patched) {
                // Re-frame the GLB around the rewritten JSON; the BIN chunk is copied unchanged.
                while (patched->size() % 4) *patched += ' ';
                std::vector<uint8_t> glb;
                glb.reserve(20 + patched->size() + (length - json_end));
                glb.insert(glb.end(), bytes.begin(), bytes.begin() + 20);
                glb.insert(glb.end(), patched->begin(), patched->end());
                glb.insert(glb.end(), bytes.begin() + std::ptrdiff_t(json_end), bytes.begin() + std::ptrdiff_t(length));
                const uint32_t total = uint32_t(glb.size()), chunk = uint32_t(patched->size());
                std::memcpy(glb.data() + 8, &total, 4);
                std::memcpy(glb.data() + 12, &chunk, 4);
                ok = parser.LoadBinaryFromMemory(&model, &err, &warn, glb.data(), total, base_dir);
            } else {
                ok = parser.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), unsigned(length), base_dir);
            }
        } else {
            const std::string_view json(reinterpret_cast<const char*>(bytes.data()), bytes.size());
            std::optional<std::string> patched = prepare(json);
            if (has_arrays() && !patched && owned) {
                empty_arrays(*owned, 0, *read, false);
                bytes = *owned;
            } else if (has_arrays()) {
                empty_in_copy(patched, json);
            }
            const std::string_view text =
                patched ? std::string_view(*patched) : std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
            ok = parser.LoadASCIIFromString(&model, &err, &warn, text.data(), unsigned(text.size()), base_dir);
        }
    } catch (const LoadError&) {
        throw;
    } catch (const std::exception& e) {
        throw LoadError(file + ": the glTF parser (tinygltf) failed on malformed content: " + e.what());
    }
    if (owned) {
        bytes = {};
        std::vector<uint8_t>().swap(*owned);
    }
    trim_heap(file_bytes);  // tinygltf's JSON tree is freed by now
    auto trim = [](std::string s) {
        while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
        for (char& c : s)
            if (c == '\n') c = ';';
        return s;
    };
    if (!ok) {
        if (!state.missing_files.empty()) {
            throw LoadError(file + ": missing external file '" + std::filesystem::path(state.missing_files.front()).filename().string() +
                            "' (not found at " + state.missing_files.front() + ")");
        }
        const std::string reason = trim(err.empty() ? warn : err);
        throw LoadError(file + ": invalid glTF" + (is_glb ? " binary" : " JSON") + ": " +
                        (reason.empty() ? "tinygltf gave no reason" : reason));
    }

    for (const std::string& required : model.extensionsRequired) {
        if (!is_supported_gltf_extension(required)) {
            std::string supported;
            for (std::string_view s : kSupportedExtensions) supported += (supported.empty() ? "" : ", ") + std::string(s);
            throw LoadError(file + ": requires extension " + required + ", which is not supported (supported: " + supported + ")");
        }
    }

    GltfNodes nodes = read ? std::move(read->nodes) : gltf_detail::nodes_from_tinygltf(model);
    read.reset();
    Scene scene;
    Context ctx{file, path.parent_path(), &model, &nodes, &scene};
    ctx.memory_budget = options.memory_budget;
    for (const std::string& used : model.extensionsUsed) {
        if (!is_supported_gltf_extension(used)) ctx.warn("optional extension " + used + " is ignored");
    }
    // glTF 2.0: an extension's value is a JSON object. tinygltf drops any other value unseen; an
    // extension we render cannot be rendered from it (an error), one we ignore stays ignored.
    for (const gltf_detail::NonObjectExtension& n : non_objects) {
        const std::string who = label("material", int(n.material), n.material_name) + " " + n.extension;
        if (is_supported_gltf_extension(n.extension)) ctx.fail(who + " is not a JSON object (an extension's value must be one)");
        ctx.warn(who + " is not a JSON object (an extension's value must be one); ignored");
    }
    select_variant(ctx, options.variant);
    gltf_detail::convert_materials(ctx);
    gltf_detail::convert_meshes(ctx);
    convert_nodes(ctx);
    gltf_detail::convert_skins(ctx);
    gltf_detail::convert_animations(ctx);
    // convert_nodes placed everything in the rest pose; skins still need their joint matrices
    // (one more pass over the nodes, only for a skinned file: a 100,000-node chain is a test).
    if (!scene.skins.empty()) evaluate(scene, -1, 0.0f);
    if (scene.name.empty()) scene.name = path.stem().string();
    // The parsed document is no longer needed: free it before the caller allocates more (for
    // 10^6 nodes tinygltf's nodes are ~500 MB), and hand the heap's free pages back to the
    // system (their many small blocks, the parser's JSON tree among them, would otherwise stay
    // resident, and the renderer's large buffers are new mappings that never reuse them).
    ctx.model = nullptr;
    ctx.nodes = nullptr;
    model_owner.reset();
    nodes = {};
    trim_heap(file_bytes);
    compute_bounds(scene);
    return scene;
}
}  // namespace

}  // namespace hm::scene
