// Pre-parse fix-up of glTF JSON for tinygltf 2.7.0 limitations (see gltf_json_patch.cpp).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hm::scene::gltf_detail {

// Returns the rewritten document when a Draco primitive's index accessor lacked a bufferView or
// a meshopt placeholder buffer lacked a uri (`is_glb`: buffer 0 is the BIN chunk) or an
// animation channel's target had path "pointer" and no node, std::nullopt
// when nothing needed changing or the text is not parseable JSON (tinygltf then reports the
// syntax error itself).
std::optional<std::string> patch_for_tinygltf(std::string_view json, bool is_glb);

// A material's extension whose value is not a JSON object: tinygltf 2.7 drops such a member
// before the loader sees it, so the loader asks here (load_gltf names it: an error for an
// extension it supports, a warning for one it ignores anyway). A cheap scan of the text for an
// extension-like key ("PREFIX_name") with a value that is not an object comes first; only then
// is the document parsed.
struct NonObjectExtension {
    size_t material = 0;
    std::string material_name;  // unquoted as written (empty when absent)
    std::string extension;
};
std::vector<NonObjectExtension> non_object_material_extensions(std::string_view json);

}  // namespace hm::scene::gltf_detail
