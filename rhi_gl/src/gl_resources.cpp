#include "gl_resources.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "gl_device_impl.h"
#include "hm/rhi/reflection.h"

namespace hm::gl {

namespace {

// GL 4.6 / ARB_texture_filter_anisotropic / EXT_texture_filter_anisotropic share the value;
// glcorearb.h only names it in its 4.6 section.
constexpr GLenum kTextureMaxAnisotropy = 0x84FE;

std::string quoted(const std::string& name) { return "'" + (name.empty() ? std::string("(unnamed)") : name) + "'"; }

}  // namespace

LiveToken::LiveToken(GlDevice& device) : device_(device) { device_.object_created(); }
LiveToken::~LiveToken() { device_.object_destroyed(); }

// ---- Buffer -----------------------------------------------------------------------------------
GlBuffer::GlBuffer(GlDevice& device, const rhi::BufferDesc& desc) : rhi::Buffer(desc), device_(device), live_(device) {
    const GlApi& gl = device_.gl();
    gl.CreateBuffers(1, &id_);
    // DYNAMIC_STORAGE everywhere: write_buffer on GpuOnly uses glNamedBufferSubData (GL's own
    // staging), and tests may also write Upload/Readback buffers that way.
    GLbitfield flags = GL_DYNAMIC_STORAGE_BIT;
    if (desc.memory == rhi::Memory::Upload) flags |= GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT;
    if (desc.memory == rhi::Memory::Readback) flags |= GL_CLIENT_STORAGE_BIT;
    while (gl.GetError() != GL_NO_ERROR) {}  // so the check below sees only this allocation
    gl.NamedBufferStorage(id_, static_cast<GLsizeiptr>(desc.size), nullptr, flags);
    if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) {
        gl.DeleteBuffers(1, &id_);
        throw rhi::Error(rhi::ErrorCode::Driver,
                         "GL backend: cannot allocate buffer " + quoted(desc.name) + " of " + std::to_string(desc.size) + " bytes (" +
                             (e == GL_OUT_OF_MEMORY ? std::string("out of memory") : "GL error " + std::to_string(e)) + ")");
    }
    if (desc.memory == rhi::Memory::Upload) {
        mapped_ = static_cast<std::byte*>(gl.MapNamedBufferRange(id_, 0, static_cast<GLsizeiptr>(desc.size),
                                                                 GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT));
        if (!mapped_) {
            gl.DeleteBuffers(1, &id_);
            throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: cannot map Upload buffer " + quoted(desc.name) + " persistently");
        }
    }
    device_.label(GL_BUFFER, id_, desc.name);
    device_.check_errors("create_buffer (glNamedBufferStorage)");
    device_.memory_allocated(desc.size);
}

// The GL names are deleted once the submissions made so far completed (GlDevice::defer).
GlBuffer::~GlBuffer() {
    device_.defer([d = &device_, id = id_, mapped = mapped_ != nullptr, bytes = desc_.size] {
        if (mapped) d->gl().UnmapNamedBuffer(id);
        d->gl().DeleteBuffers(1, &id);
        d->memory_freed(bytes);
    });
}

// ---- Texture ----------------------------------------------------------------------------------
GlTexture::GlTexture(GlDevice& device, const rhi::TextureDesc& desc)
    : rhi::Texture(desc),
      device_(device),
      live_(device),
      target_(desc.samples > 1 ? GLenum(GL_TEXTURE_2D_MULTISAMPLE) : gl_texture_target(desc.type)),
      format_(gl_format(desc.format)) {
    const std::string who = "GL backend: texture " + quoted(desc.name);
    const GlApi& gl = device_.gl();
    gl.CreateTextures(target_, 1, &id_);
    const auto w = static_cast<GLsizei>(desc.width), h = static_cast<GLsizei>(desc.height);
    while (gl.GetError() != GL_NO_ERROR) {}
    if (desc.samples > 1)
        gl.TextureStorage2DMultisample(id_, static_cast<GLsizei>(desc.samples), format_.internal, w, h, GL_TRUE);
    else if (desc.type == rhi::TextureType::Tex2DArray)
        gl.TextureStorage3D(id_, static_cast<GLsizei>(desc.mips), format_.internal, w, h, static_cast<GLsizei>(desc.layers));
    else
        gl.TextureStorage2D(id_, static_cast<GLsizei>(desc.mips), format_.internal, w, h);
    if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) {
        gl.DeleteTextures(1, &id_);
        throw rhi::Error(rhi::ErrorCode::Driver,
                         who + ": cannot allocate its storage (" +
                             (e == GL_OUT_OF_MEMORY ? std::string("out of memory") : "GL error " + std::to_string(e)) + ")");
    }
    device_.label(GL_TEXTURE, id_, desc.name);
    device_.check_errors("create_texture (glTextureStorage)");
    device_.memory_allocated(storage_bytes());
}

GlTexture::~GlTexture() {
    // The cache is keyed by address, which a new texture may reuse: forget it now.
    device_.forget_texture(*this);
    device_.defer([d = &device_, id = id_, bytes = storage_bytes()] {
        d->gl().DeleteTextures(1, &id);
        d->memory_freed(bytes);
    });
}

uint64_t GlTexture::storage_bytes() const {
    uint64_t bytes = 0;
    for (uint32_t m = 0; m < desc_.mips; ++m) bytes += uint64_t(image_size(m)) * desc_.layers;
    return bytes * desc_.samples;
}

size_t GlTexture::image_size(uint32_t mip) const { return rhi::image_bytes(desc_.format, width(mip), height(mip)); }

// ---- Sampler ----------------------------------------------------------------------------------
GlSampler::GlSampler(GlDevice& device, const rhi::SamplerDesc& desc) : rhi::Sampler(desc), device_(device), live_(device) {
    const GlApi& gl = device_.gl();
    gl.CreateSamplers(1, &id_);
    gl.SamplerParameteri(id_, GL_TEXTURE_MIN_FILTER, static_cast<GLint>(gl_min_filter(desc.min_filter, desc.mip_filter)));
    gl.SamplerParameteri(id_, GL_TEXTURE_MAG_FILTER, desc.mag_filter == rhi::Filter::Linear ? GL_LINEAR : GL_NEAREST);
    gl.SamplerParameteri(id_, GL_TEXTURE_WRAP_S, static_cast<GLint>(gl_wrap(desc.wrap_u)));
    gl.SamplerParameteri(id_, GL_TEXTURE_WRAP_T, static_cast<GLint>(gl_wrap(desc.wrap_v)));
    gl.SamplerParameteri(id_, GL_TEXTURE_WRAP_R, static_cast<GLint>(gl_wrap(desc.wrap_w)));
    gl.SamplerParameterf(id_, GL_TEXTURE_MIN_LOD, desc.min_lod);
    gl.SamplerParameterf(id_, GL_TEXTURE_MAX_LOD, desc.max_lod);
    if (desc.max_anisotropy > 1.0f && device_.info().max_anisotropy > 1.0f)
        gl.SamplerParameterf(id_, kTextureMaxAnisotropy, std::min(desc.max_anisotropy, device_.info().max_anisotropy));
    if (desc.compare) {
        gl.SamplerParameteri(id_, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
        gl.SamplerParameteri(id_, GL_TEXTURE_COMPARE_FUNC, static_cast<GLint>(gl_compare(*desc.compare)));
    }
    // Vulkan's VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE / _TRANSPARENT_BLACK.
    const float white[4] = {1, 1, 1, 1}, black[4] = {0, 0, 0, 0};
    gl.SamplerParameterfv(id_, GL_TEXTURE_BORDER_COLOR, desc.border_white ? white : black);
    device_.label(GL_SAMPLER, id_, desc.name);
    device_.check_errors("create_sampler");
}

GlSampler::~GlSampler() {
    device_.forget_handles(0, id_);
    device_.defer([d = &device_, id = id_] { d->gl().DeleteSamplers(1, &id); });
}

// ---- Shader -----------------------------------------------------------------------------------
GlShader::GlShader(GlDevice& device, const rhi::ShaderDesc& desc) : rhi::Shader(desc), live_(device) {}

// ---- Bind group layout / group ----------------------------------------------------------------
GlBindGroupLayout::GlBindGroupLayout(GlDevice& device, const rhi::BindGroupLayoutDesc& desc)
    : rhi::BindGroupLayout(desc), live_(device), sorted_(desc.entries) {
    std::sort(sorted_.begin(), sorted_.end(), [](const auto& a, const auto& b) { return a.binding < b.binding; });
}

GlBindGroup::GlBindGroup(GlDevice& device, const rhi::BindGroupDesc& desc) : rhi::BindGroup(desc), device_(device), live_(device) {
    const auto& layout = static_cast<const GlBindGroupLayout&>(*desc.layout);
    for (const rhi::BindingLayoutEntry& l : layout.sorted()) {
        if (l.array_count > 0) {
            resolved_.push_back(texture_handles(desc, l));
            continue;
        }
        const rhi::BindGroupEntry& e =
            *std::find_if(desc.entries.begin(), desc.entries.end(), [&](const rhi::BindGroupEntry& x) { return x.binding == l.binding; });
        Resolved r;
        r.type = l.type;
        switch (l.type) {
            case rhi::BindingType::UniformBuffer:
            case rhi::BindingType::StorageBuffer: {
                const auto& b = static_cast<const GlBuffer&>(*e.buffer);
                r.buffer = b.id();
                r.offset = static_cast<GLintptr>(e.offset);
                r.size = static_cast<GLsizeiptr>(e.size ? e.size : b.desc().size - e.offset);
                break;
            }
            case rhi::BindingType::SampledTexture:
                r.texture = static_cast<const GlTexture&>(*e.texture).id();
                r.sampler = static_cast<const GlSampler&>(*e.sampler).id();
                break;
            case rhi::BindingType::StorageTexture:
                r.texture = static_cast<const GlTexture&>(*e.texture).id();
                r.mip = static_cast<GLint>(e.mip);
                // image2D binds one layer; image2DArray / imageCube bind them all.
                r.layered = l.texture_type == rhi::TextureType::Tex2D ? GL_FALSE : GL_TRUE;
                r.image_format = gl_image_format(l.storage_format);
                has_storage_ = true;
                break;
        }
        if (l.type == rhi::BindingType::StorageBuffer) has_storage_ = true;
        resolved_.push_back(r);
    }
    device_.check_errors("create_bind_group");
}

// A texture array (the validation layer allows one only where DeviceInfo::bindless, i.e. with
// GL_ARB_bindless_texture): a storage buffer of array_count 64-bit handles, element i the
// resident handle of the entry written at array_element i, 0 where none is (partially bound:
// such an element is never read). The GLSL reads it as a buffer block of samplers (gl_translate).
GlBindGroup::Resolved GlBindGroup::texture_handles(const rhi::BindGroupDesc& desc, const rhi::BindingLayoutEntry& l) {
    std::vector<GLuint64> table(l.array_count, 0);
    for (const rhi::BindGroupEntry& e : desc.entries) {
        if (e.binding != l.binding) continue;
        const GLuint64 h =
            device_.acquire_texture_handle(static_cast<const GlTexture&>(*e.texture).id(), static_cast<const GlSampler&>(*e.sampler).id());
        handles_.push_back(h);
        table[e.array_element] = h;
    }
    const GlApi& gl = device_.gl();
    Resolved r;
    r.type = rhi::BindingType::SampledTexture;
    r.handles = true;
    r.size = static_cast<GLsizeiptr>(table.size() * sizeof(GLuint64));
    gl.CreateBuffers(1, &r.buffer);
    gl.NamedBufferStorage(r.buffer, r.size, table.data(), 0);
    device_.label(GL_BUFFER, r.buffer, desc.name + " (texture handles, binding " + std::to_string(l.binding) + ")");
    device_.memory_allocated(uint64_t(r.size));
    handle_buffers_.emplace_back(r.buffer, uint64_t(r.size));
    return r;
}

GlBindGroup::~GlBindGroup() {
    for (GLuint64 h : handles_) device_.release_texture_handle(h);
    for (const auto& [id, bytes] : handle_buffers_)
        device_.defer([d = &device_, id, bytes] {
            d->gl().DeleteBuffers(1, &id);
            d->memory_freed(bytes);
        });
}

// ---- Pipeline ---------------------------------------------------------------------------------
void GlPipeline::build_slots(GlDevice& device) {
    slots_ = build_slot_table(layout_);
    const GlLimits& lim = device.limits();
    auto check = [&](uint32_t used, GLint max, const char* what) {
        if (used > static_cast<uint32_t>(max))
            throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: pipeline '" + name() + "' needs " + std::to_string(used) + " " + what +
                                                         "; this GL has " + std::to_string(max));
    };
    check(slots_.ubo_count, lim.max_ubo_bindings, "uniform buffer binding points");
    check(slots_.ssbo_count, lim.max_ssbo_bindings, "shader storage binding points");
    check(slots_.texture_count, lim.max_texture_units, "texture units");
    check(slots_.image_count, lim.max_image_units, "image units");
    for (const SlotAssignment& a : slots_.entries) set_slots_[a.set].push_back(a.slot);
}

GlPipeline::GlPipeline(GlDevice& device, const rhi::GraphicsPipelineDesc& desc)
    : rhi::Pipeline(desc), device_(device), live_(device), graphics_(desc), topology_(gl_topology(desc.topology)) {
    build_slots(device);

    const TranslatedShader vs = translate_to_glsl(desc.vertex->name(), rhi::kStageVertex, desc.vertex->spirv(), slots_);
    TranslatedShader fs;
    if (desc.fragment) fs = translate_to_glsl(desc.fragment->name(), rhi::kStageFragment, desc.fragment->spirv(), slots_);
    std::vector<GlslStage> stages;
    stages.push_back({GL_VERTEX_SHADER, desc.vertex->name(), vs.glsl});
    if (desc.fragment) stages.push_back({GL_FRAGMENT_SHADER, desc.fragment->name(), fs.glsl});
    for (const GlslStage& s : stages) dump_glsl_if_requested(desc.name, s);

    const GlApi& gl = device.gl();
    program_ = device.program_cache().program(desc.name, stages);
    base_instance_location_ = gl.GetUniformLocation(program_, "SPIRV_Cross_BaseInstance");
    find_push_uniforms(gl, {&vs, &fs});
    mark_used({&vs, &fs});
    writes_storage_ = vs.writes_storage || fs.writes_storage;

    gl.CreateVertexArrays(1, &vao_);
    for (const rhi::VertexAttribute& a : desc.attributes) {
        const GlVertexFormat f = gl_vertex_format(a.format);
        gl.EnableVertexArrayAttrib(vao_, a.location);
        if (f.integer)
            gl.VertexArrayAttribIFormat(vao_, a.location, f.components, f.type, a.offset);
        else
            gl.VertexArrayAttribFormat(vao_, a.location, f.components, f.type, f.normalized ? GL_TRUE : GL_FALSE, a.offset);
        gl.VertexArrayAttribBinding(vao_, a.location, a.buffer);
    }
    for (uint32_t i = 0; i < desc.vertex_buffers.size(); ++i)
        gl.VertexArrayBindingDivisor(vao_, i, desc.vertex_buffers[i].per_instance ? 1 : 0);
    device.label(GL_PROGRAM, program_, desc.name);
    device.label(GL_VERTEX_ARRAY, vao_, desc.name);
    device.check_errors("create_graphics_pipeline");
}

GlPipeline::GlPipeline(GlDevice& device, const rhi::ComputePipelineDesc& desc) : rhi::Pipeline(desc), device_(device), live_(device) {
    build_slots(device);
    const TranslatedShader cs = translate_to_glsl(desc.compute->name(), rhi::kStageCompute, desc.compute->spirv(), slots_);
    GlslStage stage{GL_COMPUTE_SHADER, desc.compute->name(), cs.glsl};
    dump_glsl_if_requested(desc.name, stage);
    program_ = device.program_cache().program(desc.name, {stage});
    find_push_uniforms(device.gl(), {&cs});
    mark_used({&cs});
    writes_storage_ = cs.writes_storage;
    device.label(GL_PROGRAM, program_, desc.name);
    device.check_errors("create_compute_pipeline");
}

void GlPipeline::mark_used(const std::vector<const TranslatedShader*>& stages) {
    std::array<size_t, rhi::kMaxBindGroups> index{};
    for (uint32_t set = 0; set < rhi::kMaxBindGroups; ++set) set_used_[set].assign(set_slots_[set].size(), false);
    for (const SlotAssignment& a : slots_.entries) {
        const size_t j = index[a.set]++;
        for (const TranslatedShader* t : stages)
            for (const auto& [set, binding] : t->used)
                if (set == a.set && binding == a.binding) set_used_[a.set][j] = true;
    }
}

void GlPipeline::find_push_uniforms(const GlApi& gl, const std::vector<const TranslatedShader*>& stages) {
    for (const TranslatedShader* t : stages) {
        for (const PushMember& m : t->push) {
            // Stages that share the block declare the same members (the link checks it).
            if (std::any_of(push_uniforms_.begin(), push_uniforms_.end(), [&](const PushUniform& u) { return u.member.name == m.name; }))
                continue;
            if (m.offset + m.extent() > rhi::kMaxPushConstantBytes)
                throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: pipeline '" + name() + "': push-constant member '" + m.name +
                                                             "' ends at byte " + std::to_string(m.offset + m.extent()) + ", past the " +
                                                             std::to_string(rhi::kMaxPushConstantBytes) + "-byte push-constant range");
            const GLint location = gl.GetUniformLocation(program_, m.name.c_str());
            if (location >= 0) push_uniforms_.push_back({location, m.offset, m.extent(), m});  // -1: unused, the compiler removed it
        }
    }
}

namespace {

// One member's bytes to its uniform. GL takes each element's vectors packed, so members whose
// strides leave gaps (std140 arrays of scalars, mat3 columns) are packed first; bits are copied,
// never converted.
void set_push_uniform(const GlApi& gl, GLuint program, GLint location, const PushMember& m, const std::byte* at) {
    const uint32_t vectors = m.row_major ? m.rows : m.columns, width = m.row_major ? m.columns : m.rows;
    const uint32_t vector_stride = m.columns > 1 ? m.matrix_stride : width * 4;
    const uint32_t element = vectors * width * 4, element_stride = m.array_size > 1 ? m.array_stride : element;
    std::array<uint32_t, rhi::kMaxPushConstantBytes / 4> packed;
    const void* data = at;
    if (vector_stride != width * 4 || element_stride != element) {
        size_t w = 0;
        for (uint32_t a = 0; a < m.array_size; ++a)
            for (uint32_t v = 0; v < vectors && w + width <= packed.size(); ++v, w += width)
                std::memcpy(&packed[w], at + a * element_stride + v * vector_stride, width * 4);
        data = packed.data();
    }
    const auto n = static_cast<GLsizei>(m.array_size);
    const auto* f = static_cast<const GLfloat*>(data);
    if (m.columns > 1) {
        const GLboolean t = m.row_major ? GL_TRUE : GL_FALSE;
        switch (m.columns * 10 + m.rows) {
            case 22: gl.ProgramUniformMatrix2fv(program, location, n, t, f); break;
            case 33: gl.ProgramUniformMatrix3fv(program, location, n, t, f); break;
            case 44: gl.ProgramUniformMatrix4fv(program, location, n, t, f); break;
            case 23: gl.ProgramUniformMatrix2x3fv(program, location, n, t, f); break;
            case 32: gl.ProgramUniformMatrix3x2fv(program, location, n, t, f); break;
            case 24: gl.ProgramUniformMatrix2x4fv(program, location, n, t, f); break;
            case 42: gl.ProgramUniformMatrix4x2fv(program, location, n, t, f); break;
            case 34: gl.ProgramUniformMatrix3x4fv(program, location, n, t, f); break;
            case 43: gl.ProgramUniformMatrix4x3fv(program, location, n, t, f); break;
        }
        return;
    }
    const auto* i = static_cast<const GLint*>(data);
    const auto* u = static_cast<const GLuint*>(data);
    switch (m.kind) {
        case PushMember::Kind::Float: {
            const decltype(gl.ProgramUniform1fv) set[] = {gl.ProgramUniform1fv, gl.ProgramUniform2fv, gl.ProgramUniform3fv,
                                                          gl.ProgramUniform4fv};
            set[m.rows - 1](program, location, n, f);
            break;
        }
        case PushMember::Kind::Int: {
            const decltype(gl.ProgramUniform1iv) set[] = {gl.ProgramUniform1iv, gl.ProgramUniform2iv, gl.ProgramUniform3iv,
                                                          gl.ProgramUniform4iv};
            set[m.rows - 1](program, location, n, i);
            break;
        }
        case PushMember::Kind::Uint: {
            const decltype(gl.ProgramUniform1uiv) set[] = {gl.ProgramUniform1uiv, gl.ProgramUniform2uiv, gl.ProgramUniform3uiv,
                                                           gl.ProgramUniform4uiv};
            set[m.rows - 1](program, location, n, u);
            break;
        }
    }
}

// Copies `n` bytes (a multiple of 4, as every push-constant member's extent) from `now` into
// `held` and says whether they differed: a word loop the compiler keeps inline, where memcmp and
// memcpy of a run-time size are library calls.
bool update_words(std::byte* held, const std::byte* now, uint32_t n) {
    bool changed = false;
    for (uint32_t i = 0; i < n; i += 4) {
        uint32_t x, y;
        std::memcpy(&x, held + i, 4);
        std::memcpy(&y, now + i, 4);
        if (x != y) {
            std::memcpy(held + i, &y, 4);
            changed = true;
        }
    }
    return changed;
}

}  // namespace

void GlPipeline::sync_push_constants(const GlApi& gl, const std::byte* push, uint32_t first, uint32_t end) const {
    const bool known = push_held_known_;
    if (!known) first = 0, end = rhi::kMaxPushConstantBytes;
    for (const PushUniform& u : push_uniforms_) {
        if (u.offset >= end || u.offset + u.extent <= first) continue;
        if (!update_words(push_held_.data() + u.offset, push + u.offset, u.extent) && known) continue;
        set_push_uniform(gl, program_, u.location, u.member, push + u.offset);
    }
    push_held_known_ = true;
}

GlPipeline::~GlPipeline() {
    device_.defer([d = &device_, vao = vao_, program = program_] {
        if (vao) d->gl().DeleteVertexArrays(1, &vao);
        d->gl().DeleteProgram(program);
    });
}

}  // namespace hm::gl
