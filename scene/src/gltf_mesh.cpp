// glTF meshes to hm::scene primitives: attribute gathering (plain accessors or Draco), topology
// conversion, and the spec-required fix-ups (flat normals, tangents).
#include <cmath>
#include <map>
#include <optional>

#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>

#include "gltf_internal.h"
#include "hm/scene/geometry.h"

namespace hm::scene::gltf_detail {
namespace {

// Attribute data of one primitive before it is interleaved into Vertex.
struct Attributes {
    size_t count = 0;
    std::vector<float> position, normal, tangent, uv0, uv1, color;
    std::vector<float> joints0, joints1, weights0, weights1;
    int color_components = 4;
    std::optional<std::vector<uint32_t>> indices;
};

std::vector<float> read_draco_attribute(const Context& ctx, const draco::Mesh& mesh, int unique_id, int components,
                                        const std::string& who) {
    const draco::PointAttribute* attr = mesh.GetAttributeByUniqueId(uint32_t(unique_id));
    if (!attr) {
        ctx.fail(who + ": the Draco data has no attribute with id " + std::to_string(unique_id));
    }
    if (attr->num_components() < components) {
        ctx.fail(who + ": the Draco attribute has " + std::to_string(attr->num_components()) + " components; " +
                 std::to_string(components) + " are required");
    }
    std::vector<float> out(size_t(mesh.num_points()) * size_t(components));
    for (uint32_t p = 0; p < mesh.num_points(); ++p) {
        const draco::AttributeValueIndex value = attr->mapped_index(draco::PointIndex(p));
        if (value.value() >= attr->size() || !attr->ConvertValue<float>(value, int8_t(components), &out[size_t(p) * size_t(components)])) {
            ctx.fail(who + ": Draco attribute value for point " + std::to_string(p) + " is invalid");
        }
    }
    for (size_t i = 0; i < out.size(); ++i) {
        if (!std::isfinite(out[i])) ctx.fail(who + ": vertex " + std::to_string(i / size_t(components)) + " is NaN or Inf (not finite)");
    }
    return out;
}

// KHR_draco_mesh_compression: decode the bufferView once; attributes listed in the extension
// come from it, the rest (if any) from ordinary accessors.
std::unique_ptr<draco::Mesh> decode_draco(const Context& ctx, const tinygltf::Value& ext, const std::string& who) {
    if (!ext.IsObject() || !ext.Has("bufferView") || !ext.Get("bufferView").IsNumber()) {
        ctx.fail(who + ": KHR_draco_mesh_compression has no bufferView");
    }
    const std::span<const uint8_t> bytes =
        buffer_view_bytes(ctx, ctx.to_index(ext.Get("bufferView"), who + " KHR_draco_mesh_compression bufferView"), who + " Draco data");
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    draco::Decoder decoder;
    auto result = decoder.DecodeMeshFromBuffer(&buffer);
    if (!result.ok()) {
        ctx.fail(who + ": cannot decode Draco data (KHR_draco_mesh_compression): " + result.status().error_msg_string());
    }
    return std::move(result).value();
}

Attributes gather(const Context& ctx, const tinygltf::Primitive& prim, const std::string& who) {
    Attributes a;
    std::unique_ptr<draco::Mesh> draco_mesh;
    std::map<std::string, int> draco_ids;
    if (auto it = prim.extensions.find("KHR_draco_mesh_compression"); it != prim.extensions.end()) {
        draco_mesh = decode_draco(ctx, it->second, who);
        if (it->second.Has("attributes") && it->second.Get("attributes").IsObject()) {
            const tinygltf::Value& attrs = it->second.Get("attributes");
            for (const std::string& key : attrs.Keys()) {
                if (attrs.Get(key).IsNumber()) draco_ids[key] = ctx.to_index(attrs.Get(key), who + " Draco attribute " + key);
            }
        }
        a.count = draco_mesh->num_points();
        std::vector<uint32_t> indices;
        indices.reserve(size_t(draco_mesh->num_faces()) * 3);
        for (draco::FaceIndex f(0); f < draco_mesh->num_faces(); ++f) {
            for (const draco::PointIndex& p : draco_mesh->face(f)) {
                if (p.value() >= a.count) ctx.fail(who + ": Draco face index out of range");
                indices.push_back(p.value());
            }
        }
        a.indices = std::move(indices);
    }

    auto find = [&](const char* name) -> int {
        auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? -1 : it->second;
    };
    auto read = [&](const char* name, int comps, AttributeRules rules) -> std::vector<float> {
        const std::string what = std::string(name) + " of " + who;
        if (draco_mesh && draco_ids.count(name)) {
            return read_draco_attribute(ctx, *draco_mesh, draco_ids[name], comps, what);
        }
        const int acc = find(name);
        if (acc < 0) return {};
        std::vector<float> v = read_float_accessor(ctx, acc, comps, rules, what);
        if (a.count != 0 && v.size() / size_t(comps) != a.count) {
            ctx.fail(what + " has " + std::to_string(v.size() / size_t(comps)) + " elements but POSITION has " + std::to_string(a.count));
        }
        return v;
    };

    if (find("POSITION") < 0 && !draco_ids.count("POSITION")) ctx.fail(who + " has no POSITION attribute");
    a.position = read("POSITION", 3, AttributeRules::Position);
    if (a.count == 0) a.count = a.position.size() / 3;
    a.normal = read("NORMAL", 3, AttributeRules::Direction);
    a.tangent = read("TANGENT", 4, AttributeRules::Direction);
    a.uv0 = read("TEXCOORD_0", 2, AttributeRules::Texcoord);
    a.uv1 = read("TEXCOORD_1", 2, AttributeRules::Texcoord);
    if (const int acc = find("COLOR_0"); acc >= 0 || draco_ids.count("COLOR_0")) {
        if (draco_mesh && draco_ids.count("COLOR_0")) {
            const auto* attr = draco_mesh->GetAttributeByUniqueId(uint32_t(draco_ids["COLOR_0"]));
            a.color_components = attr ? std::min<int>(4, attr->num_components()) : 4;
        } else {
            a.color_components = accessor_components(ctx, acc, "COLOR_0 of " + who);
        }
        if (a.color_components != 3 && a.color_components != 4) {
            ctx.fail("COLOR_0 of " + who + " must be VEC3 or VEC4");
        }
        a.color = read("COLOR_0", a.color_components, AttributeRules::Color);
    }
    a.joints0 = read("JOINTS_0", 4, AttributeRules::Joints);
    a.weights0 = read("WEIGHTS_0", 4, AttributeRules::Color);
    a.joints1 = read("JOINTS_1", 4, AttributeRules::Joints);
    a.weights1 = read("WEIGHTS_1", 4, AttributeRules::Color);
    for (int set = 0; set < 2; ++set) {
        const bool j = !(set ? a.joints1 : a.joints0).empty(), w = !(set ? a.weights1 : a.weights0).empty();
        if (j != w)
            ctx.fail(who + " has " + (j ? "JOINTS_" : "WEIGHTS_") + std::to_string(set) + " without " + (j ? "WEIGHTS_" : "JOINTS_") +
                     std::to_string(set));
    }
    if (!a.joints1.empty() && a.joints0.empty()) ctx.fail(who + " has JOINTS_1 without JOINTS_0");
    for (const auto& [name, acc] : prim.attributes) {
        if ((name.rfind("JOINTS_", 0) == 0 || name.rfind("WEIGHTS_", 0) == 0) && name.back() != '0' && name.back() != '1') {
            ctx.warn(who + ": attribute " + name + " ignored (at most 8 influences: JOINTS_0/1, WEIGHTS_0/1)");
        }
        if (name.rfind("TEXCOORD_", 0) == 0 && name != "TEXCOORD_0" && name != "TEXCOORD_1") {
            ctx.warn(who + ": attribute " + name + " ignored (only TEXCOORD_0 and TEXCOORD_1 are kept)");
        }
    }
    if (!draco_mesh && prim.indices >= 0) {
        a.indices = read_index_accessor(ctx, prim.indices, a.count, "indices of " + who);
    }
    return a;
}

// glTF morph targets: POSITION, NORMAL and TANGENT deltas (VEC3), one per vertex.
std::vector<MorphTarget> read_targets(const Context& ctx, const tinygltf::Primitive& prim, size_t count, const std::string& who) {
    std::vector<MorphTarget> out;
    for (size_t t = 0; t < prim.targets.size(); ++t) {
        MorphTarget target;
        for (const auto& [name, acc] : prim.targets[t]) {
            std::vector<glm::vec3>* dst = name == "POSITION"  ? &target.position
                                          : name == "NORMAL"  ? &target.normal
                                          : name == "TANGENT" ? &target.tangent
                                                              : nullptr;
            const std::string what = name + " of morph target " + std::to_string(t) + " of " + who;
            if (!dst) {
                ctx.warn(who + ": morph target " + std::to_string(t) + " attribute " + name +
                         " ignored (POSITION, NORMAL, TANGENT are morphed)");
                continue;
            }
            const std::vector<float> v =
                read_float_accessor(ctx, acc, 3, name == "POSITION" ? AttributeRules::Position : AttributeRules::Direction, what);
            if (v.size() / 3 != count) {
                ctx.fail(what + " has " + std::to_string(v.size() / 3) + " elements but POSITION has " + std::to_string(count));
            }
            ctx.charge(v.size() * sizeof(float), what);
            dst->resize(count);
            for (size_t i = 0; i < count; ++i) (*dst)[i] = {v[i * 3], v[i * 3 + 1], v[i * 3 + 2]};
        }
        out.push_back(std::move(target));
    }
    return out;
}

// make_flat_normals un-indexes the vertices; the per-vertex skin and morph arrays follow.
template <typename T>
void unindex(std::vector<T>& v, const std::vector<uint32_t>& indices) {
    if (v.empty()) return;
    std::vector<T> out;
    out.reserve(indices.size());
    for (uint32_t i : indices) out.push_back(v[i]);
    v = std::move(out);
}

// The index count the text requires of each mode (glTF 2.0, "Meshes": points non-zero, line
// strips and loops 2 or more, triangle strips and fans 3 or more, lines a non-zero multiple of
// 2). TRIANGLES keeps the loader's older rule (a multiple of 3) in to_list.
void check_index_count(const Context& ctx, int mode, size_t n, const std::string& who) {
    const char* need = nullptr;
    switch (mode) {
        case TINYGLTF_MODE_POINTS: need = n == 0 ? "at least 1 for POINTS" : nullptr; break;
        case TINYGLTF_MODE_LINE: need = n == 0 || n % 2 != 0 ? "a non-zero multiple of 2 for LINES" : nullptr; break;
        case TINYGLTF_MODE_LINE_LOOP: need = n < 2 ? "at least 2 for LINE_LOOP" : nullptr; break;
        case TINYGLTF_MODE_LINE_STRIP: need = n < 2 ? "at least 2 for LINE_STRIP" : nullptr; break;
        case TINYGLTF_MODE_TRIANGLE_STRIP: need = n < 3 ? "at least 3 for TRIANGLE_STRIP" : nullptr; break;
        case TINYGLTF_MODE_TRIANGLE_FAN: need = n < 3 ? "at least 3 for TRIANGLE_FAN" : nullptr; break;
        default: break;
    }
    if (need) ctx.fail(who + " has " + std::to_string(n) + " indices; glTF requires " + need);
}

Topology topology_of(int mode) {
    if (mode == TINYGLTF_MODE_POINTS) return Topology::Points;
    if (mode == TINYGLTF_MODE_LINE || mode == TINYGLTF_MODE_LINE_LOOP || mode == TINYGLTF_MODE_LINE_STRIP) return Topology::Lines;
    return Topology::Triangles;
}

// The length of to_list's result for n indices (charged before it is built).
uint64_t list_length(int mode, uint64_t n) {
    switch (mode) {
        case TINYGLTF_MODE_LINE_LOOP: return 2 * n;
        case TINYGLTF_MODE_LINE_STRIP: return n < 2 ? 0 : 2 * (n - 1);
        case TINYGLTF_MODE_TRIANGLE_STRIP:
        case TINYGLTF_MODE_TRIANGLE_FAN: return n < 3 ? 0 : 3 * (n - 2);
        default: return n;
    }
}

// Strips, fans and loops to lists (glTF 2.0, "Topology types"): triangle strips and fans with
// the winding rules of the spec, line strips and loops as one segment per consecutive pair
// (and a loop's last vertex back to its first). Points, lines and triangles stay as they are.
std::vector<uint32_t> to_list(const Context& ctx, int mode, std::vector<uint32_t> idx, const std::string& who) {
    std::vector<uint32_t> out;
    switch (mode) {
        case TINYGLTF_MODE_TRIANGLES:
            if (idx.size() % 3 != 0) {
                ctx.fail(who + " has " + std::to_string(idx.size()) + " indices, not a multiple of 3 for TRIANGLES");
            }
            return idx;
        case TINYGLTF_MODE_TRIANGLE_STRIP:
            for (size_t i = 0; i + 2 < idx.size(); ++i) {
                const size_t odd = i % 2;
                out.insert(out.end(), {idx[i], idx[i + 1 + odd], idx[i + 2 - odd]});
            }
            return out;
        case TINYGLTF_MODE_TRIANGLE_FAN:
            for (size_t i = 0; i + 2 < idx.size(); ++i) out.insert(out.end(), {idx[i + 1], idx[i + 2], idx[0]});
            return out;
        case TINYGLTF_MODE_LINE_STRIP:
        case TINYGLTF_MODE_LINE_LOOP:
            for (size_t i = 0; i + 1 < idx.size(); ++i) out.insert(out.end(), {idx[i], idx[i + 1]});
            if (mode == TINYGLTF_MODE_LINE_LOOP) out.insert(out.end(), {idx.back(), idx.front()});
            return out;
        default: return idx;  // POINTS, LINES
    }
}

// KHR_materials_variants: the primitive's material under the active variant (ctx.variant), else
// its own. Every mapping is checked whether or not a variant is active: a material or variant
// index in range, each variant named by at most one mapping of the primitive (the text's rule).
int variant_material(const Context& ctx, const tinygltf::Primitive& prim, const std::string& who) {
    auto ext = prim.extensions.find("KHR_materials_variants");
    if (ext == prim.extensions.end()) return prim.material;
    const std::string w = who + " KHR_materials_variants";
    const size_t variant_count = ctx.scene->variants.size();
    if (!ext->second.IsObject() || !ext->second.Has("mappings") || !ext->second.Get("mappings").IsArray())
        ctx.fail(w + " has no mappings array");
    const tinygltf::Value& mappings = ext->second.Get("mappings");
    std::vector<int> mapped_by(variant_count, -1);
    int material = prim.material;
    for (size_t k = 0; k < mappings.ArrayLen(); ++k) {
        const tinygltf::Value& map = mappings.Get(int(k));
        const std::string mw = w + " mapping " + std::to_string(k);
        if (!map.IsObject() || !map.Has("material") || !map.Has("variants") || !map.Get("variants").IsArray())
            ctx.fail(mw + " needs a material and a variants array");
        const int mat = ctx.to_index(map.Get("material"), mw + " material");
        if (size_t(mat) >= ctx.scene->materials.size()) {
            ctx.fail(mw + " refers to material " + std::to_string(mat) + " but the file has " +
                     std::to_string(ctx.scene->materials.size()) + " materials (index out of range)");
        }
        const tinygltf::Value& vs = map.Get("variants");
        for (size_t j = 0; j < vs.ArrayLen(); ++j) {
            const int v = ctx.to_index(vs.Get(int(j)), mw + " variants[" + std::to_string(j) + "]");
            if (size_t(v) >= variant_count) {
                ctx.fail(mw + " refers to variant " + std::to_string(v) + " but the file has " + std::to_string(variant_count) +
                         " variants (index out of range)");
            }
            if (mapped_by[size_t(v)] >= 0) {
                ctx.fail(mw + " maps variant " + std::to_string(v) + ", which mapping " + std::to_string(mapped_by[size_t(v)]) +
                         " maps too; each variant may be used once per primitive");
            }
            mapped_by[size_t(v)] = int(k);
            if (v == ctx.variant) material = mat;
        }
    }
    return material;
}

}  // namespace

void convert_meshes(const Context& ctx) {
    const tinygltf::Model& m = *ctx.model;
    Scene& scene = *ctx.scene;
    for (size_t mi = 0; mi < m.meshes.size(); ++mi) {
        const tinygltf::Mesh& src = m.meshes[mi];
        Mesh mesh;
        mesh.name = src.name;
        for (size_t pi = 0; pi < src.primitives.size(); ++pi) {
            const tinygltf::Primitive& prim = src.primitives[pi];
            const std::string who = label("mesh", int(mi), src.name) + " primitive " + std::to_string(pi);
            if (prim.mode < TINYGLTF_MODE_POINTS || prim.mode > TINYGLTF_MODE_TRIANGLE_FAN) {
                ctx.fail(who + " has invalid mode " + std::to_string(prim.mode));
            }
            if (prim.material >= 0 && size_t(prim.material) >= scene.materials.size()) {
                ctx.fail(who + " refers to material " + std::to_string(prim.material) + " but the file has " +
                         std::to_string(scene.materials.size()) + " materials (index out of range)");
            }
            Attributes a = gather(ctx, prim, who);
            Primitive out;
            out.material = variant_material(ctx, prim, who);
            out.topology = topology_of(prim.mode);
            const bool triangles = out.topology == Topology::Triangles;
            // Points and lines without NORMAL are unlit (glTF 2.0, "Point and Line Materials"):
            // no flat normals, their normals stay zero.
            out.unlit = !triangles && a.normal.empty();
            // Charged before the allocations: the vertices and indices as read, the generated
            // indices of a non-indexed primitive, strips, fans and loops as lists, and for
            // triangles without normals one vertex per index (make_flat_normals un-indexes).
            const uint64_t read_indices = a.indices ? a.indices->size() : a.count;
            check_index_count(ctx, prim.mode, read_indices, who);
            const uint64_t list_indices = list_length(prim.mode, read_indices);
            ctx.charge(uint64_t(a.count) * sizeof(Vertex) + (read_indices + list_indices) * sizeof(uint32_t), who);
            if (a.normal.empty() && triangles) ctx.charge(list_indices * sizeof(Vertex), who + " (flat normals: one vertex per index)");
            out.vertices.resize(a.count);
            for (size_t v = 0; v < a.count; ++v) {
                Vertex& vx = out.vertices[v];
                vx.position = {a.position[v * 3], a.position[v * 3 + 1], a.position[v * 3 + 2]};
                if (!a.normal.empty()) {
                    const glm::vec3 n(a.normal[v * 3], a.normal[v * 3 + 1], a.normal[v * 3 + 2]);
                    // Quantized normals are only approximately unit length.
                    const float len = glm::length(n);
                    vx.normal = len > 0.0f ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
                } else if (out.unlit) {
                    vx.normal = glm::vec3(0.0f);
                }
                if (!a.tangent.empty()) {
                    vx.tangent = {a.tangent[v * 4], a.tangent[v * 4 + 1], a.tangent[v * 4 + 2], a.tangent[v * 4 + 3]};
                }
                if (!a.uv0.empty()) vx.uv0 = {a.uv0[v * 2], a.uv0[v * 2 + 1]};
                if (!a.uv1.empty()) vx.uv1 = {a.uv1[v * 2], a.uv1[v * 2 + 1]};
                if (!a.color.empty()) {
                    const size_t c = size_t(a.color_components);
                    vx.color = {a.color[v * c], a.color[v * c + 1], a.color[v * c + 2], c == 4 ? a.color[v * c + 3] : 1.0f};
                }
            }
            std::vector<uint32_t> indices;
            if (a.indices) {
                indices = std::move(*a.indices);
            } else {
                indices.resize(a.count);
                for (uint32_t i = 0; i < indices.size(); ++i) indices[i] = i;
            }
            out.indices = to_list(ctx, prim.mode, std::move(indices), who);
            auto to_vec4s = [&](const std::vector<float>& f, auto& dst) {
                dst.resize(f.size() / 4);
                for (size_t v = 0; v < dst.size(); ++v) {
                    for (int c = 0; c < 4; ++c)
                        dst[v][c] = typename std::decay_t<decltype(dst)>::value_type::value_type(f[v * 4 + size_t(c)]);
                }
            };
            ctx.charge((a.joints0.size() + a.joints1.size()) * 2 + (a.weights0.size() + a.weights1.size()) * 4, who + " skin attributes");
            to_vec4s(a.joints0, out.joints0);
            to_vec4s(a.joints1, out.joints1);
            to_vec4s(a.weights0, out.weights0);
            to_vec4s(a.weights1, out.weights1);
            out.targets = read_targets(ctx, prim, a.count, who);

            if (out.unlit) {
                for (MorphTarget& t : out.targets) t.normal.clear();  // nothing is lit, no normal moves
            } else if (a.normal.empty()) {
                unindex(out.joints0, out.indices);
                unindex(out.joints1, out.indices);
                unindex(out.weights0, out.indices);
                unindex(out.weights1, out.indices);
                for (MorphTarget& t : out.targets) {
                    unindex(t.position, out.indices);
                    unindex(t.normal, out.indices);
                    unindex(t.tangent, out.indices);
                }
                make_flat_normals(out);
            }
            const Material* mat = out.material >= 0 ? &scene.materials[size_t(out.material)] : nullptr;
            // KHR_materials_anisotropy needs a tangent frame as a normal map does: generated from
            // the normal texture's uv set, else the anisotropy texture's, else TEXCOORD_0.
            const bool anisotropic = mat && (mat->ext.used & MaterialExtensions::kAnisotropy) != 0;
            // Points and lines get no generated tangents (no triangle to take them from): with
            // NORMAL and without TANGENT they are lit and ignore the normal texture, as the text
            // recommends (the shader's zero-tangent guard).
            if (a.tangent.empty() && triangles && mat && (mat->normal.valid() || anisotropic)) {
                const int set = mat->normal.valid()               ? mat->normal.texcoord
                                : mat->ext.anisotropy_tex.valid() ? mat->ext.anisotropy_tex.texcoord
                                                                  : 0;
                if ((set == 0 ? a.uv0 : a.uv1).empty()) {
                    ctx.warn(who + " has " + (mat->normal.valid() ? "a normal map" : "an anisotropic material") + " but no TEXCOORD_" +
                             std::to_string(set) + "; tangents left zero (the shader ignores the " +
                             (mat->normal.valid() ? "normal map" : "anisotropy: the highlight is isotropic") + ")");
                } else {
                    generate_tangents(out, set);
                }
            }
            compute_primitive_bounds(out);
            mesh.primitives.push_back(std::move(out));
        }
        for (size_t w = 0; w < src.weights.size(); ++w) {
            mesh.weights.push_back(ctx.to_float(src.weights[w], label("mesh", int(mi), src.name) + " weights[" + std::to_string(w) + "]"));
        }
        for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const size_t targets = mesh.primitives[pi].targets.size();
            if (targets != mesh.primitives[0].targets.size()) {
                ctx.fail(label("mesh", int(mi), src.name) + " primitive " + std::to_string(pi) + " has " + std::to_string(targets) +
                         " morph targets but primitive 0 has " + std::to_string(mesh.primitives[0].targets.size()) +
                         " (glTF requires the same number)");
            }
            if (!mesh.weights.empty() && mesh.weights.size() != targets) {
                ctx.fail(label("mesh", int(mi), src.name) + " has " + std::to_string(mesh.weights.size()) + " weights but " +
                         std::to_string(targets) + " morph targets");
            }
        }
        scene.meshes.push_back(std::move(mesh));
    }
}

}  // namespace hm::scene::gltf_detail
