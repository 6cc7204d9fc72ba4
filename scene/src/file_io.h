// Whole-file reads with LoadError messages that name the file; shared by the image and glTF
// loaders.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hm::scene::detail {

// The largest file read_file accepts (a glTF, its external buffers and images, an environment).
inline constexpr uint64_t kMaxFileBytes = 4ull << 30;

// Reads a regular file of at most kMaxFileBytes. Throws LoadError("<path>: file not found"),
// ("<path>: is a directory ..."), ("<path>: is not a regular file ..."), ("<path>: N bytes, over
// ...") or ("<path>: cannot read ...").
std::vector<uint8_t> read_file(const std::filesystem::path& path);

}  // namespace hm::scene::detail
