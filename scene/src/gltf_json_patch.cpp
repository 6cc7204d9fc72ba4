// Two workarounds, on the JSON tree of gltf_json.h. Draco: Debian's tinygltf 2.7.0 rejects a
// primitive whose index accessor has no bufferView ("accessor[N] invalid bufferView"), which
// is exactly how KHR_draco_mesh_compression files describe their (compressed) indices. Before
// tinygltf sees such a file, those accessors get the Draco bufferView; load_gltf never reads
// them (indices come from the Draco stream), so the value only satisfies tinygltf's check.
// Meshopt: placeholder buffers without a uri (patch_meshopt below). KHR_animation_pointer:
// channel targets without a node (patch_animation_pointer below).
#include "gltf_json_patch.h"

#include "gltf_json.h"

#include <cctype>
#include <charconv>
#include <cstring>
#include <utility>
#include <vector>

namespace hm::scene::gltf_detail {
namespace {

bool to_index(const Json* j, size_t& out) {
    if (!j || j->type != Json::Type::Scalar || j->raw.empty()) return false;
    for (char c : j->raw) {
        if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    }
    // All digits, but possibly beyond 64 bits ("1e30" written out): not an index.
    const auto [end, ec] = std::from_chars(j->raw.data(), j->raw.data() + j->raw.size(), out);
    return ec == std::errc() && end == j->raw.data() + j->raw.size();
}

// Draco: index accessors without a bufferView get the Draco one. True when something changed.
bool patch_draco(Json& root) {
    Json* meshes = root.find("meshes");
    Json* accessors = root.find("accessors");
    if (!meshes || !accessors || meshes->type != Json::Type::Array || accessors->type != Json::Type::Array) return false;
    bool changed = false;
    for (Json& mesh : meshes->items) {
        Json* prims = mesh.type == Json::Type::Object ? mesh.find("primitives") : nullptr;
        if (!prims || prims->type != Json::Type::Array) continue;
        for (Json& prim : prims->items) {
            if (prim.type != Json::Type::Object) continue;
            Json* ext = prim.find("extensions");
            Json* draco = ext && ext->type == Json::Type::Object ? ext->find("KHR_draco_mesh_compression") : nullptr;
            Json* view = draco && draco->type == Json::Type::Object ? draco->find("bufferView") : nullptr;
            size_t view_index = 0, accessor_index = 0;
            if (!to_index(view, view_index) || !to_index(prim.find("indices"), accessor_index)) continue;
            if (accessor_index >= accessors->items.size()) continue;  // reported later, by name
            Json& acc = accessors->items[accessor_index];
            if (acc.type != Json::Type::Object || acc.find("bufferView")) continue;
            Json v;
            v.raw = std::to_string(view_index);
            acc.members.push_back({"\"bufferView\"", std::move(v)});
            changed = true;
        }
    }
    return changed;
}

// Meshopt: a buffer without a uri (other than a GLB's buffer 0, its BIN chunk) that a
// compressed bufferView names as its parent is the texts' placeholder ("can contain no URI"),
// never read; tinygltf refuses it ('uri' is missing) or fills it from the BIN chunk. It gets a
// 3-byte data URI, which satisfies tinygltf; load_gltf reads those views from the decoded data.
bool patch_meshopt(Json& root, bool is_glb) {
    Json* buffers = root.find("buffers");
    Json* views = root.find("bufferViews");
    if (!buffers || !views || buffers->type != Json::Type::Array || views->type != Json::Type::Array) return false;
    std::vector<bool> placeholder(buffers->items.size(), false);
    for (Json& view : views->items) {
        Json* ext = view.type == Json::Type::Object ? view.find("extensions") : nullptr;
        if (!ext || ext->type != Json::Type::Object) continue;
        if (!ext->find("EXT_meshopt_compression") && !ext->find("KHR_meshopt_compression")) continue;
        size_t b = 0;
        if (to_index(view.find("buffer"), b) && b < placeholder.size()) placeholder[b] = true;
    }
    bool changed = false;
    for (size_t i = 0; i < buffers->items.size(); ++i) {
        Json& buf = buffers->items[i];
        if (!placeholder[i] || buf.type != Json::Type::Object || buf.find("uri") || (is_glb && i == 0)) continue;
        Json* length = buf.find("byteLength");
        if (!length) continue;  // tinygltf reports the missing byteLength
        length->type = Json::Type::Scalar;
        length->raw = "3";
        Json uri;
        uri.type = Json::Type::String;
        uri.raw = "\"data:application/octet-stream;base64,AAAA\"";
        buf.members.push_back({"\"uri\"", std::move(uri)});
        changed = true;
    }
    return changed;
}

// KHR_animation_pointer: a channel target with path "pointer" has no "node" (the text forbids
// it), and tinygltf 2.7 refuses any target without one ("`node` field is missing"). Such targets
// get "node": -1, which tinygltf keeps as target_node -1; convert_animations reads the pointer.
bool patch_animation_pointer(Json& root) {
    Json* animations = root.find("animations");
    if (!animations || animations->type != Json::Type::Array) return false;
    bool changed = false;
    for (Json& anim : animations->items) {
        Json* channels = anim.type == Json::Type::Object ? anim.find("channels") : nullptr;
        if (!channels || channels->type != Json::Type::Array) continue;
        for (Json& ch : channels->items) {
            Json* target = ch.type == Json::Type::Object ? ch.find("target") : nullptr;
            if (!target || target->type != Json::Type::Object || target->find("node")) continue;
            Json* path = target->find("path");
            if (!path || path->type != Json::Type::String || path->raw != "\"pointer\"") continue;
            Json node;
            node.raw = "-1";
            target->members.push_back({"\"node\"", std::move(node)});
            changed = true;
        }
    }
    return changed;
}

// Whether `key` (unquoted) looks like an extension name: an upper-case vendor prefix, '_', a name.
// An attribute semantic ("TEXCOORD_0", "JOINTS_1": digits after the underscore) is not: every
// textured mesh has one, and taking it for an extension made every such file parse twice (the
// whole 50 MB document of issue 31's 10^6-node grid, a third of its load time).
bool extension_like(std::string_view key) {
    size_t i = 0;
    while (i < key.size() && (std::isupper(static_cast<unsigned char>(key[i])) || std::isdigit(static_cast<unsigned char>(key[i])))) ++i;
    if (i == 0 || i + 1 >= key.size() || key[i] != '_') return false;
    for (size_t j = i + 1; j < key.size(); ++j)
        if (!std::isdigit(static_cast<unsigned char>(key[j]))) return true;
    return false;
}

// Some "PREFIX_name": <not an object> in the text (strings skipped whole, escapes honoured).
bool may_have_non_object_extension(std::string_view json) {
    auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    for (size_t i = 0; i < json.size(); ++i) {
        if (json[i] != '"') continue;
        size_t j = i + 1;
        while (j < json.size() && json[j] != '"') j += json[j] == '\\' ? 2 : 1;
        if (j >= json.size()) return false;
        const std::string_view key = json.substr(i + 1, j - i - 1);
        size_t k = j + 1;
        while (k < json.size() && space(json[k])) ++k;
        if (k < json.size() && json[k] == ':' && extension_like(key)) {
            ++k;
            while (k < json.size() && space(json[k])) ++k;
            if (k < json.size() && json[k] != '{') return true;
        }
        i = j;
    }
    return false;
}

std::string unquote(const std::string& raw) { return raw.size() >= 2 ? raw.substr(1, raw.size() - 2) : raw; }

}  // namespace

std::vector<NonObjectExtension> non_object_material_extensions(std::string_view json) {
    std::vector<NonObjectExtension> out;
    if (!may_have_non_object_extension(json)) return out;
    Json root;
    if (!parse_json(json, root) || root.type != Json::Type::Object) return out;  // tinygltf reports the syntax
    Json* materials = root.find("materials");
    if (!materials || materials->type != Json::Type::Array) return out;
    for (size_t i = 0; i < materials->items.size(); ++i) {
        Json& m = materials->items[i];
        Json* ext = m.type == Json::Type::Object ? m.find("extensions") : nullptr;
        if (!ext || ext->type != Json::Type::Object) continue;
        for (const Json::Member& e : ext->members) {
            if (e.second.type == Json::Type::Object) continue;
            Json* name = m.find("name");
            out.push_back({i, name && name->type == Json::Type::String ? unquote(name->raw) : std::string(), unquote(e.first)});
        }
    }
    return out;
}

std::optional<std::string> patch_for_tinygltf(std::string_view json, bool is_glb) {
    const bool draco = json.find("KHR_draco_mesh_compression") != std::string_view::npos;
    const bool meshopt = json.find("_meshopt_compression") != std::string_view::npos;
    const bool pointer = json.find("KHR_animation_pointer") != std::string_view::npos;
    if (!draco && !meshopt && !pointer) return std::nullopt;
    Json root;
    if (!parse_json(json, root) || root.type != Json::Type::Object) return std::nullopt;
    bool changed = false;
    if (draco) changed |= patch_draco(root);
    if (meshopt) changed |= patch_meshopt(root, is_glb);
    if (pointer) changed |= patch_animation_pointer(root);
    if (!changed) return std::nullopt;
    std::string out;
    out.reserve(json.size() + 64);
    write_json(root, out);
    return out;
}

}  // namespace hm::scene::gltf_detail
