// The whole backend contract in one file: every class below is what a backend implements
// (rhi_vulkan/, rhi_gl/). A porter reads this file, docs/porting.md and tests/conformance/.
//
// Objects are immutable after creation and owned through std::unique_ptr (RAII: dropping the
// pointer frees the GPU object; the backend defers the free until the GPU is done with it).
// Commands refer to objects by reference; an object must outlive the submission that uses it.
#pragma once

#include <cstdint>
#include <algorithm>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hm/rhi/types.h"

namespace hm::rhi {

class Device;

// Base of every RHI object: its desc name is used in every message about it.
class Object {
public:
    virtual ~Object() = default;
    Object(const Object&) = delete;
    Object& operator=(const Object&) = delete;
    const std::string& name() const { return name_; }

protected:
    explicit Object(std::string name) : name_(std::move(name)) {}

private:
    std::string name_;
};

class Buffer : public Object {
public:
    const BufferDesc& desc() const { return desc_; }

protected:
    explicit Buffer(const BufferDesc& d) : Object(d.name), desc_(d) {}
    BufferDesc desc_;
};

class Texture : public Object {
public:
    const TextureDesc& desc() const { return desc_; }
    uint32_t width(uint32_t mip = 0) const { return std::max(1u, desc_.width >> mip); }
    uint32_t height(uint32_t mip = 0) const { return std::max(1u, desc_.height >> mip); }

protected:
    explicit Texture(const TextureDesc& d) : Object(d.name), desc_(d) {}
    TextureDesc desc_;
};

class Sampler : public Object {
public:
    const SamplerDesc& desc() const { return desc_; }

protected:
    explicit Sampler(const SamplerDesc& d) : Object(d.name), desc_(d) {}
    SamplerDesc desc_;
};

class Shader : public Object {
public:
    ShaderStage stage() const { return stage_; }
    const std::vector<uint32_t>& spirv() const { return spirv_; }

protected:
    explicit Shader(const ShaderDesc& d) : Object(d.name), stage_(d.stage), spirv_(d.spirv) {}
    ShaderStage stage_;
    std::vector<uint32_t> spirv_;
};

class BindGroupLayout : public Object {
public:
    const BindGroupLayoutDesc& desc() const { return desc_; }

protected:
    explicit BindGroupLayout(const BindGroupLayoutDesc& d) : Object(d.name), desc_(d) {}
    BindGroupLayoutDesc desc_;
};

class BindGroup : public Object {
public:
    const BindGroupLayout& layout() const { return *layout_; }

protected:
    explicit BindGroup(const BindGroupDesc& d) : Object(d.name), layout_(d.layout) {}
    const BindGroupLayout* layout_;
};

class Pipeline : public Object {
public:
    bool is_compute() const { return compute_; }
    const PipelineLayoutDesc& layout() const { return layout_; }

protected:
    Pipeline(std::string name, bool compute, PipelineLayoutDesc layout)
        : Object(std::move(name)), compute_(compute), layout_(std::move(layout)) {}
    bool compute_;
    PipelineLayoutDesc layout_;
};

// Records work. One-shot: Device::begin_commands() -> record -> Device::submit(). Commands take
// effect in submission order. Order inside a list: passes, each bracketed by begin/end.
class CommandList {
public:
    virtual ~CommandList() = default;

    virtual void begin_render_pass(const RenderPassDesc& desc) = 0;
    virtual void end_render_pass() = 0;
    virtual void begin_compute_pass(const ComputePassDesc& desc) = 0;
    virtual void end_compute_pass() = 0;

    // Default viewport and scissor: the whole first attachment, set by begin_render_pass.
    virtual void set_viewport(float x, float y, float width, float height) = 0;
    virtual void set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height) = 0;

    virtual void set_pipeline(const Pipeline& pipeline) = 0;
    virtual void set_bind_group(uint32_t index, const BindGroup& group) = 0;
    // Writes [offset, offset + size) of the current pipeline's push-constant block.
    virtual void push_constants(const void* data, uint32_t size, uint32_t offset = 0) = 0;
    virtual void set_vertex_buffer(uint32_t slot, const Buffer& buffer, uint64_t offset = 0) = 0;
    virtual void set_index_buffer(const Buffer& buffer, IndexType type, uint64_t offset = 0) = 0;

    virtual void draw(uint32_t vertex_count, uint32_t instance_count = 1, uint32_t first_vertex = 0,
                      uint32_t first_instance = 0) = 0;
    virtual void draw_indexed(uint32_t index_count, uint32_t instance_count = 1, uint32_t first_index = 0,
                              int32_t vertex_offset = 0, uint32_t first_instance = 0) = 0;
    virtual void dispatch(uint32_t x, uint32_t y = 1, uint32_t z = 1) = 0;

    // GPU timers: one open at a time (they do not nest). Results after the submission finished.
    virtual void begin_timer(const std::string& name) = 0;
    virtual void end_timer() = 0;
    // Debug labels for RenderDoc / Nsight / KHR_debug; these nest.
    virtual void push_label(const std::string& name) = 0;
    virtual void pop_label() = 0;
};

// A window's presentable images. acquire() returns the texture to render into this frame
// (a colour attachment of format()); present() shows it.
class Swapchain {
public:
    virtual ~Swapchain() = default;
    virtual Format format() const = 0;
    virtual uint32_t width() const = 0;
    virtual uint32_t height() const = 0;
    // Returns null while the window is minimised (zero size); skip the frame then.
    virtual const Texture* acquire() = 0;
    virtual void present() = 0;
    // Call after the window's framebuffer changed size.
    virtual void resize(uint32_t width, uint32_t height) = 0;
};

class Device {
public:
    virtual ~Device() = default;

    virtual const DeviceInfo& info() const = 0;

    virtual std::unique_ptr<Buffer> create_buffer(const BufferDesc& desc) = 0;
    virtual std::unique_ptr<Texture> create_texture(const TextureDesc& desc) = 0;
    virtual std::unique_ptr<Sampler> create_sampler(const SamplerDesc& desc) = 0;
    virtual std::unique_ptr<Shader> create_shader(const ShaderDesc& desc) = 0;
    virtual std::unique_ptr<BindGroupLayout> create_bind_group_layout(const BindGroupLayoutDesc& desc) = 0;
    virtual std::unique_ptr<BindGroup> create_bind_group(const BindGroupDesc& desc) = 0;
    // Both check the shaders' resources against desc.layout (rhi::validate_layout) and throw
    // rhi::Error naming shader, set, binding and type on a mismatch.
    virtual std::unique_ptr<Pipeline> create_graphics_pipeline(const GraphicsPipelineDesc& desc) = 0;
    virtual std::unique_ptr<Pipeline> create_compute_pipeline(const ComputePipelineDesc& desc) = 0;
    virtual std::unique_ptr<Swapchain> create_swapchain(uint32_t width, uint32_t height, bool vsync) = 0;

    // Upload: GpuOnly buffers go through a staging copy (waits); Upload buffers are written in place.
    virtual void write_buffer(Buffer& buffer, uint64_t offset, std::span<const std::byte> data) = 0;
    // Tightly packed rows, row 0 = v 0 (never flipped for one backend). Waits for completion.
    virtual void write_texture(Texture& texture, uint32_t mip, uint32_t layer, std::span<const std::byte> data) = 0;
    // Waits for all submitted work, then reads. Tightly packed rows, row 0 = top of the image
    // (same rows on every backend).
    virtual std::vector<std::byte> read_texture(const Texture& texture, uint32_t mip = 0, uint32_t layer = 0) = 0;
    virtual std::vector<std::byte> read_buffer(const Buffer& buffer, uint64_t offset = 0, uint64_t size = 0) = 0;

    virtual std::unique_ptr<CommandList> begin_commands() = 0;
    virtual void submit(CommandList& commands) = 0;
    virtual void wait_idle() = 0;
    // Timers of the most recent submission, in recording order; valid after wait_idle().
    virtual std::vector<TimerResult> timer_results() = 0;

    // Validation-layer / KHR_debug / RHI-misuse messages since the last call. Tests fail on any.
    virtual std::vector<Message> take_messages() = 0;
    // RHI objects currently alive on this device (soak tests assert it returns to its start).
    virtual uint64_t live_objects() const = 0;
    // GPU memory held for RHI buffers and textures, in bytes, now and at its highest since the
    // device was created (benchmarks report the peak). Vulkan: the sum of vkAllocateMemory sizes
    // (staging buffers included; driver-internal memory not). GL cannot see its allocations: an
    // estimate from buffer sizes and texture storage sizes (texel size x mips x layers).
    virtual uint64_t allocated_bytes() const = 0;
    virtual uint64_t peak_allocated_bytes() const = 0;
};

// Creates the backend the desc names. Throws rhi::Error if it cannot start (no driver, no
// display, OSMesa missing), naming the other backend as an option.
std::unique_ptr<Device> create_device(const DeviceDesc& desc);

}  // namespace hm::rhi
