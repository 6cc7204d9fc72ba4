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
    if (desc.size == 0) throw rhi::Error("GL backend: buffer " + quoted(desc.name) + " has size 0");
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
        throw rhi::Error("GL backend: cannot allocate buffer " + quoted(desc.name) + " of " + std::to_string(desc.size) + " bytes (" +
                         (e == GL_OUT_OF_MEMORY ? std::string("out of memory") : "GL error " + std::to_string(e)) + ")");
    }
    if (desc.memory == rhi::Memory::Upload) {
        mapped_ = static_cast<std::byte*>(gl.MapNamedBufferRange(
            id_, 0, static_cast<GLsizeiptr>(desc.size), GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT));
        if (!mapped_) {
            gl.DeleteBuffers(1, &id_);
            throw rhi::Error("GL backend: cannot map Upload buffer " + quoted(desc.name) + " persistently");
        }
    }
    device_.label(GL_BUFFER, id_, desc.name);
    device_.check_errors("create_buffer (glNamedBufferStorage)");
    device_.memory_allocated(desc.size);
}

GlBuffer::~GlBuffer() {
    if (mapped_) device_.gl().UnmapNamedBuffer(id_);
    device_.gl().DeleteBuffers(1, &id_);
    device_.memory_freed(desc_.size);
}

// ---- Texture ----------------------------------------------------------------------------------
GlTexture::GlTexture(GlDevice& device, const rhi::TextureDesc& desc)
    : rhi::Texture(desc), device_(device), live_(device), target_(gl_texture_target(desc.type)),
      format_(gl_format(desc.format)) {
    const std::string who = "GL backend: texture " + quoted(desc.name);
    if (desc.width == 0 || desc.height == 0 || desc.layers == 0 || desc.mips == 0)
        throw rhi::Error(who + " has a zero width, height, layer count or mip count");
    const uint32_t max_mips = std::bit_width(std::max(desc.width, desc.height));
    if (desc.mips > max_mips)
        throw rhi::Error(who + " asks for " + std::to_string(desc.mips) + " mips; " + std::to_string(desc.width) + "x" +
                         std::to_string(desc.height) + " has at most " + std::to_string(max_mips));
    if (desc.type == rhi::TextureType::Cube && (desc.layers != 6 || desc.width != desc.height))
        throw rhi::Error(who + ": a cube needs layers = 6 and width = height");
    if (desc.type == rhi::TextureType::Tex2D && desc.layers != 1)
        throw rhi::Error(who + ": Tex2D has layers = 1; use TextureType::Tex2DArray for layers");
    if ((desc.usage & rhi::kTextureStorage) &&
        (rhi::is_srgb(desc.format) || rhi::is_depth(desc.format) || rhi::is_compressed(desc.format)))
        throw rhi::Error(who + ": format " + rhi::to_string(desc.format) +
                         " cannot be a storage image; use a linear uncompressed format");
    if ((desc.usage & rhi::kTextureRenderTarget) && rhi::is_compressed(desc.format))
        throw rhi::Error(who + ": a compressed format cannot be a render target");

    const uint32_t max_size = device_.info().max_texture_size;
    if (desc.width > max_size || desc.height > max_size)
        throw rhi::Error(who + ": " + std::to_string(desc.width) + "x" + std::to_string(desc.height) +
                         " exceeds this device's largest texture (" + std::to_string(max_size) + " per side)");
    const GlApi& gl = device_.gl();
    gl.CreateTextures(target_, 1, &id_);
    const auto w = static_cast<GLsizei>(desc.width), h = static_cast<GLsizei>(desc.height);
    while (gl.GetError() != GL_NO_ERROR) {}
    if (desc.type == rhi::TextureType::Tex2DArray)
        gl.TextureStorage3D(id_, static_cast<GLsizei>(desc.mips), format_.internal, w, h, static_cast<GLsizei>(desc.layers));
    else
        gl.TextureStorage2D(id_, static_cast<GLsizei>(desc.mips), format_.internal, w, h);
    if (const GLenum e = gl.GetError(); e != GL_NO_ERROR) {
        gl.DeleteTextures(1, &id_);
        throw rhi::Error(who + ": cannot allocate its storage (" +
                         (e == GL_OUT_OF_MEMORY ? std::string("out of memory") : "GL error " + std::to_string(e)) + ")");
    }
    device_.label(GL_TEXTURE, id_, desc.name);
    device_.check_errors("create_texture (glTextureStorage)");
    device_.memory_allocated(storage_bytes());
}

GlTexture::~GlTexture() {
    device_.forget_texture(*this);
    device_.gl().DeleteTextures(1, &id_);
    device_.memory_freed(storage_bytes());
}

uint64_t GlTexture::storage_bytes() const {
    uint64_t bytes = 0;
    for (uint32_t m = 0; m < desc_.mips; ++m) bytes += uint64_t(image_size(m)) * desc_.layers;
    return bytes;
}

size_t GlTexture::image_size(uint32_t mip) const {
    const size_t w = width(mip), h = height(mip);
    if (format_.compressed) return ((w + 3) / 4) * ((h + 3) / 4) * rhi::texel_size(desc_.format);
    return w * h * rhi::texel_size(desc_.format);
}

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

GlSampler::~GlSampler() { device_.gl().DeleteSamplers(1, &id_); }

// ---- Shader -----------------------------------------------------------------------------------
GlShader::GlShader(GlDevice& device, const rhi::ShaderDesc& desc) : rhi::Shader(desc), live_(device) {
    if (desc.spirv.size() < 5 || desc.spirv[0] != 0x07230203u)
        throw rhi::Error("GL backend: shader " + quoted(desc.name) + " is not SPIR-V (missing magic number)");
    if (desc.stage != rhi::kStageVertex && desc.stage != rhi::kStageFragment && desc.stage != rhi::kStageCompute)
        throw rhi::Error("GL backend: shader " + quoted(desc.name) + " must have exactly one stage");
}

// ---- Bind group layout / group ----------------------------------------------------------------
GlBindGroupLayout::GlBindGroupLayout(GlDevice& device, const rhi::BindGroupLayoutDesc& desc)
    : rhi::BindGroupLayout(desc), live_(device), sorted_(desc.entries) {
    std::sort(sorted_.begin(), sorted_.end(), [](const auto& a, const auto& b) { return a.binding < b.binding; });
    for (size_t i = 1; i < sorted_.size(); ++i)
        if (sorted_[i].binding == sorted_[i - 1].binding)
            throw rhi::Error("GL backend: bind group layout " + quoted(desc.name) + " declares binding " +
                             std::to_string(sorted_[i].binding) + " twice");
}

bool layouts_compatible(const rhi::BindGroupLayout& a, const rhi::BindGroupLayout& b) {
    if (&a == &b) return true;
    const auto& ea = static_cast<const GlBindGroupLayout&>(a).sorted();
    const auto& eb = static_cast<const GlBindGroupLayout&>(b).sorted();
    if (ea.size() != eb.size()) return false;
    for (size_t i = 0; i < ea.size(); ++i) {
        if (ea[i].binding != eb[i].binding || ea[i].type != eb[i].type || ea[i].texture_type != eb[i].texture_type)
            return false;
        if (ea[i].type == rhi::BindingType::StorageTexture && ea[i].storage_format != eb[i].storage_format) return false;
    }
    return true;
}

GlBindGroup::GlBindGroup(GlDevice& device, const rhi::BindGroupDesc& desc) : rhi::BindGroup(desc), live_(device) {
    if (!desc.layout) throw rhi::Error("GL backend: bind group " + quoted(desc.name) + " has no layout");
    const auto& layout = static_cast<const GlBindGroupLayout&>(*desc.layout);
    const std::string who = "GL backend: bind group " + quoted(desc.name) + " (layout " + quoted(layout.name()) + ")";
    for (const rhi::BindGroupEntry& e : desc.entries) {
        const bool known = std::any_of(layout.sorted().begin(), layout.sorted().end(),
                                       [&](const auto& l) { return l.binding == e.binding; });
        if (!known)
            throw rhi::Error(who + ": binding " + std::to_string(e.binding) +
                             " is not in the layout; remove the entry or add it to the layout");
    }
    for (const rhi::BindingLayoutEntry& l : layout.sorted()) {
        const std::string at = who + " binding " + std::to_string(l.binding) + " (" + rhi::to_string(l.type) + ")";
        const rhi::BindGroupEntry* e = nullptr;
        for (const rhi::BindGroupEntry& x : desc.entries)
            if (x.binding == l.binding) {
                if (e) throw rhi::Error(at + " has two entries; give it one");
                e = &x;
            }
        if (!e) throw rhi::Error(at + " has no entry; every layout binding needs one");
        Resolved r;
        r.type = l.type;
        switch (l.type) {
            case rhi::BindingType::UniformBuffer:
            case rhi::BindingType::StorageBuffer: {
                const bool ubo = l.type == rhi::BindingType::UniformBuffer;
                if (!e->buffer || e->texture) throw rhi::Error(at + " needs a buffer (and no texture)");
                const auto& b = static_cast<const GlBuffer&>(*e->buffer);
                const uint32_t need = ubo ? rhi::kBufferUniform : rhi::kBufferStorage;
                if (!(b.desc().usage & need))
                    throw rhi::Error(at + ": buffer " + quoted(b.name()) + " lacks usage " +
                                     (ubo ? "kBufferUniform" : "kBufferStorage"));
                if (e->offset >= b.desc().size || e->offset + e->size > b.desc().size)
                    throw rhi::Error(at + ": range [" + std::to_string(e->offset) + ", +" + std::to_string(e->size) +
                                     ") is outside buffer " + quoted(b.name()));
                const GLint align = ubo ? device.limits().ubo_offset_alignment : device.limits().ssbo_offset_alignment;
                if (e->offset % static_cast<uint64_t>(align) != 0)
                    throw rhi::Error(at + ": offset " + std::to_string(e->offset) + " is not a multiple of " +
                                     std::to_string(align) + " (GL_" + (ubo ? "UNIFORM" : "SHADER_STORAGE") +
                                     "_BUFFER_OFFSET_ALIGNMENT)");
                r.buffer = b.id();
                r.offset = static_cast<GLintptr>(e->offset);
                r.size = static_cast<GLsizeiptr>(e->size ? e->size : b.desc().size - e->offset);
                break;
            }
            case rhi::BindingType::SampledTexture:
            case rhi::BindingType::StorageTexture: {
                const bool sampled = l.type == rhi::BindingType::SampledTexture;
                if (!e->texture || e->buffer) throw rhi::Error(at + " needs a texture (and no buffer)");
                const auto& t = static_cast<const GlTexture&>(*e->texture);
                if (t.desc().type != l.texture_type)
                    throw rhi::Error(at + ": texture " + quoted(t.name()) + " is " + rhi::to_string(t.desc().type) +
                                     " but the layout declares " + rhi::to_string(l.texture_type));
                if (!(t.desc().usage & (sampled ? rhi::kTextureSampled : rhi::kTextureStorage)))
                    throw rhi::Error(at + ": texture " + quoted(t.name()) + " lacks usage " +
                                     (sampled ? "kTextureSampled" : "kTextureStorage"));
                r.texture = t.id();
                if (sampled) {
                    if (!e->sampler) throw rhi::Error(at + " needs a sampler (combined image sampler)");
                    r.sampler = static_cast<const GlSampler&>(*e->sampler).id();
                } else {
                    if (e->mip >= t.desc().mips)
                        throw rhi::Error(at + ": mip " + std::to_string(e->mip) + " but texture " + quoted(t.name()) +
                                         " has " + std::to_string(t.desc().mips));
                    r.mip = static_cast<GLint>(e->mip);
                    // image2D binds one layer; image2DArray / imageCube bind them all.
                    r.layered = l.texture_type == rhi::TextureType::Tex2D ? GL_FALSE : GL_TRUE;
                    r.image_format = gl_image_format(l.storage_format);
                    has_storage_ = true;
                }
                break;
            }
        }
        if (l.type == rhi::BindingType::StorageBuffer) has_storage_ = true;
        resolved_.push_back(r);
    }
}

// ---- Pipeline ---------------------------------------------------------------------------------
void GlPipeline::build_slots(GlDevice& device) {
    if (layout_.groups.size() > rhi::kMaxBindGroups)
        throw rhi::Error("GL backend: pipeline '" + name() + "' has " + std::to_string(layout_.groups.size()) +
                         " bind groups; at most " + std::to_string(rhi::kMaxBindGroups));
    if (layout_.push_constant_size > rhi::kMaxPushConstantBytes)
        throw rhi::Error("GL backend: pipeline '" + name() + "' push constants are " +
                         std::to_string(layout_.push_constant_size) + " bytes; at most " +
                         std::to_string(rhi::kMaxPushConstantBytes));
    slots_ = build_slot_table(layout_);
    const GlLimits& lim = device.limits();
    auto check = [&](uint32_t used, GLint max, const char* what) {
        if (used > static_cast<uint32_t>(max))
            throw rhi::Error("GL backend: pipeline '" + name() + "' needs " + std::to_string(used) + " " + what +
                             "; this GL has " + std::to_string(max));
    };
    check(slots_.ubo_count + (layout_.push_constant_size ? 1 : 0), lim.max_ubo_bindings, "uniform buffer binding points");
    check(slots_.ssbo_count, lim.max_ssbo_bindings, "shader storage binding points");
    check(slots_.texture_count, lim.max_texture_units, "texture units");
    check(slots_.image_count, lim.max_image_units, "image units");
    for (const SlotAssignment& a : slots_.entries) {
        set_slots_[a.set].push_back(a.slot);
        if (a.type == rhi::BindingType::StorageBuffer || a.type == rhi::BindingType::StorageTexture)
            writes_storage_ = true;
    }
}

GlPipeline::GlPipeline(GlDevice& device, const rhi::GraphicsPipelineDesc& desc)
    : rhi::Pipeline(desc.name, false, desc.layout), device_(device), live_(device), graphics_(desc),
      topology_(gl_topology(desc.topology)) {
    const std::string who = "GL backend: pipeline '" + desc.name + "'";
    if (!desc.vertex || desc.vertex->stage() != rhi::kStageVertex)
        throw rhi::Error(who + " needs a vertex shader in GraphicsPipelineDesc::vertex");
    if (desc.fragment && desc.fragment->stage() != rhi::kStageFragment)
        throw rhi::Error(who + ": GraphicsPipelineDesc::fragment '" + desc.fragment->name() + "' is not a fragment shader");
    if (!desc.blend.empty() && desc.blend.size() != desc.color_formats.size())
        throw rhi::Error(who + " has " + std::to_string(desc.blend.size()) + " blend states for " +
                         std::to_string(desc.color_formats.size()) + " colour targets; give one each or none");
    if (desc.color_formats.size() > static_cast<size_t>(device.limits().max_color_attachments))
        throw rhi::Error(who + " has too many colour targets");
    for (const rhi::VertexAttribute& a : desc.attributes)
        if (a.buffer >= desc.vertex_buffers.size())
            throw rhi::Error(who + ": attribute at location " + std::to_string(a.location) + " reads vertex buffer " +
                             std::to_string(a.buffer) + ", which vertex_buffers does not describe");

    rhi::validate_layout(desc.vertex->name(), rhi::kStageVertex, desc.vertex->spirv(), desc.layout);
    if (desc.fragment) rhi::validate_layout(desc.fragment->name(), rhi::kStageFragment, desc.fragment->spirv(), desc.layout);
    build_slots(device);

    std::vector<GlslStage> stages;
    stages.push_back({GL_VERTEX_SHADER, desc.vertex->name(),
                      translate_to_glsl(desc.vertex->name(), rhi::kStageVertex, desc.vertex->spirv(), slots_)});
    if (desc.fragment)
        stages.push_back({GL_FRAGMENT_SHADER, desc.fragment->name(),
                          translate_to_glsl(desc.fragment->name(), rhi::kStageFragment, desc.fragment->spirv(), slots_)});
    for (const GlslStage& s : stages) dump_glsl_if_requested(desc.name, s);

    const GlApi& gl = device.gl();
    program_ = build_program(gl, desc.name, stages);
    base_instance_location_ = gl.GetUniformLocation(program_, "SPIRV_Cross_BaseInstance");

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

GlPipeline::GlPipeline(GlDevice& device, const rhi::ComputePipelineDesc& desc)
    : rhi::Pipeline(desc.name, true, desc.layout), device_(device), live_(device) {
    if (!desc.compute || desc.compute->stage() != rhi::kStageCompute)
        throw rhi::Error("GL backend: compute pipeline '" + desc.name + "' needs a compute shader");
    rhi::validate_layout(desc.compute->name(), rhi::kStageCompute, desc.compute->spirv(), desc.layout);
    build_slots(device);
    GlslStage stage{GL_COMPUTE_SHADER, desc.compute->name(),
                    translate_to_glsl(desc.compute->name(), rhi::kStageCompute, desc.compute->spirv(), slots_)};
    dump_glsl_if_requested(desc.name, stage);
    program_ = build_program(device.gl(), desc.name, {stage});
    device.label(GL_PROGRAM, program_, desc.name);
    device.check_errors("create_compute_pipeline");
}

GlPipeline::~GlPipeline() {
    if (vao_) device_.gl().DeleteVertexArrays(1, &vao_);
    device_.gl().DeleteProgram(program_);
}

}  // namespace hm::gl
