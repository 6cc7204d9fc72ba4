#include "gl_program_cache.h"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "gl_device_impl.h"

namespace hm::gl {
namespace {

std::string gl_str(const GlApi& gl, GLenum name) {
    const auto* s = reinterpret_cast<const char*>(gl.GetString(name));
    return s ? s : "?";
}

}  // namespace

uint64_t ProgramCache::key_of(const std::vector<GlslStage>& stages) {
    uint64_t h = 0xcbf29ce484222325ull;
    for (const GlslStage& s : stages) {
        const GLenum type = s.type;
        const uint64_t length = s.source.size();
        h = rhi::fnv1a64(std::as_bytes(std::span(&type, 1)), h);
        h = rhi::fnv1a64(std::as_bytes(std::span(&length, 1)), h);
        h = rhi::fnv1a64(std::as_bytes(std::span(s.source.data(), s.source.size())), h);
    }
    return h;
}

std::vector<std::byte> ProgramCache::encode(const Table& table) {
    // Sorted by key, so the same table always encodes to the same bytes (store() skips a
    // rewrite of an unchanged file by its checksum).
    std::vector<uint64_t> keys;
    for (const auto& [k, e] : table) keys.push_back(k);
    std::sort(keys.begin(), keys.end());
    std::vector<std::byte> out;
    rhi::append_pod<uint32_t>(out, uint32_t(keys.size()));
    for (uint64_t k : keys) {
        const Entry& e = table.at(k);
        rhi::append_pod<uint64_t>(out, k);
        rhi::append_pod<uint32_t>(out, e.format);
        rhi::append_pod<uint32_t>(out, uint32_t(e.binary.size()));
        out.insert(out.end(), e.binary.begin(), e.binary.end());
    }
    return out;
}

ProgramCache::Table ProgramCache::decode(const std::vector<std::byte>& payload) {
    size_t at = 0;
    auto take = [&](void* dst, size_t n, const char* what) {
        if (payload.size() - at < n)
            throw rhi::Error(rhi::ErrorCode::Driver,
                             std::string("the program table ends inside ") + what + " (" + std::to_string(payload.size()) + " bytes)");
        std::memcpy(dst, payload.data() + at, n);
        at += n;
    };
    uint32_t count = 0;
    take(&count, sizeof count, "its entry count");
    Table table;
    for (uint32_t i = 0; i < count; ++i) {
        uint64_t key = 0;
        Entry e;
        uint32_t length = 0;
        take(&key, sizeof key, "an entry's key");
        take(&e.format, sizeof e.format, "an entry's format");
        take(&length, sizeof length, "an entry's length");
        if (payload.size() - at < length)
            throw rhi::Error(rhi::ErrorCode::Driver, "the program table's entry " + std::to_string(i) + " claims " +
                                                         std::to_string(length) + " bytes, " + std::to_string(payload.size() - at) +
                                                         " remain");
        e.binary.assign(payload.begin() + std::ptrdiff_t(at), payload.begin() + std::ptrdiff_t(at + length));
        at += length;
        table[key] = std::move(e);
    }
    if (at != payload.size())
        throw rhi::Error(rhi::ErrorCode::Driver, "the program table has " + std::to_string(payload.size() - at) + " trailing bytes");
    return table;
}

ProgramCache::ProgramCache(GlDevice& device, const std::string& dir, rhi::PipelineCacheStatus& status) : device_(device) {
    if (dir.empty()) {
        status.note = "off (DeviceDesc::pipeline_cache_dir is empty)";
        return;
    }
    const GlApi& gl = device.gl();
    GLint n = 0;
    gl.GetIntegerv(GL_NUM_PROGRAM_BINARY_FORMATS, &n);
    if (n <= 0) {
        status.note = "off: this GL driver offers no program binary format (GL_NUM_PROGRAM_BINARY_FORMATS is 0)";
        return;
    }
    formats_.resize(size_t(n));
    gl.GetIntegerv(GL_PROGRAM_BINARY_FORMATS, formats_.data());
    const std::string identity = "OpenGL | " + gl_str(gl, GL_VENDOR) + " | " + gl_str(gl, GL_RENDERER) + " | " + gl_str(gl, GL_VERSION) +
                                 " | GLSL " + gl_str(gl, GL_SHADING_LANGUAGE_VERSION) + " | context " + device.info().context;
    file_.emplace(dir, std::string("gl-") + device.info().context, identity);
    status.path = file_->path();
    std::string problem;
    if (auto payload = file_->load(problem)) {
        try {
            table_ = decode(*payload);
            status.loaded = true;
            status.loaded_bytes = payload->size();
        } catch (const rhi::Error& e) {
            problem = file_->path() + ": " + e.what() + "; ignored, programs are compiled from source (the file is replaced at exit)";
        }
    }
    if (!problem.empty()) {
        status.note = problem;
        device.report(rhi::MessageSeverity::Warning, rhi::MessageType::Other, "GL pipeline cache: " + problem);
    }
}

GLuint ProgramCache::program(const std::string& pipeline_name, const std::vector<GlslStage>& stages) {
    if (!file_) return build_program(device_.gl(), pipeline_name, stages);
    const GlApi& gl = device_.gl();
    const uint64_t key = key_of(stages);
    if (auto it = table_.find(key); it != table_.end()) {
        const Entry& e = it->second;
        if (std::find(formats_.begin(), formats_.end(), GLint(e.format)) != formats_.end()) {
            const GLuint program = gl.CreateProgram();
            gl.ProgramBinary(program, GLenum(e.format), e.binary.data(), GLsizei(e.binary.size()));
            GLint ok = 0;
            gl.GetProgramiv(program, GL_LINK_STATUS, &ok);
            if (ok) {
                used_.insert(key);
                return program;
            }
            gl.DeleteProgram(program);
        }
        // A driver may refuse a binary it wrote (the spec allows it); compile and replace it.
        device_.report(rhi::MessageSeverity::Info, rhi::MessageType::Performance,
                       "GL pipeline cache: the driver refused the cached binary of '" + pipeline_name + "'; compiled from source");
        table_.erase(it);
        changed_ = true;
    }
    const GLuint program = build_program(gl, pipeline_name, stages, /*retrievable=*/true);
    GLint length = 0;
    gl.GetProgramiv(program, GL_PROGRAM_BINARY_LENGTH, &length);
    if (length > 0) {
        Entry e;
        e.binary.resize(size_t(length));
        GLsizei written = 0;
        GLenum format = 0;
        gl.GetProgramBinary(program, length, &written, &format, e.binary.data());
        if (written > 0) {
            e.binary.resize(size_t(written));
            e.format = format;
            table_[key] = std::move(e);
            used_.insert(key);
            changed_ = true;
        }
    }
    return program;
}

void ProgramCache::save() {
    if (!file_ || !changed_) return;
    std::vector<std::byte> payload = encode(table_);
    if (payload.size() > kMaxBytes) {
        std::erase_if(table_, [&](const auto& entry) { return !used_.count(entry.first); });
        payload = encode(table_);
    }
    std::string problem;
    if (!file_->store(payload, problem)) std::fprintf(stderr, "warning: GL %s\n", problem.c_str());
    changed_ = false;
}

}  // namespace hm::gl
