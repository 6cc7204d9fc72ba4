#include "webgpu_pipeline_cache.h"

#include <cstdint>
#include <cstdio>
#include <cstring>

namespace hm::webgpu {

std::vector<std::byte> BlobCache::encode(const Table& table) {
    std::vector<std::byte> out;
    rhi::append_pod(out, uint32_t(table.size()));
    for (const auto& [key, value] : table) {
        rhi::append_pod(out, uint32_t(key.size()));
        rhi::append_pod(out, uint32_t(value.size()));
        const auto* k = reinterpret_cast<const std::byte*>(key.data());
        out.insert(out.end(), k, k + key.size());
        out.insert(out.end(), value.begin(), value.end());
    }
    return out;
}

std::optional<BlobCache::Table> BlobCache::decode(std::span<const std::byte> payload, std::string& problem) {
    size_t pos = 0;
    auto u32 = [&](uint32_t& v) {
        if (payload.size() - pos < 4) return false;
        std::memcpy(&v, payload.data() + pos, 4);
        pos += 4;
        return true;
    };
    uint32_t count = 0;
    Table table;
    if (!u32(count)) {
        problem = "the Dawn blob table has no entry count";
        return std::nullopt;
    }
    for (uint32_t i = 0; i < count; ++i) {
        uint32_t ks = 0, vs = 0;
        if (!u32(ks) || !u32(vs) || payload.size() - pos < uint64_t(ks) + vs) {
            problem = "the Dawn blob table ends inside entry " + std::to_string(i) + " of " + std::to_string(count);
            return std::nullopt;
        }
        std::string key(reinterpret_cast<const char*>(payload.data() + pos), ks);
        pos += ks;
        table[std::move(key)].assign(payload.begin() + std::ptrdiff_t(pos), payload.begin() + std::ptrdiff_t(pos + vs));
        pos += vs;
    }
    if (pos != payload.size()) {
        problem = "the Dawn blob table has " + std::to_string(payload.size() - pos) + " bytes after its last entry";
        return std::nullopt;
    }
    return table;
}

void BlobCache::open(const std::string& dir, const std::string& identity, rhi::PipelineCacheStatus& status, std::string& warning) {
    if (dir.empty()) {
        status.note = "off (DeviceDesc::pipeline_cache_dir is empty)";
        return;
    }
    identity_ = identity;
    file_.emplace(dir, "webgpu", identity);
    status.path = file_->path();
    std::string problem;
    if (auto payload = file_->load(problem)) {
        if (auto table = decode(*payload, problem)) {
            table_ = std::move(*table);
            status.loaded = true;
            status.loaded_bytes = payload->size();
        } else {
            problem = file_->path() + ": " + problem + "; ignored, pipelines are built from source (the file is replaced at exit)";
        }
    }
    if (!problem.empty()) {
        status.note = problem;
        warning = "WebGPU pipeline cache: " + problem;
    }
}

WGPUChainedStruct* BlobCache::chain(WGPUChainedStruct* next) {
    desc_.chain.next = next;
    desc_.chain.sType = kLibSTypeDawnCacheDeviceDescriptor;
    // Dawn folds the key into every cache key: entries of another identity never match.
    desc_.isolation_key = view(identity_);
    desc_.load = load_fn;
    desc_.store = store_fn;
    desc_.userdata = this;
    return &desc_.chain;
}

// Dawn asks for the size first (value null), then for the bytes into a buffer of that size.
size_t BlobCache::load_fn(const void* key, size_t key_size, void* value, size_t value_size, void* self) {
    const Table& t = static_cast<BlobCache*>(self)->table_;
    auto it = t.find(std::string(static_cast<const char*>(key), key_size));
    if (it == t.end()) return 0;
    if (!value || value_size == 0) return it->second.size();
    if (value_size < it->second.size()) return 0;
    std::memcpy(value, it->second.data(), it->second.size());
    return it->second.size();
}

void BlobCache::store_fn(const void* key, size_t key_size, const void* value, size_t value_size, void* self) {
    const auto* v = static_cast<const std::byte*>(value);
    static_cast<BlobCache*>(self)->table_[std::string(static_cast<const char*>(key), key_size)].assign(v, v + value_size);
}

void BlobCache::save() {
    if (!file_) return;
    std::string problem;
    file_->store(encode(table_), problem);
    // The device is going away: nobody will call take_messages() again.
    if (!problem.empty()) std::fprintf(stderr, "warning: WebGPU pipeline cache: %s\n", problem.c_str());
}

}  // namespace hm::webgpu
