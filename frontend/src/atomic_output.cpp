#include "hm/frontend/atomic_output.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>
#include <tinyexr.h>

namespace hm::frontend {
namespace fs = std::filesystem;
namespace {

std::string why() { return std::strerror(errno); }

// Writes all of `bytes` to `path` (created or truncated), then fsync and close, each checked.
void write_checked(const fs::path& path, const std::vector<uint8_t>& bytes, bool regular) {
    // A temporary must be new (O_EXCL, no symlink followed): a name planted beside the target
    // cannot redirect the write. A device is opened as it is.
    const int flags = regular ? O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC : O_WRONLY | O_CLOEXEC;
    const int fd = ::open(path.c_str(), flags, 0644);
    if (fd < 0) throw std::runtime_error(path.string() + ": cannot open for writing: " + why());
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const std::string reason = n < 0 ? why() : "no progress";
            ::close(fd);
            throw std::runtime_error(path.string() + ": write failed after " + std::to_string(done) + " of " +
                                     std::to_string(bytes.size()) + " bytes: " + reason);
        }
        done += size_t(n);
    }
    // A device or pipe may not support fsync (EINVAL); a regular file must reach the disk.
    if (::fsync(fd) != 0 && (regular || (errno != EINVAL && errno != EROFS))) {
        const std::string reason = why();
        ::close(fd);
        throw std::runtime_error(path.string() + ": cannot flush to disk: " + reason);
    }
    if (::close(fd) != 0) throw std::runtime_error(path.string() + ": close failed: " + why());
}

}  // namespace

void write_outputs(const std::vector<OutputFile>& files) {
    struct Staged {
        fs::path target;  // with symlinks resolved: the file a rename must replace
        fs::path temp;    // empty: written in place (a device, pipe or other non-regular file)
        const OutputFile* file;
    };
    std::vector<Staged> staged;
    std::vector<fs::path> created_dirs;
    auto undo = [&] {
        std::error_code ec;
        for (const Staged& s : staged)
            if (!s.temp.empty()) fs::remove(s.temp, ec);
        for (auto it = created_dirs.rbegin(); it != created_dirs.rend(); ++it) fs::remove(*it, ec);  // only if empty
    };
    try {
        // 1. Resolve every target; create missing directories (remembered before creating, so
        //    a partial failure is undone too); refuse two outputs naming one file.
        for (const OutputFile& f : files) {
            std::error_code ec;
            const fs::path parent = f.path.has_parent_path() ? f.path.parent_path() : fs::path(".");
            std::vector<fs::path> missing;
            for (fs::path p = parent; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
                missing.push_back(p);
                if (p == p.parent_path()) break;
            }
            created_dirs.insert(created_dirs.end(), missing.rbegin(), missing.rend());
            fs::create_directories(parent, ec);
            if (ec) throw std::runtime_error(f.path.string() + ": cannot create the directory " + parent.string() + ": " + ec.message());
            // A symlink is followed (-o /dev/stdout writes where it points), never replaced.
            // A device or pipe (also behind a symlink: /dev/stdout -> /proc/self/fd/1 -> pipe) is
            // written in place.
            const fs::file_status st = fs::status(f.path, ec);
            if (fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st)) {
                staged.push_back({f.path, fs::path(), &f});
                continue;
            }
            fs::path target = f.path;
            for (int hops = 0; fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {  // dangling ones too
                if (hops == 40) throw std::runtime_error(f.path.string() + ": too many levels of symbolic links");
                const fs::path to = fs::read_symlink(target, ec);
                target = to.is_absolute() ? to : target.parent_path() / to;
            }
            target = fs::weakly_canonical(target, ec);
            if (ec) throw std::runtime_error(f.path.string() + ": cannot resolve the path: " + ec.message());
            if (fs::is_directory(target, ec)) throw std::runtime_error(f.path.string() + ": is a directory");
            for (const Staged& other : staged)
                if (other.target == target) throw std::runtime_error(f.path.string() + ": named twice as an output");
            const bool regular = !fs::exists(target, ec) || fs::is_regular_file(target, ec);
            staged.push_back(
                {target,
                 regular ? target.parent_path() / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid())) : fs::path(),
                 &f});
        }
        // 2. Every regular file into its temporary.
        for (Staged& s : staged) {
            if (s.temp.empty()) continue;
            std::error_code ec;
            if (fs::exists(fs::symlink_status(s.temp, ec))) {
                const fs::path there = s.temp;
                s.temp.clear();  // not ours: never removed
                throw std::runtime_error(there.string() + ": exists already; the temporary for " + s.target.string() +
                                         " is not written over it");
            }
            write_checked(s.temp, s.file->bytes, true);
        }
        // 3. Devices and pipes, in place, once every file is staged.
        for (const Staged& s : staged)
            if (s.temp.empty()) write_checked(s.target, s.file->bytes, false);
        // 4. The renames. Each is atomic; a failure here (rare: the temporary is beside its
        //    target) leaves the targets renamed before it replaced.
        for (const Staged& s : staged) {
            std::error_code ec;
            if (s.temp.empty()) continue;
            fs::rename(s.temp, s.target, ec);
            if (ec) throw std::runtime_error(s.target.string() + ": cannot move the finished file into place: " + ec.message());
        }
    } catch (...) {
        undo();
        throw;
    }
}

std::vector<uint8_t> encode_png(const uint8_t* rgba8, uint32_t width, uint32_t height) {
    std::vector<uint8_t> out;
    auto append = [](void* ctx, void* data, int size) {
        auto* v = static_cast<std::vector<uint8_t>*>(ctx);
        v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
    };
    if (!stbi_write_png_to_func(append, &out, int(width), int(height), 4, rgba8, int(width * 4)) || out.empty())
        throw std::runtime_error("cannot encode the PNG");
    return out;
}

std::vector<uint8_t> encode_exr(const float* rgba32f, uint32_t width, uint32_t height) {
    // EXR stores channels by name in alphabetical order: A, B, G, R.
    const size_t n = size_t(width) * height;
    std::vector<float> planes[4];
    for (auto& p : planes) p.resize(n);
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 4; ++c) planes[3 - c][i] = rgba32f[i * 4 + size_t(c)];
    float* ptrs[4] = {planes[0].data(), planes[1].data(), planes[2].data(), planes[3].data()};
    EXRImage image;
    InitEXRImage(&image);
    image.num_channels = 4;
    image.images = reinterpret_cast<unsigned char**>(ptrs);
    image.width = int(width);
    image.height = int(height);
    EXRHeader header;
    InitEXRHeader(&header);
    header.num_channels = 4;
    EXRChannelInfo channels[4];
    const char* names[4] = {"A", "B", "G", "R"};
    int pixel_types[4], requested[4];
    for (int c = 0; c < 4; ++c) {
        std::memset(&channels[c], 0, sizeof(EXRChannelInfo));
        std::strncpy(channels[c].name, names[c], 255);
        pixel_types[c] = TINYEXR_PIXELTYPE_FLOAT;
        requested[c] = TINYEXR_PIXELTYPE_HALF;
    }
    header.channels = channels;
    header.pixel_types = pixel_types;
    header.requested_pixel_types = requested;
    header.compression_type = TINYEXR_COMPRESSIONTYPE_ZIP;
    unsigned char* mem = nullptr;
    const char* err = nullptr;
    const size_t size = SaveEXRImageToMemory(&image, &header, &mem, &err);
    if (size == 0 || !mem) {
        const std::string msg = std::string("cannot encode the EXR: ") + (err ? err : "unknown error");
        if (err) FreeEXRErrorMessage(err);
        throw std::runtime_error(msg);
    }
    std::vector<uint8_t> out(mem, mem + size);
    std::free(mem);
    return out;
}

std::optional<Image> load_png(const fs::path& p) {
    int w = 0, h = 0, n = 0;
    stbi_uc* data = stbi_load(p.c_str(), &w, &h, &n, 4);
    if (!data) return std::nullopt;
    Image img{uint32_t(w), uint32_t(h), rhi::Format::RGBA8, {}};
    img.bytes.resize(size_t(w) * size_t(h) * 4);
    std::memcpy(img.bytes.data(), data, img.bytes.size());
    stbi_image_free(data);
    return img;
}

}  // namespace hm::frontend
