// Pre-parse fix-up of glTF JSON for tinygltf 2.7.0 limitations (see gltf_json_patch.cpp).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace hm::scene::gltf_detail {

// Returns the rewritten document when a Draco primitive's index accessor lacked a bufferView or
// a meshopt placeholder buffer lacked a uri (`is_glb`: buffer 0 is the BIN chunk) or an
// animation channel's target had path "pointer" and no node, std::nullopt
// when nothing needed changing or the text is not parseable JSON (tinygltf then reports the
// syntax error itself).
std::optional<std::string> patch_for_tinygltf(std::string_view json, bool is_glb);

}  // namespace hm::scene::gltf_detail
