#include "file_io.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

#include "hm/scene/scene.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace hm::scene::detail {

std::vector<uint8_t> read_file(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
        throw LoadError(path.string() + ": file not found");
    }
    if (std::filesystem::is_directory(path, ec)) {
        throw LoadError(path.string() + ": is a directory, not a file");
    }
    // A device, FIFO or socket has no size to trust: /dev/zero never ends, a FIFO blocks.
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw LoadError(path.string() + ": is not a regular file (a device, pipe or socket)");
    }
    const uintmax_t stat_size = std::filesystem::file_size(path, ec);
    if (ec) throw LoadError(path.string() + ": cannot determine the file size: " + ec.message());
    if (stat_size > kMaxFileBytes) {
        throw LoadError(path.string() + ": " + std::to_string(stat_size) + " bytes, over the " + std::to_string(kMaxFileBytes >> 30) +
                        " GiB a scene file may have");
    }
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) {
        throw LoadError(path.string() + ": cannot open file: " + std::strerror(errno));
    }
    const std::streamoff size = in.tellg();
    if (size < 0 || uintmax_t(size) != stat_size) {
        throw LoadError(path.string() + ": cannot determine the file size (it changed while being opened)");
    }
    std::vector<uint8_t> bytes;
    reserve_huge(bytes, static_cast<size_t>(size));
    bytes.resize(static_cast<size_t>(size));
    in.seekg(0);
    if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) {
        throw LoadError(path.string() + ": read failed after " + std::to_string(in.gcount()) + " of " + std::to_string(size) + " bytes");
    }
    return bytes;
}

void advise_huge_pages(const void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr uintptr_t kHuge = uintptr_t(2) << 20;
    if (bytes < 2 * kHuge) return;
    const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
    const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
    if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice: failure is harmless
#else
    (void)data;
    (void)bytes;
#endif
}

}  // namespace hm::scene::detail
