// Command recording. GL executes immediately, but the RHI contract is Vulkan's: effects in
// submission order, nothing at record time. So a GlCommandList records small closures and
// Device::submit replays them. Misuse was checked by the validation layer (rhi/src/validation.cpp).
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "gl_api.h"
#include "hm/rhi/device.h"

namespace hm::gl {

class GlDevice;
class GlPipeline;
class GlBindGroup;
class GlBuffer;

// State while replaying one command list; reset for every submission, like a Vulkan command
// buffer's state.
struct ReplayState {
    std::array<const GlPipeline*, 2> pipelines{};  // per bind point, see groups
    const GlPipeline* pipeline = nullptr;  // of the draw/dispatch being executed
    GLuint program = 0;                    // in glUseProgram
    const GlPipeline* applied = nullptr;  // whose fixed-function state GL currently holds
    // [0] graphics, [1] compute: separate bind points, as in Vulkan.
    std::array<std::array<const GlBindGroup*, rhi::kMaxBindGroups>, 2> groups{};
    struct VertexBuffer {
        GLuint buffer = 0;
        GLintptr offset = 0;
    };
    std::array<VertexBuffer, 16> vertex_buffers{};
    GLuint index_buffer = 0;
    GLenum index_type = GL_UNSIGNED_INT;
    uint64_t index_offset = 0;
    std::array<std::byte, rhi::kMaxPushConstantBytes> push{};
    bool push_dirty = true;
    GLintptr push_offset = 0;
    // The pass being replayed: attachments to invalidate at its end (StoreOp::DontCare).
    GLuint fbo = 0;
    std::vector<GLenum> invalidate_at_end;
    bool labelled_pass = false;
    bool dispatched_in_pass = false;
    int open_timer = -1;
    // Makes the bind point's pipeline current for a draw (compute = false) or dispatch.
    const GlPipeline& use(const GlApi& gl, bool compute);
};

class GlCommandList final : public rhi::CommandList {
public:
    explicit GlCommandList(GlDevice& device);

    void do_begin_render_pass(const rhi::RenderPassDesc& desc) override;
    void do_end_render_pass() override;
    void do_begin_compute_pass(const rhi::ComputePassDesc& desc) override;
    void do_end_compute_pass() override;
    void do_set_viewport(float x, float y, float width, float height) override;
    void do_set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height) override;
    void do_set_pipeline(const rhi::Pipeline& pipeline) override;
    void do_set_bind_group(uint32_t index, const rhi::BindGroup& group) override;
    void do_push_constants(const void* data, uint32_t size, uint32_t offset) override;
    void do_set_vertex_buffer(uint32_t slot, const rhi::Buffer& buffer, uint64_t offset) override;
    void do_set_index_buffer(const rhi::Buffer& buffer, rhi::IndexType type, uint64_t offset) override;
    void do_draw(uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex, uint32_t first_instance) override;
    void do_draw_indexed(uint32_t index_count, uint32_t instance_count, uint32_t first_index, int32_t vertex_offset,
                      uint32_t first_instance) override;
    void do_dispatch(uint32_t x, uint32_t y, uint32_t z) override;
    void do_begin_timer(const std::string& name) override;
    void do_end_timer() override;
    void do_push_label(const std::string& name) override;
    void do_pop_label() override;

    // Replays every command; called by GlDevice::submit (the validation layer checked the list).
    void execute();

private:
    using Run = std::function<void(GlDevice&, const GlApi&, ReplayState&)>;
    void record(const char* what, Run run) { commands_.push_back({what, std::move(run)}); }

    struct Command {
        const char* what;  // the RHI call, named in glGetError messages
        Run run;
    };
    GlDevice& device_;
    std::vector<Command> commands_;
    bool compute_pass_ = false;  // which bind point set_bind_group records into
};

// Binds every group of the current pipeline and the push constants; used by draw and dispatch.
void bind_resources(GlDevice& device, const GlApi& gl, ReplayState& s, uint32_t first_instance);

}  // namespace hm::gl
