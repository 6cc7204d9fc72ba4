// Every backend hook of the RHI, declared once (as Filament's DriverAPI.inc). Each entry is
// X(return type, name, (parameters)) and stands for the protected `do_<name>` that
// CommandList or Device (device.h) calls after its checks. From these lists come the pure
// virtuals in device.h and the override declarations in every backend
// (HM_RHI_COMMAND_LIST_OVERRIDES / HM_RHI_DEVICE_OVERRIDES in the backend's class).
//
// Adding a command: one entry here, its public method and its checks (device.h,
// rhi/src/validation.cpp), and one definition of `do_<name>` per backend (docs/porting.md).
// The compiler then names every backend that lacks it (its class stays abstract).
//
// Types are written as `rhi::X`: the lists expand inside namespace hm::rhi and the backends'
// namespaces hm::<backend>.
#pragma once

// clang-format off

// CommandList: recording. In the order a frame uses them.
#define HM_RHI_COMMAND_LIST_COMMANDS(X)                                                                               \
    X(void, begin_render_pass, (const rhi::RenderPassDesc& desc))                                                     \
    X(void, end_render_pass, ())                                                                                      \
    X(void, begin_compute_pass, (const rhi::ComputePassDesc& desc))                                                   \
    X(void, end_compute_pass, ())                                                                                     \
    X(void, set_viewport, (float x, float y, float width, float height))                                              \
    X(void, set_scissor, (int32_t x, int32_t y, uint32_t width, uint32_t height))                                     \
    X(void, set_pipeline, (const rhi::Pipeline& pipeline))                                                            \
    X(void, set_bind_group, (uint32_t index, const rhi::BindGroup& group))                                            \
    X(void, push_constants, (const void* data, uint32_t size, uint32_t offset))                                       \
    X(void, set_vertex_buffer, (uint32_t slot, const rhi::Buffer& buffer, uint64_t offset))                           \
    X(void, set_index_buffer, (const rhi::Buffer& buffer, rhi::IndexType type, uint64_t offset))                      \
    X(void, draw, (uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex, uint32_t first_instance))   \
    X(void, draw_indexed, (uint32_t index_count, uint32_t instance_count, uint32_t first_index,                       \
                           int32_t vertex_offset, uint32_t first_instance))                                           \
    X(void, dispatch, (uint32_t x, uint32_t y, uint32_t z))                                                           \
    X(void, draw_indirect, (const rhi::Buffer& args, uint64_t offset, uint32_t draw_count, uint32_t stride))          \
    X(void, draw_indexed_indirect, (const rhi::Buffer& args, uint64_t offset, uint32_t draw_count, uint32_t stride))  \
    X(void, draw_indexed_indirect_count, (const rhi::Buffer& args, uint64_t offset, const rhi::Buffer& count,         \
                                         uint64_t count_offset, uint32_t max_draws, uint32_t stride))                 \
    X(void, dispatch_indirect, (const rhi::Buffer& args, uint64_t offset))                                            \
    X(void, begin_timer, (const std::string& name))                                                                   \
    X(void, end_timer, ())                                                                                            \
    X(void, push_label, (const std::string& name))                                                                    \
    X(void, pop_label, ())                                                                                            \
    X(void, read_texture, (const rhi::Texture& texture, uint32_t mip, uint32_t layer))

// Device: object creation, transfers, submission. `collect` and `take_messages` have public
// callers of their own (Device::timer_results / take_readbacks, take_messages).
#define HM_RHI_DEVICE_COMMANDS(X)                                                                                     \
    X(std::unique_ptr<rhi::Buffer>, create_buffer, (const rhi::BufferDesc& desc))                                     \
    X(std::unique_ptr<rhi::Texture>, create_texture, (const rhi::TextureDesc& desc))                                  \
    X(std::unique_ptr<rhi::Sampler>, create_sampler, (const rhi::SamplerDesc& desc))                                  \
    X(std::unique_ptr<rhi::Shader>, create_shader, (const rhi::ShaderDesc& desc))                                     \
    X(std::unique_ptr<rhi::BindGroupLayout>, create_bind_group_layout, (const rhi::BindGroupLayoutDesc& desc))        \
    X(std::unique_ptr<rhi::BindGroup>, create_bind_group, (const rhi::BindGroupDesc& desc))                           \
    X(std::unique_ptr<rhi::Pipeline>, create_graphics_pipeline, (const rhi::GraphicsPipelineDesc& desc))              \
    X(std::unique_ptr<rhi::Pipeline>, create_compute_pipeline, (const rhi::ComputePipelineDesc& desc))                \
    X(std::unique_ptr<rhi::Swapchain>, create_swapchain, (uint32_t width, uint32_t height, bool vsync))               \
    X(void, write_buffer, (rhi::Buffer& buffer, uint64_t offset, std::span<const std::byte> data))                    \
    X(void, write_texture, (rhi::Texture& texture, uint32_t mip, uint32_t layer, std::span<const std::byte> data))    \
    X(std::vector<std::byte>, read_texture, (const rhi::Texture& texture, uint32_t mip, uint32_t layer))              \
    X(std::vector<std::byte>, read_buffer, (const rhi::Buffer& buffer, uint64_t offset, uint64_t size))               \
    X(std::unique_ptr<rhi::CommandList>, begin_commands, ())                                                          \
    X(void, submit, (rhi::CommandList& commands, rhi::SubmissionId id))                                               \
    X(bool, wait, (rhi::SubmissionId id, std::chrono::nanoseconds timeout))                                           \
    X(bool, is_complete, (rhi::SubmissionId id))                                                                      \
    X(void, wait_idle, ())                                                                                            \
    X(rhi::Device::SubmissionResults, collect, (rhi::SubmissionId id))                                                \
    X(std::vector<rhi::Message>, take_messages, ())

// The declarations made from one entry.
#define HM_RHI_DECLARE_HOOK(ret, name, params) virtual ret do_##name params = 0;
#define HM_RHI_DECLARE_OVERRIDE(ret, name, params) ret do_##name params override;

// In a backend's CommandList / Device class: the override of every hook (defined in the
// backend's .cpp as `void GlCommandList::do_draw(...) { ... }`).
#define HM_RHI_COMMAND_LIST_OVERRIDES HM_RHI_COMMAND_LIST_COMMANDS(HM_RHI_DECLARE_OVERRIDE)
#define HM_RHI_DEVICE_OVERRIDES HM_RHI_DEVICE_COMMANDS(HM_RHI_DECLARE_OVERRIDE)

// clang-format on
