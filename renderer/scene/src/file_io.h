// Whole-file reads with LoadError messages that name the file; shared by the image and glTF
// loaders.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hm::scene::detail {

// Throws LoadError("<path>: file not found") / ("<path>: cannot read ...").
std::vector<uint8_t> read_file(const std::filesystem::path& path);

}  // namespace hm::scene::detail
