// The on-disk pipeline cache shared by the backends (docs/pipeline-cache.md): where the file
// lives, and its envelope. A backend hands the driver's bytes (a VkPipelineCache's data, a
// table of GL program binaries) to PipelineCacheFile at device destruction and gets them back
// at the next creation, only after the envelope proved them whole and written for this very
// driver and device: the driver never sees bytes that a crash, a disk, another machine or
// another program could have changed.
//
// The envelope (little-endian on every machine this project runs on; a byte-swapped file
// fails the version check):
//   magic "HMPCACHE" | u32 version | u32 identity length | u64 payload length |
//   u64 identity hash | u64 payload checksum | u64 header checksum | identity | payload
// The checksums are FNV-1a 64 (payload: over the payload; header: over every header byte
// before it plus the identity). A file is one device's: its name is derived from the identity.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace hm::rhi {

inline constexpr char kPipelineCacheMagic[8] = {'H', 'M', 'P', 'C', 'A', 'C', 'H', 'E'};
inline constexpr uint32_t kPipelineCacheVersion = 1;
inline constexpr size_t kPipelineCacheHeaderBytes = 8 + 4 + 4 + 8 + 8 + 8 + 8;

// $XDG_CACHE_HOME/himalaya when XDG_CACHE_HOME is an absolute path (the XDG base-directory
// rule), else $HOME/.cache/himalaya, else empty (no cache: nowhere to put one).
std::string default_pipeline_cache_dir();

// 64-bit FNV-1a of `bytes`, continuing from `seed` (the offset basis by default): the cache's
// checksums and keys, and the content hashes of the IBL bake cache and the batch manifest.
uint64_t fnv1a64(std::span<const std::byte> bytes, uint64_t seed = 0xcbf29ce484222325ull);

// Appends the bytes of the trivially copyable `v` (the caches' little-endian records).
template <class T>
void append_pod(std::vector<std::byte>& out, const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const std::byte*>(&v);
    out.insert(out.end(), p, p + sizeof(T));
}

// The whole file for `payload`, written for the device `identity`.
std::vector<std::byte> encode_pipeline_cache(std::string_view identity, std::span<const std::byte> payload);

// The payload of `file` if it is a whole, intact cache for `identity`; otherwise nothing, and
// `problem` says what is wrong with it ("truncated: ...", "not a Himalaya pipeline cache",
// "written for another device: ...", "checksum mismatch ...").
std::optional<std::vector<std::byte>> decode_pipeline_cache(std::span<const std::byte> file, std::string_view identity,
                                                            std::string& problem);

// One device's cache file. `dir` empty: off (load finds nothing, store writes nothing).
class PipelineCacheFile {
public:
    // `kind` starts the file name ("vulkan", "gl"); `identity` names driver and device.
    PipelineCacheFile(std::string dir, std::string_view kind, std::string identity);

    bool enabled() const { return !path_.empty(); }
    // <dir>/<kind>-<16 hex digits of the identity's hash>.hmpc; empty when off.
    const std::string& path() const { return path_; }
    const std::string& identity() const { return identity_; }

    // The payload of a valid file. No file: nothing, no problem (a cold cache). An invalid one:
    // nothing, and `problem` names the file and what is wrong (the caller warns; the file is
    // left to be replaced by the next store).
    std::optional<std::vector<std::byte>> load(std::string& problem);
    // Writes `payload` through a temporary in the same directory renamed over the file (a
    // reader or a concurrent writer sees the old file or the new one, never a mix). Skipped
    // when `payload` equals what load() returned. False, with `problem`, when the directory
    // cannot be created or written: the cache is an optimisation, the caller warns and goes on.
    // Temporaries of this file older than ten minutes (a writer killed mid-write) are removed.
    bool store(std::span<const std::byte> payload, std::string& problem);

private:
    void remove_stale_temporaries() const;

    std::string dir_;
    std::string path_;
    std::string identity_;
    std::optional<uint64_t> loaded_checksum_;
    uint64_t loaded_length_ = 0;
};

}  // namespace hm::rhi
