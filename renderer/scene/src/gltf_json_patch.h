// Pre-parse fix-up of glTF JSON for a tinygltf 2.7.0 limitation (see gltf_json_patch.cpp).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace hm::scene::gltf_detail {

// Returns the rewritten document when a Draco primitive's index accessor lacked a bufferView,
// std::nullopt when nothing needed changing or the text is not parseable JSON (tinygltf then
// reports the syntax error itself).
std::optional<std::string> patch_draco_index_accessors(std::string_view json);

}  // namespace hm::scene::gltf_detail
