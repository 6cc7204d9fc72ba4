// GL program binaries kept in the on-disk pipeline cache (docs/pipeline-cache.md): one file per
// driver and context, a table of (key, binary format, binary) where the key hashes the GLSL
// of every stage. A binary is given to glProgramBinary only after the file's envelope proved it
// ours and this device's (rhi::PipelineCacheFile), in a format the driver lists; a binary the
// driver still refuses (GL_LINK_STATUS false) is dropped and the program compiled from source.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "gl_api.h"
#include "gl_translate.h"
#include "hm/rhi/pipeline_cache.h"
#include "hm/rhi/types.h"

namespace hm::gl {

class GlDevice;

class ProgramCache {
public:
    // Off (every program compiled, nothing kept) unless `dir` is set and the driver offers a
    // program binary format. Fills `status` (DeviceInfo::pipeline_cache); a damaged file is a
    // warning reported through the device.
    ProgramCache(GlDevice& device, const std::string& dir, rhi::PipelineCacheStatus& status);
    // A linked program for `stages`: the cached binary when the driver accepts it, else
    // build_program (and the new binary is kept for save()).
    GLuint program(const std::string& pipeline_name, const std::vector<GlslStage>& stages);
    // Writes the table back if it changed (device destruction; a failure is a warning on stderr).
    // Entries of earlier sessions are kept, unless the table would pass kMaxBytes: then only
    // the programs this device used are written (the file cannot grow without bound as shaders
    // change, e.g. under the viewer's hot reload).
    void save();
    static constexpr size_t kMaxBytes = size_t(64) << 20;

    // The table's encoding (the payload inside the envelope), for the tests.
    struct Entry {
        uint32_t format = 0;
        std::vector<std::byte> binary;
    };
    using Table = std::unordered_map<uint64_t, Entry>;
    static std::vector<std::byte> encode(const Table& table);
    // Throws rhi::Error naming the problem when the payload is not a well-formed table.
    static Table decode(const std::vector<std::byte>& payload);
    static uint64_t key_of(const std::vector<GlslStage>& stages);

private:
    GlDevice& device_;
    std::optional<rhi::PipelineCacheFile> file_;
    std::vector<GLint> formats_;
    Table table_;
    std::unordered_set<uint64_t> used_;  // keys this device linked or loaded
    bool changed_ = false;
};

}  // namespace hm::gl
