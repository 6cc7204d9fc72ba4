#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <utility>

#include "gl_commands.h"
#include "gl_device_impl.h"
#include "gl_resources.h"
#include "gl_swapchain.h"
#include "hm/rhi_gl/gl_device.h"

namespace hm::gl {

namespace {

constexpr GLenum kMaxTextureMaxAnisotropy = 0x84FF;  // GL 4.6 / EXT_texture_filter_anisotropic
constexpr int64_t kMaxTextureHandles = 65536;        // DeviceInfo::max_bindless_textures with ARB_bindless_texture

const char* gl_error_name(GLenum e) {
    switch (e) {
        case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
        case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
        case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
        case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
        case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
        case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
        case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
        default: return "unknown GL error";
    }
}

std::string gl_string(const GlApi& gl, GLenum name) {
    const auto* s = reinterpret_cast<const char*>(gl.GetString(name));
    return s ? s : "";
}

}  // namespace

// ---- GlDevice ---------------------------------------------------------------------------------
GlDevice::GlDevice(const rhi::DeviceDesc& desc) : desc_(desc), validation_(desc.validation) {
    context_ = create_context(desc);
    gl_ = load_gl_api([this](const char* n) { return context_->get_proc_address(n); }, context_->kind());
    GLint major = 0, minor = 0;
    gl_.GetIntegerv(GL_MAJOR_VERSION, &major);
    gl_.GetIntegerv(GL_MINOR_VERSION, &minor);
    if (major * 10 + minor < 45)
        throw rhi::Error(rhi::ErrorCode::Driver, std::string("GL context provider '") + context_->kind() + "' gave OpenGL " +
                                                     gl_string(gl_, GL_VERSION) + "; the GL backend needs 4.5 core. " +
                                                     provider_alternatives(desc.gl_context));
    if (validation_) {
        gl_.Enable(GL_DEBUG_OUTPUT);
        // Synchronous, so a message arrives inside the call that caused it and the glGetError
        // check right after can name that call.
        gl_.Enable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
        gl_.DebugMessageCallback(&GlDevice::debug_callback, this);
        gl_.DebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DEBUG_SEVERITY_NOTIFICATION, 0, nullptr, GL_FALSE);
    }
    query_info();
    init_state();
    spare_streams_.reserve(kSpareStreams);
    program_cache_ = std::make_unique<ProgramCache>(*this, desc.pipeline_cache_dir, info_.pipeline_cache);
    check_errors("device creation");
}

GlDevice::~GlDevice() {
    do_wait_idle();
    for (Submission& sub : submissions_) free_results(sub);
    submissions_.clear();
    for (auto& [key, fb] : framebuffers_) gl_.DeleteFramebuffers(1, &fb.fbo);
    framebuffers_.clear();
    if (program_cache_) program_cache_->save();
    if (validation_) {
        gl_.DebugMessageCallback(nullptr, nullptr);
        gl_.Disable(GL_DEBUG_OUTPUT);
    }
    gl_.Finish();
    context_.reset();
}

void GlDevice::query_info() {
    auto get = [&](GLenum e) {
        GLint v = 0;
        gl_.GetIntegerv(e, &v);
        return v;
    };
    std::vector<std::string> extensions;
    for (GLint i = 0, n = get(GL_NUM_EXTENSIONS); i < n; ++i)
        extensions.emplace_back(reinterpret_cast<const char*>(gl_.GetStringi(GL_EXTENSIONS, static_cast<GLuint>(i))));
    auto has = [&](const char* e) { return std::find(extensions.begin(), extensions.end(), e) != extensions.end(); };

    limits_.ubo_offset_alignment = get(GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT);
    limits_.ssbo_offset_alignment = get(GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT);
    limits_.max_ubo_bindings = get(GL_MAX_UNIFORM_BUFFER_BINDINGS);
    limits_.max_ssbo_bindings = get(GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS);
    limits_.max_texture_units = get(GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS);
    limits_.max_image_units = get(GL_MAX_IMAGE_UNITS);
    limits_.max_color_attachments = std::min(get(GL_MAX_COLOR_ATTACHMENTS), get(GL_MAX_DRAW_BUFFERS));
    limits_.draw_parameters = has("GL_ARB_shader_draw_parameters");
    if (has("GL_ARB_texture_filter_anisotropic") || has("GL_EXT_texture_filter_anisotropic") ||
        get(GL_MAJOR_VERSION) * 10 + get(GL_MINOR_VERSION) >= 46)
        gl_.GetFloatv(kMaxTextureMaxAnisotropy, &limits_.max_anisotropy);

    info_.backend = rhi::Backend::GL;
    info_.api_version = "OpenGL " + gl_string(gl_, GL_VERSION);
    info_.device_name = gl_string(gl_, GL_RENDERER);
    info_.driver = gl_string(gl_, GL_VENDOR) + " " + gl_string(gl_, GL_VERSION);
    info_.context = context_->kind();
    info_.presentable = desc_.gl_context == rhi::GlContext::External && desc_.window.has_value();
    info_.depth_clamp = true;  // core since GL 3.2
    // EGL picks its device by the adapter string; OSMesa and a window's context have one
    // renderer each, which must match it too (an unmatched --adapter is an error everywhere).
    if (!desc_.adapter.empty() && info_.device_name.find(desc_.adapter) == std::string::npos)
        throw rhi::Error(rhi::ErrorCode::Driver, std::string("GL (") + context_->kind() + "): the renderer is '" + info_.device_name +
                                                     "', which does not contain the adapter '" + desc_.adapter + "'");
    info_.software = info_.device_name.find("llvmpipe") != std::string::npos || info_.device_name.find("softpipe") != std::string::npos;
    // BC5 maps to RGTC2, core since GL 3.0.
    info_.bc_compression = true;
    // Texture arrays through GL_ARB_bindless_texture (docs/binding-model.md): each array is a
    // storage buffer of resident texture handles. The shaders index it with nonuniformEXT, which
    // GLSL 4.50 cannot say; ARB_bindless_texture allows a non-uniform sampler only where the
    // driver has NV_gpu_shader5 too. llvmpipe has neither: per-material groups there.
    const bool handles = has("GL_ARB_bindless_texture") && gl_.GetTextureSamplerHandleARB && gl_.MakeTextureHandleResidentARB &&
                         gl_.MakeTextureHandleNonResidentARB;
    info_.bindless = handles && has("GL_NV_gpu_shader5");
    info_.bindless_note = !handles                    ? "no GL_ARB_bindless_texture"
                          : !has("GL_NV_gpu_shader5") ? "GL_ARB_bindless_texture but no GL_NV_gpu_shader5 (non-uniform sampler indexing)"
                                                      : "GL_ARB_bindless_texture (resident texture handles in a storage buffer)";
    // One handle is 8 bytes of the array's storage buffer; the renderer asks for far fewer.
    info_.max_bindless_textures =
        info_.bindless ? static_cast<uint32_t>(std::min<int64_t>(kMaxTextureHandles, get(GL_MAX_SHADER_STORAGE_BLOCK_SIZE) / 8)) : 0;
    if (!info_.bindless)
        gl_.GetTextureSamplerHandleARB = nullptr, gl_.MakeTextureHandleResidentARB = nullptr, gl_.MakeTextureHandleNonResidentARB = nullptr;
    info_.max_texture_units = static_cast<uint32_t>(get(GL_MAX_TEXTURE_IMAGE_UNITS));
    info_.max_texture_size = static_cast<uint32_t>(get(GL_MAX_TEXTURE_SIZE));
    info_.subpixel_bits = static_cast<uint32_t>(get(GL_SUBPIXEL_BITS));
    info_.max_anisotropy = std::max(1.0f, limits_.max_anisotropy);
    // Multisampled textures: the counts the driver gives each render-target format the renderer
    // uses (glGetInternalformativ GL_SAMPLES; GL may round a request up to a larger count it
    // has, so only the counts it lists are reported), capped by GL_MAX_SAMPLES.
    const GLint max_samples = get(GL_MAX_SAMPLES);
    auto counts = [&](std::initializer_list<rhi::Format> formats) {
        uint32_t mask = rhi::kKnownSampleCounts;
        for (rhi::Format f : formats) {
            GLint n = 0;
            gl_.GetInternalformativ(GL_TEXTURE_2D_MULTISAMPLE, gl_format(f).internal, GL_NUM_SAMPLE_COUNTS, 1, &n);
            std::vector<GLint> list(size_t(std::max(n, 0)));
            if (n > 0) gl_.GetInternalformativ(GL_TEXTURE_2D_MULTISAMPLE, gl_format(f).internal, GL_SAMPLES, n, list.data());
            uint32_t has = 1;
            for (GLint c : list)
                if (c <= max_samples && c > 0 && c <= 8) has |= uint32_t(c);
            mask &= has;
        }
        return mask & rhi::kKnownSampleCounts;
    };
    info_.color_sample_counts = counts({rhi::Format::RGBA8, rhi::Format::RGBA8_SRGB, rhi::Format::RGBA16F, rhi::Format::RGBA32F});
    info_.depth_sample_counts = counts({rhi::Format::D32F});
    info_.depth_resolve = true;
    info_.draw_indirect_count = (get(GL_MAJOR_VERSION) * 10 + get(GL_MINOR_VERSION) >= 46 || has("GL_ARB_indirect_parameters")) &&
                                gl_.MultiDrawElementsIndirectCount != nullptr;
    if (!info_.draw_indirect_count) gl_.MultiDrawElementsIndirectCount = nullptr;
    // Without ARB_shader_draw_parameters gl_BaseInstance is a uniform, which an indirect
    // draw's first_instance (in GPU memory) cannot set.
    info_.indirect_first_instance = limits_.draw_parameters;
    rhi::apply_known_driver_defects(info_, desc_);
    if (!limits_.draw_parameters)
        report(rhi::MessageSeverity::Info, rhi::MessageType::Other,
               "GL backend: no GL_ARB_shader_draw_parameters; first_instance goes through a "
               "uniform (SPIRV_Cross_BaseInstance)");
}

void GlDevice::init_state() {
    // One clip space for both APIs (PLATFORM.md parity rule 1): with the Y flip in the
    // projection, lower-left origin and [0, 1] depth make GL's rows equal Vulkan's, unflipped.
    gl_.ClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    gl_.ProvokingVertex(GL_FIRST_VERTEX_CONVENTION);  // Vulkan's provoking vertex
    gl_.Enable(GL_FRAMEBUFFER_SRGB);                  // sRGB targets encode on write, as in Vulkan
    gl_.Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);         // Vulkan cube sampling is always seamless
    gl_.Enable(GL_PROGRAM_POINT_SIZE);                // Vulkan takes gl_PointSize from the shader
    gl_.Enable(GL_SCISSOR_TEST);                      // Vulkan always scissors
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);            // the RHI's rows are tightly packed
    gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
}

void GlDevice::debug_callback(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei length, const GLchar* message,
                              const void* user) {
    if (severity == GL_DEBUG_SEVERITY_NOTIFICATION) return;
    auto* self = const_cast<GlDevice*>(static_cast<const GlDevice*>(user));
    const rhi::MessageSeverity sev = severity == GL_DEBUG_SEVERITY_HIGH     ? rhi::MessageSeverity::Error
                                     : severity == GL_DEBUG_SEVERITY_MEDIUM ? rhi::MessageSeverity::Warning
                                                                            : rhi::MessageSeverity::Info;
    const char* kind = type == GL_DEBUG_TYPE_ERROR                 ? "error"
                       : type == GL_DEBUG_TYPE_PERFORMANCE         ? "performance"
                       : type == GL_DEBUG_TYPE_DEPRECATED_BEHAVIOR ? "deprecated"
                       : type == GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR  ? "undefined behaviour"
                       : type == GL_DEBUG_TYPE_PORTABILITY         ? "portability"
                                                                   : "other";
    // Performance notes (e.g. "buffer moved to host memory") are classified apart so that tests
    // report them without failing; everything else is a validation or other message.
    const rhi::MessageType message_type = type == GL_DEBUG_TYPE_PERFORMANCE ? rhi::MessageType::Performance
                                          : type == GL_DEBUG_TYPE_ERROR || type == GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR ||
                                                  type == GL_DEBUG_TYPE_DEPRECATED_BEHAVIOR || type == GL_DEBUG_TYPE_PORTABILITY
                                              ? rhi::MessageType::Validation
                                              : rhi::MessageType::Other;
    std::string text(message, length >= 0 ? static_cast<size_t>(length) : std::strlen(message));
    self->report(sev, message_type, std::string("KHR_debug (") + kind + ", id " + std::to_string(id) + "): " + text);
}

void GlDevice::report(rhi::MessageSeverity severity, rhi::MessageType type, std::string text) {
    std::lock_guard lock(messages_mutex_);
    messages_.push_back({severity, std::move(text), type});
}

std::vector<rhi::Message> GlDevice::do_take_messages() {
    std::lock_guard lock(messages_mutex_);
    return std::exchange(messages_, {});
}

void GlDevice::check_errors_slow(const char* what) {
    for (int i = 0; i < 16; ++i) {
        const GLenum e = gl_.GetError();
        if (e == GL_NO_ERROR) return;
        report(rhi::MessageSeverity::Error, rhi::MessageType::Validation,
               std::string("GL backend: glGetError after ") + what + ": " + gl_error_name(e));
    }
}

void GlDevice::label(GLenum identifier, GLuint name, const std::string& text) {
    if (!text.empty()) gl_.ObjectLabel(identifier, name, static_cast<GLsizei>(text.size()), text.data());
}

void GlDevice::barrier_if_needed(GLbitfield reads) {
    const GLbitfield bits = pending_barriers_ & reads;
    if (!bits) return;
    gl_.MemoryBarrier(bits);
    pending_barriers_ &= ~bits;
}

// ---- framebuffers -----------------------------------------------------------------------------
GLuint GlDevice::framebuffer(std::span<const FramebufferAttachment> colors, const FramebufferAttachment* depth) {
    std::vector<uintptr_t> key;
    key.reserve(colors.size() * 3 + 4);
    for (const FramebufferAttachment& a : colors) key.insert(key.end(), {reinterpret_cast<uintptr_t>(a.texture), a.mip, a.layer});
    key.push_back(~uintptr_t{0});
    if (depth) key.insert(key.end(), {reinterpret_cast<uintptr_t>(depth->texture), depth->mip, depth->layer});
    if (auto it = framebuffers_.find(key); it != framebuffers_.end()) return it->second.fbo;

    CachedFramebuffer fb;
    gl_.CreateFramebuffers(1, &fb.fbo);
    auto attach = [&](GLenum point, const FramebufferAttachment& a) {
        // Arrays and cubes attach one layer (face); plain 2D textures have none.
        if (a.texture->desc().type == rhi::TextureType::Tex2D)
            gl_.NamedFramebufferTexture(fb.fbo, point, a.texture->id(), static_cast<GLint>(a.mip));
        else
            gl_.NamedFramebufferTextureLayer(fb.fbo, point, a.texture->id(), static_cast<GLint>(a.mip), static_cast<GLint>(a.layer));
        fb.textures.push_back(a.texture);
    };
    std::vector<GLenum> draw_buffers;
    for (uint32_t i = 0; i < colors.size(); ++i) {
        attach(GL_COLOR_ATTACHMENT0 + i, colors[i]);
        draw_buffers.push_back(GL_COLOR_ATTACHMENT0 + i);
    }
    if (depth) attach(GL_DEPTH_ATTACHMENT, *depth);
    if (draw_buffers.empty()) {
        gl_.NamedFramebufferDrawBuffers(fb.fbo, 1, std::array<GLenum, 1>{GL_NONE}.data());
        gl_.NamedFramebufferReadBuffer(fb.fbo, GL_NONE);
    } else {
        gl_.NamedFramebufferDrawBuffers(fb.fbo, static_cast<GLsizei>(draw_buffers.size()), draw_buffers.data());
        gl_.NamedFramebufferReadBuffer(fb.fbo, GL_COLOR_ATTACHMENT0);
    }
    const GLenum status = gl_.CheckNamedFramebufferStatus(fb.fbo, GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        gl_.DeleteFramebuffers(1, &fb.fbo);
        std::string names;
        for (const GlTexture* t : fb.textures) names += " '" + t->name() + "' (" + rhi::to_string(t->desc().format) + ")";
        throw rhi::Error(
            rhi::ErrorCode::Driver, "GL backend: framebuffer of" + names + " is incomplete (status 0x" + [&] {
                char b[8];
                std::snprintf(b, sizeof b, "%04x", status);
                return std::string(b);
            }() + "); check formats and sizes");
    }
    return framebuffers_.emplace(std::move(key), std::move(fb)).first->second.fbo;
}

// ---- texture handles (GL_ARB_bindless_texture) ----------------------------------------------------
GLuint64 GlDevice::acquire_texture_handle(GLuint texture, GLuint sampler) {
    const GLuint64 handle = gl_.GetTextureSamplerHandleARB(texture, sampler);
    if (handle == 0) {
        check_errors("glGetTextureSamplerHandleARB");
        throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: glGetTextureSamplerHandleARB gave no handle for texture " +
                                                     std::to_string(texture) + " and sampler " + std::to_string(sampler));
    }
    // The same (texture, sampler) gives the same handle, which may be made resident only once.
    Resident& r = resident_[handle];
    if (r.users++ == 0 && !r.resident) {
        gl_.MakeTextureHandleResidentARB(handle);
        r = {texture, sampler, 1, true};
    }
    check_errors("glMakeTextureHandleResidentARB");
    return handle;
}

void GlDevice::release_texture_handle(GLuint64 handle) {
    auto it = resident_.find(handle);
    if (it == resident_.end() || it->second.users == 0 || --it->second.users > 0) return;
    // Non-resident once the submissions that may sample it are done, unless a group took it again.
    defer([this, handle] {
        auto at = resident_.find(handle);
        if (at == resident_.end() || at->second.users > 0) return;
        gl_.MakeTextureHandleNonResidentARB(handle);
        resident_.erase(at);
    });
}

void GlDevice::forget_handles(GLuint texture, GLuint sampler) {
    // GL deletes a handle with its texture or sampler: nothing is left to make non-resident.
    std::erase_if(resident_,
                  [&](const auto& e) { return (texture && e.second.texture == texture) || (sampler && e.second.sampler == sampler); });
}

void GlDevice::forget_texture(const GlTexture& texture) {
    if (!resident_.empty()) forget_handles(texture.id(), 0);
    for (auto it = framebuffers_.begin(); it != framebuffers_.end();) {
        const auto& t = it->second.textures;
        if (std::find(t.begin(), t.end(), &texture) != t.end()) {
            gl_.DeleteFramebuffers(1, &it->second.fbo);
            it = framebuffers_.erase(it);
        } else {
            ++it;
        }
    }
}

// ---- object creation ----------------------------------------------------------------------------
std::unique_ptr<rhi::Buffer> GlDevice::do_create_buffer(const rhi::BufferDesc& desc) { return std::make_unique<GlBuffer>(*this, desc); }
std::unique_ptr<rhi::Texture> GlDevice::do_create_texture(const rhi::TextureDesc& desc) { return std::make_unique<GlTexture>(*this, desc); }
std::unique_ptr<rhi::Sampler> GlDevice::do_create_sampler(const rhi::SamplerDesc& desc) { return std::make_unique<GlSampler>(*this, desc); }
std::unique_ptr<rhi::Shader> GlDevice::do_create_shader(const rhi::ShaderDesc& desc) { return std::make_unique<GlShader>(*this, desc); }
std::unique_ptr<rhi::BindGroupLayout> GlDevice::do_create_bind_group_layout(const rhi::BindGroupLayoutDesc& desc) {
    return std::make_unique<GlBindGroupLayout>(*this, desc);
}
std::unique_ptr<rhi::BindGroup> GlDevice::do_create_bind_group(const rhi::BindGroupDesc& desc) {
    return std::make_unique<GlBindGroup>(*this, desc);
}
std::unique_ptr<rhi::Pipeline> GlDevice::do_create_graphics_pipeline(const rhi::GraphicsPipelineDesc& desc) {
    return std::make_unique<GlPipeline>(*this, desc);
}
std::unique_ptr<rhi::Pipeline> GlDevice::do_create_compute_pipeline(const rhi::ComputePipelineDesc& desc) {
    return std::make_unique<GlPipeline>(*this, desc);
}
std::unique_ptr<rhi::Swapchain> GlDevice::do_create_swapchain(uint32_t width, uint32_t height, bool vsync) {
    // vsync is the window's swap interval, which the window system (GLFW) owns.
    return std::make_unique<GlSwapchain>(*this, width, height);
}

// ---- transfers ----------------------------------------------------------------------------------
void GlDevice::do_write_buffer(rhi::Buffer& buffer, uint64_t offset, std::span<const std::byte> data) {
    auto& b = static_cast<GlBuffer&>(buffer);
    if (b.mapped()) {
        // In place, like Vulkan's host-visible memory: the validation layer has refused the
        // write if a submission not known complete reads this buffer.
        std::memcpy(b.mapped() + offset, data.data(), data.size());
        return;
    }
    // Shader stores are incoherent: order them before this update.
    barrier_if_needed(kBufferTransfer);
    gl_.NamedBufferSubData(b.id(), static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(data.size()), data.data());
    check_errors("write_buffer (glNamedBufferSubData)");
}

void GlDevice::do_write_texture(rhi::Texture& texture, uint32_t mip, uint32_t layer, std::span<const std::byte> data) {
    auto& t = static_cast<GlTexture&>(texture);
    barrier_if_needed(kTextureTransfer);
    const auto w = static_cast<GLsizei>(t.width(mip)), h = static_cast<GLsizei>(t.height(mip));
    const auto level = static_cast<GLint>(mip);
    const GlFormat& f = t.format();
    // Rows go up as given: row 0 is v = 0 on every backend (parity rule 6).
    if (t.desc().type == rhi::TextureType::Tex2D) {
        if (f.compressed)
            gl_.CompressedTextureSubImage2D(t.id(), level, 0, 0, w, h, f.internal, static_cast<GLsizei>(data.size()), data.data());
        else
            gl_.TextureSubImage2D(t.id(), level, 0, 0, w, h, f.format, f.type, data.data());
    } else {
        // DSA treats cube faces as layers 0..5 of a 3D upload.
        const auto z = static_cast<GLint>(layer);
        if (f.compressed)
            gl_.CompressedTextureSubImage3D(t.id(), level, 0, 0, z, w, h, 1, f.internal, static_cast<GLsizei>(data.size()), data.data());
        else
            gl_.TextureSubImage3D(t.id(), level, 0, 0, z, w, h, 1, f.format, f.type, data.data());
    }
    check_errors("write_texture (glTextureSubImage)");
}

std::vector<std::byte> GlDevice::do_read_texture(const rhi::Texture& texture, uint32_t mip, uint32_t layer) {
    const auto& t = static_cast<const GlTexture&>(texture);
    barrier_if_needed(kTextureTransfer);
    std::vector<std::byte> out(t.image_size(mip));
    const auto w = static_cast<GLsizei>(t.width(mip)), h = static_cast<GLsizei>(t.height(mip));
    const GlFormat& f = t.format();
    // Rows come back as stored, row 0 first: the same rows as the Vulkan image (parity rule 1).
    if (f.compressed)
        gl_.GetCompressedTextureSubImage(t.id(), static_cast<GLint>(mip), 0, 0, static_cast<GLint>(layer), w, h, 1,
                                         static_cast<GLsizei>(out.size()), out.data());
    else
        gl_.GetTextureSubImage(t.id(), static_cast<GLint>(mip), 0, 0, static_cast<GLint>(layer), w, h, 1, f.format, f.type,
                               static_cast<GLsizei>(out.size()), out.data());
    check_errors("read_texture (glGetTextureSubImage)");
    return out;
}

std::vector<std::byte> GlDevice::do_read_buffer(const rhi::Buffer& buffer, uint64_t offset, uint64_t size) {
    const auto& b = static_cast<const GlBuffer&>(buffer);
    barrier_if_needed(kBufferTransfer);
    std::vector<std::byte> out(size);
    gl_.GetNamedBufferSubData(b.id(), static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(size), out.data());
    check_errors("read_buffer (glGetNamedBufferSubData)");
    return out;
}

// ---- submission -------------------------------------------------------------------------------
std::unique_ptr<rhi::CommandList> GlDevice::do_begin_commands() { return std::make_unique<GlCommandList>(*this); }

CommandStream GlDevice::take_stream() {
    if (spare_streams_.empty()) return {};
    CommandStream s = std::move(spare_streams_.back());
    spare_streams_.pop_back();
    return s;
}

void GlDevice::recycle_stream(CommandStream&& stream) noexcept {
    stream.clear();
    // Never reallocates (capacity reserved at creation), so it cannot throw.
    if (spare_streams_.size() < kSpareStreams) spare_streams_.push_back(std::move(stream));
}

void GlDevice::do_submit(rhi::CommandList& commands, rhi::SubmissionId id) {
    timers_.clear();
    readbacks_.clear();
    static_cast<GlCommandList&>(commands).execute();
    Submission sub{.id = id, .fence = gl_.FenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0)};
    sub.timers = std::move(timers_);
    sub.readbacks = std::move(readbacks_);
    submissions_.push_back(std::move(sub));
    submitted_id_ = id;
    gl_.Flush();
    check_errors("submit");
}

void GlDevice::read_into_buffer(const GlTexture& t, uint32_t mip, uint32_t layer) {
    barrier_if_needed(kTextureTransfer);
    Readback rb{.size = t.image_size(mip)};
    gl_.CreateBuffers(1, &rb.buffer);
    gl_.NamedBufferStorage(rb.buffer, static_cast<GLsizeiptr>(rb.size), nullptr, GL_CLIENT_STORAGE_BIT);
    const auto w = static_cast<GLsizei>(t.width(mip)), h = static_cast<GLsizei>(t.height(mip));
    const GlFormat& f = t.format();
    // With a pixel-pack buffer bound the copy is queued like a draw; `pixels` is its offset.
    gl_.BindBuffer(GL_PIXEL_PACK_BUFFER, rb.buffer);
    if (f.compressed)
        gl_.GetCompressedTextureSubImage(t.id(), static_cast<GLint>(mip), 0, 0, static_cast<GLint>(layer), w, h, 1,
                                         static_cast<GLsizei>(rb.size), nullptr);
    else
        gl_.GetTextureSubImage(t.id(), static_cast<GLint>(mip), 0, 0, static_cast<GLint>(layer), w, h, 1, f.format, f.type,
                               static_cast<GLsizei>(rb.size), nullptr);
    gl_.BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    readbacks_.push_back(rb);
}

void GlDevice::completed(rhi::SubmissionId id) {
    for (Submission& sub : submissions_) {
        if (sub.id > id) break;
        if (sub.fence) gl_.DeleteSync(std::exchange(sub.fence, nullptr));
    }
    completed_id_ = std::max(completed_id_, id);
    while (!deferred_.empty() && deferred_.front().first <= completed_id_) {
        auto fn = std::move(deferred_.front().second);
        deferred_.pop_front();
        fn();
    }
}

bool GlDevice::do_wait(rhi::SubmissionId id, std::chrono::nanoseconds timeout) {
    if (id <= completed_id_) return true;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (Submission& sub : submissions_) {
        if (sub.id > id) break;
        if (!sub.fence) continue;
        const auto left = std::max(std::chrono::nanoseconds(0), deadline - std::chrono::steady_clock::now());
        const GLenum r = gl_.ClientWaitSync(sub.fence, GL_SYNC_FLUSH_COMMANDS_BIT, static_cast<GLuint64>(left.count()));
        if (r == GL_TIMEOUT_EXPIRED) return false;
        if (r == GL_WAIT_FAILED)
            throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: glClientWaitSync failed on submission " + std::to_string(sub.id));
        completed(sub.id);
    }
    completed(id);
    return true;
}

bool GlDevice::do_is_complete(rhi::SubmissionId id) {
    for (Submission& sub : submissions_) {
        if (sub.id > id || completed_id_ >= id) break;
        if (!sub.fence) continue;
        const GLenum r = gl_.ClientWaitSync(sub.fence, 0, 0);
        if (r != GL_ALREADY_SIGNALED && r != GL_CONDITION_SATISFIED) return false;
        completed(sub.id);
    }
    return completed_id_ >= id;
}

void GlDevice::do_wait_idle() {
    gl_.Finish();
    completed(submitted_id_);
}

void GlDevice::defer(std::function<void()> destroy) {
    if (completed_id_ >= submitted_id_) {
        destroy();
        return;
    }
    deferred_.emplace_back(submitted_id_, std::move(destroy));
}

void GlDevice::free_results(Submission& sub) {
    if (sub.fence) gl_.DeleteSync(std::exchange(sub.fence, nullptr));
    for (PendingTimer& t : sub.timers)
        if (t.queries[0]) gl_.DeleteQueries(2, t.queries);
    for (Readback& rb : sub.readbacks) gl_.DeleteBuffers(1, &rb.buffer);
    sub.timers.clear();
    sub.readbacks.clear();
}

rhi::Device::SubmissionResults GlDevice::do_collect(rhi::SubmissionId id) {
    SubmissionResults out;
    auto it = std::find_if(submissions_.begin(), submissions_.end(), [&](const Submission& s) { return s.id == id; });
    if (it == submissions_.end()) return out;
    for (const PendingTimer& t : it->timers) {
        rhi::TimerResult r{.name = t.name};
        if (t.queries[0]) {
            GLuint64 a = 0, b = 0;
            gl_.GetQueryObjectui64v(t.queries[0], GL_QUERY_RESULT, &a);
            gl_.GetQueryObjectui64v(t.queries[1], GL_QUERY_RESULT, &b);
            r.ms = static_cast<double>(b - a) * 1e-6;
            r.source = rhi::TimerSource::GpuTimestamp;
        } else {
            r.ms = std::chrono::duration<double, std::milli>(t.end - t.start).count();
            r.source = rhi::TimerSource::WallClockFinish;
        }
        out.timers.push_back(std::move(r));
    }
    for (const Readback& rb : it->readbacks) {
        out.readbacks.emplace_back(rb.size);
        gl_.GetNamedBufferSubData(rb.buffer, 0, static_cast<GLsizeiptr>(rb.size), out.readbacks.back().data());
    }
    check_errors("collect (timers, readbacks)");
    free_results(*it);
    submissions_.erase(it);
    return out;
}

// ---- entry point ------------------------------------------------------------------------------
std::unique_ptr<rhi::Device> create_device(const rhi::DeviceDesc& desc) { return std::make_unique<GlDevice>(desc); }

}  // namespace hm::gl
