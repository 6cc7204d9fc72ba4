// GlDevice: owns the context, the loaded entry points, the FBO cache, the push-constant ring
// and the message list. Everything runs on the thread that created the device (GL contexts
// are current on one thread).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "gl_api.h"
#include "gl_commands.h"
#include "gl_context.h"
#include "gl_program_cache.h"
#include "hm/rhi/device.h"

namespace hm::gl {

class GlTexture;

struct GlLimits {
    GLint ubo_offset_alignment = 256;
    GLint ssbo_offset_alignment = 256;
    GLint max_ubo_bindings = 0;
    GLint max_ssbo_bindings = 0;
    GLint max_texture_units = 0;  // combined, all stages
    GLint max_image_units = 0;
    GLint max_color_attachments = 0;
    float max_anisotropy = 0.0f;   // 0: no anisotropic filtering extension
    bool draw_parameters = false;  // ARB_shader_draw_parameters
};

// glMemoryBarrier bits per consumer of earlier shader stores (gl_device.cpp barrier_if_needed).
// A pass (its clears, draws, dispatches and resolves) reads on the device only, as the Vulkan
// backend's pass barrier (ALL_COMMANDS, memory read and write) covers device access only; the
// host-side kinds (buffer and texture updates, pixel buffers, mapped buffers) are made visible
// by the transfer that needs them.
constexpr GLbitfield kPassReads = GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT | GL_ELEMENT_ARRAY_BARRIER_BIT | GL_UNIFORM_BARRIER_BIT |
                                  GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_COMMAND_BARRIER_BIT |
                                  GL_FRAMEBUFFER_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT | GL_ATOMIC_COUNTER_BARRIER_BIT;
constexpr GLbitfield kBufferTransfer = GL_BUFFER_UPDATE_BARRIER_BIT | GL_CLIENT_MAPPED_BUFFER_BARRIER_BIT;
constexpr GLbitfield kTextureTransfer = GL_TEXTURE_UPDATE_BARRIER_BIT | GL_PIXEL_BUFFER_BARRIER_BIT;

// One attachment of a framebuffer-cache key.
struct FramebufferAttachment {
    const GlTexture* texture = nullptr;
    uint32_t mip = 0;
    uint32_t layer = 0;
};

class GlDevice final : public rhi::Device {
public:
    explicit GlDevice(const rhi::DeviceDesc& desc);
    ~GlDevice() override;

    const rhi::DeviceInfo& info() const override { return info_; }
    HM_RHI_DEVICE_OVERRIDES  // every do_ hook of rhi/include/hm/rhi/commands.h
    uint64_t live_objects() const override { return live_.load(); }
    uint64_t allocated_bytes() const override { return allocated_.load(); }
    uint64_t peak_allocated_bytes() const override { return peak_allocated_.load(); }

    // ---- for the backend's own objects ----
    const GlApi& gl() const { return gl_; }
    const GlLimits& limits() const { return limits_; }
    bool validation() const { return validation_; }
    const rhi::DeviceDesc& desc() const { return desc_; }
    void object_created() { ++live_; }
    void object_destroyed() { --live_; }
    // Estimated storage (GL hides real allocations): buffer sizes and texture texel storage.
    void memory_allocated(uint64_t bytes) {
        const uint64_t now = allocated_ += bytes;
        uint64_t peak = peak_allocated_.load();
        while (now > peak && !peak_allocated_.compare_exchange_weak(peak, now)) {}
    }
    void memory_freed(uint64_t bytes) { allocated_ -= bytes; }

    // Drains glGetError into messages naming `what` (validation only).
    bool validating() const { return validation_; }
    void check_errors(const char* what) {
        if (validation_) check_errors_slow(what);
    }
    void report(rhi::MessageSeverity severity, rhi::MessageType type, std::string text);
    // The KHR_debug callback (`user` = the device); tests also call it to fabricate a message.
    static void debug_callback(GLenum source, GLenum type, GLuint id, GLenum severity, GLsizei length, const GLchar* message,
                               const void* user);
    // Gives the object a KHR_debug label (RenderDoc / apitrace show it).
    void label(GLenum identifier, GLuint name, const std::string& text);

    GLuint framebuffer(std::span<const FramebufferAttachment> colors, const FramebufferAttachment* depth);
    // Drops cached FBOs that reference `texture` (its GL name may be reused), and its handles.
    void forget_texture(const GlTexture& texture);
    // GL_ARB_bindless_texture (DeviceInfo::bindless): the handle of (texture, sampler), resident
    // while some bind group holds it; a handle is made resident once however many groups hold it,
    // and non-resident after the last release once the submissions made so far are done.
    GLuint64 acquire_texture_handle(GLuint texture, GLuint sampler);
    void release_texture_handle(GLuint64 handle);
    // GL deletes the handles of a deleted texture or sampler (0: none): they are forgotten.
    void forget_handles(GLuint texture, GLuint sampler);

    // Every pipeline's program comes through it (program binaries, DeviceDesc::pipeline_cache_dir).
    ProgramCache& program_cache() { return *program_cache_; }
    // Streams of finished command lists, kept for their arrays' capacity: a list a frame then
    // records without allocating.
    CommandStream take_stream();
    void recycle_stream(CommandStream&& stream) noexcept;

    // Incoherent shader writes (SSBO / image stores): every kind of later access needs a barrier.
    void note_storage_writes() { pending_barriers_ = GL_ALL_BARRIER_BITS; }
    // glMemoryBarrier of the access kinds in `reads` that shader stores since the last barrier
    // for them have not been made visible to; nothing when there are none. llvmpipe implements
    // the barrier as a full finish, so it is skipped when nothing needs it.
    void barrier_if_needed(GLbitfield reads);

    // Timers of the submission being executed.
    struct PendingTimer {
        std::string name;
        GLuint queries[2] = {0, 0};                            // GPU path
        std::chrono::steady_clock::time_point start{}, end{};  // wall-clock path
    };
    std::vector<PendingTimer>& pending_timers() { return timers_; }
    // read_texture in a list: an asynchronous copy into a pixel-pack buffer, read once the
    // submission's fence has signalled.
    void read_into_buffer(const GlTexture& texture, uint32_t mip, uint32_t layer);
    // Runs `destroy` (GL deletes) once every submission made so far has completed (its
    // glFenceSync signalled); at once when none is pending.
    void defer(std::function<void()> destroy);

private:
    // Swaps the frame's entry points for counting stubs and back (gl_stubs.cpp).
    friend void set_stubbed_frame_calls(rhi::Device& device, bool on);

    struct Readback {
        GLuint buffer = 0;
        size_t size = 0;
    };
    // One submission until its results are collected: the fence (null once signalled), its
    // timers and readbacks.
    struct Submission {
        rhi::SubmissionId id = 0;
        GLsync fence = nullptr;
        std::vector<PendingTimer> timers;
        std::vector<Readback> readbacks;
    };
    void check_errors_slow(const char* what);
    void init_state();
    void query_info();
    void free_results(Submission& s);
    // Marks every submission up to `id` complete (fences deleted) and runs the deferred deletes.
    void completed(rhi::SubmissionId id);

    rhi::DeviceDesc desc_;
    std::unique_ptr<Context> context_;
    GlApi gl_;
    std::unique_ptr<GlApi> unstubbed_gl_;  // the real entry points while set_stubbed_frame_calls is on
    GlLimits limits_;
    rhi::DeviceInfo info_;
    bool validation_ = false;
    std::atomic<uint64_t> live_{0};
    std::atomic<uint64_t> allocated_{0};
    std::atomic<uint64_t> peak_allocated_{0};

    std::mutex messages_mutex_;
    std::vector<rhi::Message> messages_;

    struct CachedFramebuffer {
        GLuint fbo = 0;
        std::vector<const GlTexture*> textures;
    };
    std::map<std::vector<uintptr_t>, CachedFramebuffer> framebuffers_;

    struct Resident {
        GLuint texture = 0, sampler = 0;
        uint32_t users = 0;  // bind groups holding the handle
        bool resident = false;
    };
    std::unordered_map<GLuint64, Resident> resident_;

    std::unique_ptr<ProgramCache> program_cache_;
    static constexpr size_t kSpareStreams = 4;
    std::vector<CommandStream> spare_streams_;  // capacity kSpareStreams, reserved at creation
    GLbitfield pending_barriers_ = 0;           // the access kinds that earlier shader stores are not yet visible to
    std::vector<PendingTimer> timers_;          // of the list being executed
    std::vector<Readback> readbacks_;           // of the list being executed
    std::deque<Submission> submissions_;        // in order; pending, or complete and not yet collected
    rhi::SubmissionId submitted_id_ = 0, completed_id_ = 0;
    std::deque<std::pair<rhi::SubmissionId, std::function<void()>>> deferred_;
};

}  // namespace hm::gl
