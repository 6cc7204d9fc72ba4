// One workaround, on the JSON tree of gltf_json.h: Debian's tinygltf 2.7.0 rejects a
// primitive whose index accessor has no bufferView ("accessor[N] invalid bufferView"), which
// is exactly how KHR_draco_mesh_compression files describe their (compressed) indices. Before
// tinygltf sees such a file, those accessors get the Draco bufferView; load_gltf never reads
// them (indices come from the Draco stream), so the value only satisfies tinygltf's check.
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

}  // namespace

std::optional<std::string> patch_draco_index_accessors(std::string_view json) {
    if (json.find("KHR_draco_mesh_compression") == std::string_view::npos) return std::nullopt;
    Json root;
    if (!parse_json(json, root) || root.type != Json::Type::Object) return std::nullopt;
    Json* meshes = root.find("meshes");
    Json* accessors = root.find("accessors");
    if (!meshes || !accessors || meshes->type != Json::Type::Array || accessors->type != Json::Type::Array) {
        return std::nullopt;
    }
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
    if (!changed) return std::nullopt;
    std::string out;
    out.reserve(json.size() + 64);
    write_json(root, out);
    return out;
}

}  // namespace hm::scene::gltf_detail
