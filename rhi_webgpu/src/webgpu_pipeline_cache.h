// The WebGPU backend's on-disk pipeline cache (docs/pipeline-cache.md): Dawn's blob cache, which
// hands the embedder key/value pairs (Tint's compiled shaders, the Vulkan backend's pipeline
// cache data) through load/store callbacks given at device creation. The pairs live in a table
// here, which rhi::PipelineCacheFile stores inside its checked envelope at device destruction.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hm/rhi/pipeline_cache.h"
#include "hm/rhi/types.h"
#include "wgpu_api.h"

namespace hm::webgpu {

// The library's WGPUDawnCacheDeviceDescriptor. webgpu.h (a newer Dawn) declares callback-info
// structs where this library reads two function pointers and one userdata; measured
// (2026-12-24): with this layout Dawn calls both, with the header's it calls neither.
struct LibDawnCacheDeviceDescriptor {
    WGPUChainedStruct chain;
    WGPUStringView isolation_key;
    size_t (*load)(const void* key, size_t key_size, void* value, size_t value_size, void* userdata);
    void (*store)(const void* key, size_t key_size, const void* value, size_t value_size, void* userdata);
    void* userdata;
};
inline constexpr WGPUSType kLibSTypeDawnCacheDeviceDescriptor = WGPUSType(0x00050007);

class BlobCache {
public:
    using Table = std::map<std::string, std::vector<std::byte>>;
    // The payload: u32 count, then per entry u32 key size, u32 value size, key, value.
    static std::vector<std::byte> encode(const Table& table);
    // Nothing, with `problem`, for a payload that is not such a table.
    static std::optional<Table> decode(std::span<const std::byte> payload, std::string& problem);

    // Reads the file of `dir` (empty: off) and fills `status`; a problem becomes `warning`.
    void open(const std::string& dir, const std::string& identity, rhi::PipelineCacheStatus& status, std::string& warning);
    bool enabled() const { return file_.has_value(); }
    // Chains the descriptor into a device descriptor's chain (after `next`).
    WGPUChainedStruct* chain(WGPUChainedStruct* next);
    // Writes the table back (at device destruction); a failure goes to stderr.
    void save();
    const Table& table() const { return table_; }

private:
    static size_t load_fn(const void* key, size_t key_size, void* value, size_t value_size, void* self);
    static void store_fn(const void* key, size_t key_size, const void* value, size_t value_size, void* self);
    std::optional<rhi::PipelineCacheFile> file_;
    std::string identity_;
    Table table_;
    LibDawnCacheDeviceDescriptor desc_{};
};

}  // namespace hm::webgpu
