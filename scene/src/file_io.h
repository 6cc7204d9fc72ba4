// Whole-file reads with LoadError messages that name the file; shared by the image and glTF
// loaders.
#pragma once

#include <algorithm>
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

// Asks the kernel to back the whole 2 MiB pages inside [data, data + bytes) with transparent
// huge pages, for memory not yet written. Debian's kernels hand them only to memory so marked
// (policy "madvise"), and on this project's CI box a first write to 4 KiB pages, one fault
// each, was the largest single cost of loading the 10^6-node file (issue 31). A no-op off
// Linux, for spans under 4 MiB, and where the kernel declines.
void advise_huge_pages(const void* data, size_t bytes);

// reserve(n), then advise_huge_pages on the new storage past the elements (loader arrays of
// up to 10^6 and more items).
template <class T>
void reserve_huge(std::vector<T>& v, size_t n) {
    if (n <= v.capacity()) return;
    v.reserve(n);
    advise_huge_pages(v.data() + v.size(), (v.capacity() - v.size()) * sizeof(T));
}
// Room for `more` elements, growing geometrically as push_back does.
template <class T>
void grow_huge(std::vector<T>& v, size_t more) {
    if (v.capacity() - v.size() < more) reserve_huge(v, std::max(v.size() + more, 2 * v.capacity()));
}

}  // namespace hm::scene::detail
