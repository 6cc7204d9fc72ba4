#include "hm/rhi/pipeline_cache.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace hm::rhi {
namespace {

template <class T>
T get(std::span<const std::byte> in, size_t offset) {
    T v;
    std::memcpy(&v, in.data() + offset, sizeof(T));
    return v;
}

std::span<const std::byte> as_bytes(std::string_view s) { return {reinterpret_cast<const std::byte*>(s.data()), s.size()}; }

std::string hex64(uint64_t v) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
    return buf;
}

// Largest identity the format accepts: a bound so that a damaged length cannot make us
// allocate or compare gigabytes.
constexpr uint32_t kMaxIdentity = 4096;

}  // namespace

std::string default_pipeline_cache_dir() {
    const char* xdg = std::getenv("XDG_CACHE_HOME");
    if (xdg && xdg[0] == '/') return std::string(xdg) + "/himalaya";
    const char* home = std::getenv("HOME");
    if (home && home[0] == '/') return std::string(home) + "/.cache/himalaya";
    return {};
}

uint64_t fnv1a64(std::span<const std::byte> bytes, uint64_t seed) {
    uint64_t h = seed;
    for (std::byte b : bytes) {
        h ^= static_cast<uint64_t>(b);
        h *= 0x100000001b3ull;
    }
    return h;
}

std::vector<std::byte> encode_pipeline_cache(std::string_view identity, std::span<const std::byte> payload) {
    std::vector<std::byte> out;
    out.reserve(kPipelineCacheHeaderBytes + identity.size() + payload.size());
    for (char c : kPipelineCacheMagic) out.push_back(std::byte(c));
    append_pod<uint32_t>(out, kPipelineCacheVersion);
    append_pod<uint32_t>(out, uint32_t(identity.size()));
    append_pod<uint64_t>(out, uint64_t(payload.size()));
    append_pod<uint64_t>(out, fnv1a64(as_bytes(identity)));
    append_pod<uint64_t>(out, fnv1a64(payload));
    const uint64_t header_sum = fnv1a64(as_bytes(identity), fnv1a64(out));
    append_pod<uint64_t>(out, header_sum);
    const std::span<const std::byte> id = as_bytes(identity);
    out.insert(out.end(), id.begin(), id.end());
    out.insert(out.end(), payload.begin(), payload.end());
    return out;
}

std::optional<std::vector<std::byte>> decode_pipeline_cache(std::span<const std::byte> file, std::string_view identity,
                                                            std::string& problem) {
    if (file.size() < sizeof kPipelineCacheMagic || std::memcmp(file.data(), kPipelineCacheMagic, sizeof kPipelineCacheMagic) != 0) {
        problem = file.size() < sizeof kPipelineCacheMagic ? "truncated: " + std::to_string(file.size()) + " bytes, shorter than the header"
                                                           : "not a Himalaya pipeline cache (no HMPCACHE magic)";
        return std::nullopt;
    }
    if (file.size() < kPipelineCacheHeaderBytes) {
        problem = "truncated: " + std::to_string(file.size()) + " bytes, the header alone is " + std::to_string(kPipelineCacheHeaderBytes);
        return std::nullopt;
    }
    const auto version = get<uint32_t>(file, 8);
    if (version != kPipelineCacheVersion) {
        problem = "format version " + std::to_string(version) + ", this build reads version " + std::to_string(kPipelineCacheVersion);
        return std::nullopt;
    }
    const auto identity_length = get<uint32_t>(file, 12);
    const auto payload_length = get<uint64_t>(file, 16);
    const auto payload_sum = get<uint64_t>(file, 32);
    const auto header_sum = get<uint64_t>(file, 40);
    if (identity_length > kMaxIdentity || file.size() < kPipelineCacheHeaderBytes + identity_length) {
        problem = identity_length > kMaxIdentity ? "damaged header (device identity of " + std::to_string(identity_length) + " bytes)"
                                                 : "truncated: " + std::to_string(file.size()) + " bytes, ends inside the device identity";
        return std::nullopt;
    }
    const std::span<const std::byte> stored_identity = file.subspan(kPipelineCacheHeaderBytes, identity_length);
    if (fnv1a64(stored_identity, fnv1a64(file.first(40))) != header_sum) {
        problem = "damaged header (header checksum mismatch)";
        return std::nullopt;
    }
    const std::string_view stored(reinterpret_cast<const char*>(stored_identity.data()), stored_identity.size());
    if (stored != identity) {
        problem = "written for another device: '" + std::string(stored) + "', this device is '" + std::string(identity) + "'";
        return std::nullopt;
    }
    const size_t body = kPipelineCacheHeaderBytes + identity_length;
    if (file.size() - body != payload_length) {
        problem = (file.size() - body < payload_length ? "truncated: " : "trailing bytes: ") + std::to_string(file.size() - body) +
                  " payload bytes, the header says " + std::to_string(payload_length);
        return std::nullopt;
    }
    const std::span<const std::byte> payload = file.subspan(body);
    if (fnv1a64(payload) != payload_sum) {
        problem = "corrupt: payload checksum mismatch (" + std::to_string(payload_length) + " bytes)";
        return std::nullopt;
    }
    return std::vector<std::byte>(payload.begin(), payload.end());
}

PipelineCacheFile::PipelineCacheFile(std::string dir, std::string_view kind, std::string identity)
    : dir_(std::move(dir)), identity_(std::move(identity)) {
    if (!dir_.empty()) path_ = dir_ + "/" + std::string(kind) + "-" + hex64(fnv1a64(as_bytes(identity_))) + ".hmpc";
}

std::optional<std::vector<std::byte>> PipelineCacheFile::load(std::string& problem) {
    if (!enabled()) return std::nullopt;
    std::ifstream in(path_, std::ios::binary);
    if (!in) return std::nullopt;  // no file yet: a cold cache
    std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) {
        problem = path_ + ": cannot read it; ignored, pipelines are built from source";
        return std::nullopt;
    }
    std::string why;
    auto payload = decode_pipeline_cache(std::as_bytes(std::span(raw)), identity_, why);
    if (!payload) {
        problem = path_ + ": " + why + "; ignored, pipelines are built from source (the file is replaced at exit)";
        return std::nullopt;
    }
    loaded_checksum_ = fnv1a64(*payload);
    loaded_length_ = payload->size();
    return payload;
}

bool PipelineCacheFile::store(std::span<const std::byte> payload, std::string& problem) {
    if (!enabled()) return true;
    if (loaded_checksum_ && loaded_length_ == payload.size() && *loaded_checksum_ == fnv1a64(payload)) return true;
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec) {
        problem = "pipeline cache: cannot create the directory " + dir_ + ": " + ec.message() + "; nothing cached";
        return false;
    }
    const std::vector<std::byte> file = encode_pipeline_cache(identity_, payload);
    // A name no other process or thread can hold: pid plus a per-process counter.
    static std::atomic<uint32_t> counter{0};
    const std::string tmp = path_ + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
        problem = "pipeline cache: cannot write in " + dir_ + ": " + std::strerror(errno) + "; nothing cached";
        return false;
    }
    size_t done = 0;
    while (done < file.size()) {
        const ssize_t n = ::write(fd, file.data() + done, file.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        done += size_t(n);
    }
    const int write_errno = done == file.size() ? 0 : errno;
    const bool closed = ::close(fd) == 0;
    if (done != file.size() || !closed) {
        ::unlink(tmp.c_str());
        problem = "pipeline cache: cannot write " + tmp + ": " + std::strerror(write_errno ? write_errno : EIO) + "; nothing cached";
        return false;
    }
    if (::rename(tmp.c_str(), path_.c_str()) != 0) {
        const int e = errno;
        ::unlink(tmp.c_str());
        problem = "pipeline cache: cannot rename " + tmp + " to " + path_ + ": " + std::strerror(e) + "; nothing cached";
        return false;
    }
    loaded_checksum_ = fnv1a64(payload);
    loaded_length_ = payload.size();
    remove_stale_temporaries();
    return true;
}

void PipelineCacheFile::remove_stale_temporaries() const {
    // A writer killed between open and rename leaves its temporary; one older than any write
    // can take is removed (a live writer's is young, and its rename would not need it anyway).
    const std::string prefix = std::filesystem::path(path_).filename().string() + ".tmp-";
    std::error_code ec;
    const auto now = std::filesystem::file_time_type::clock::now();
    for (const auto& entry : std::filesystem::directory_iterator(dir_, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind(prefix, 0) != 0) continue;
        std::error_code e2;
        const auto written = entry.last_write_time(e2);
        if (!e2 && now - written > std::chrono::minutes(10)) std::filesystem::remove(entry.path(), e2);
    }
}

}  // namespace hm::rhi
