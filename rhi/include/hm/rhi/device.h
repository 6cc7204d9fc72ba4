// The whole backend contract in one file: every class below is what a backend implements
// (rhi_vulkan/, rhi_gl/, rhi_null/), and the validation layer above them that checks every call
// once. A porter reads this file, docs/porting.md and tests/conformance/.
//
// Objects are immutable after creation and owned through std::unique_ptr (RAII: dropping the
// pointer frees the GPU object; the backend defers the free until the GPU is done with it).
// Commands refer to objects by reference; an object must outlive the submission that uses it.
#pragma once

#include <cstdint>
#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hm/rhi/commands.h"
#include "hm/rhi/types.h"

namespace hm::rhi {

class Device;
class CommandList;

// One Device::submit: ids count up from 1 per device (0 = no submission). Submissions complete
// in the order they were made.
using SubmissionId = uint64_t;
// How long Device::wait waits unless told otherwise; past it the wait throws rhi::Error naming
// the submission (nothing waits forever).
inline constexpr std::chrono::milliseconds kDefaultWaitTimeout{30000};

// What a texture subresource is in: the one resource-state tracker, kept on each Texture as
// commands are recorded (command lists are submitted in recording order). Passes and uploads
// declare Undefined..Storage; CopySrc, CopyDst and Present are a backend's own transient states
// (a readback, an upload, presenting). A backend that needs transitions (Vulkan's image layouts)
// asks Texture::transition for them; one that does not (GL, WebGPU, null) never looks.
enum class TextureAccess : uint8_t { Undefined, Sampled, Attachment, Storage, CopySrc, CopyDst, Present };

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

private:
    friend class Device;
    // The last submission that reads it (validation state: write_buffer refuses an in-place
    // write while that submission is not known to be complete).
    mutable SubmissionId last_use_ = 0;
};

class Texture : public Object {
public:
    const TextureDesc& desc() const { return desc_; }
    uint32_t width(uint32_t mip = 0) const { return std::max(1u, desc_.width >> mip); }
    uint32_t height(uint32_t mip = 0) const { return std::max(1u, desc_.height >> mip); }

    // The state tracker, for backends. state(): what (mip, layer) is in now.
    TextureAccess state(uint32_t mip, uint32_t layer) const { return access_[size_t(mip) * desc_.layers + layer]; }
    // Moves mips [mip, mip + mips) x layers [layer, layer + layers) to `to`, calling
    // emit(from, mip, mips, layer, layers) for what changes: once for the whole range when it
    // was in one state (the common case), else once per subresource not already in `to`.
    template <class Emit>
    void transition(uint32_t mip, uint32_t mips, uint32_t layer, uint32_t layers, TextureAccess to, Emit&& emit) const {
        const TextureAccess first = state(mip, layer);
        bool uniform = true;
        for (uint32_t m = mip; m < mip + mips; ++m)
            for (uint32_t l = layer; l < layer + layers; ++l) uniform = uniform && state(m, l) == first;
        if (uniform) {
            if (first != to) emit(first, mip, mips, layer, layers);
        } else {
            for (uint32_t m = mip; m < mip + mips; ++m)
                for (uint32_t l = layer; l < layer + layers; ++l)
                    if (state(m, l) != to) emit(state(m, l), m, 1u, l, 1u);
        }
        for (uint32_t m = mip; m < mip + mips; ++m)
            for (uint32_t l = layer; l < layer + layers; ++l) access(m, l) = to;
    }

protected:
    explicit Texture(const TextureDesc& d) : Object(d.name), desc_(d), access_(size_t(d.mips) * d.layers, TextureAccess::Undefined) {}
    TextureDesc desc_;

private:
    friend class CommandList;
    friend class Device;
    // Set by the layer above for what a pass or an upload declares (after the backend's do_
    // hook, which still sees the state before), and by transition().
    TextureAccess& access(uint32_t mip, uint32_t layer) const { return access_[size_t(mip) * desc_.layers + layer]; }
    mutable std::vector<TextureAccess> access_;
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
    // The textures the group binds (the validation layer checks their access per pass).
    struct TextureUse {
        const Texture* texture = nullptr;
        uint32_t binding = 0;
        bool storage = false;
        uint32_t mip = 0;  // storage: the level bound as an image
    };
    const std::vector<TextureUse>& textures() const { return textures_; }
    // The buffers the group binds (the validation layer marks them used by the submission).
    const std::vector<const Buffer*>& buffers() const { return buffers_; }

protected:
    explicit BindGroup(const BindGroupDesc& d);
    const BindGroupLayout* layout_;
    std::vector<TextureUse> textures_;
    std::vector<const Buffer*> buffers_;
};

class Pipeline : public Object {
public:
    bool is_compute() const { return compute_; }
    const PipelineLayoutDesc& layout() const { return layout_; }
    // Graphics pipelines: the attachment formats it renders to and the vertex buffers it reads.
    const std::vector<Format>& color_formats() const { return color_formats_; }
    Format depth_format() const { return depth_format_; }
    uint32_t samples() const { return samples_; }
    uint32_t vertex_buffer_count() const { return vertex_buffer_count_; }
    Topology topology() const { return topology_; }

protected:
    explicit Pipeline(const GraphicsPipelineDesc& d)
        : Object(d.name),
          compute_(false),
          layout_(d.layout),
          color_formats_(d.color_formats),
          depth_format_(d.depth_format),
          samples_(d.samples),
          vertex_buffer_count_(uint32_t(d.vertex_buffers.size())),
          topology_(d.topology) {}
    explicit Pipeline(const ComputePipelineDesc& d) : Object(d.name), compute_(true), layout_(d.layout) {}
    bool compute_;
    PipelineLayoutDesc layout_;
    std::vector<Format> color_formats_;
    Format depth_format_ = Format::Undefined;
    uint32_t samples_ = 1;
    uint32_t vertex_buffer_count_ = 0;
    Topology topology_ = Topology::TriangleList;
};

// ---- The validation layer and the backend contract --------------------------------------------
// Every public method of CommandList and Device below checks its arguments and the recorded
// state once, here above the backends (rhi/src/validation.cpp), throws rhi::Error on misuse
// and only then calls the backend's `do_` method of the same name. A backend implements the
// protected `do_` methods and may assume their preconditions; it checks nothing the layer
// checks (docs/porting.md lists each method's contract). The rules the layer enforces, each
// decided once for every backend:
//
// - Passes: commands that draw or bind are recorded inside a pass of the right kind; passes do
//   not nest; at submit no pass, timer or label is open; a list is submitted once, to the
//   device that made it. Pipeline, bind groups, vertex and index buffers are reset by every
//   begin_*_pass (nothing is inherited from an earlier pass).
// - Attachments: at least one; at most kMaxColorAttachments colours; each has
//   kTextureRenderTarget usage and a colour (or, for depth, a depth) format; mip and layer in
//   range; every attachment has exactly the size of the first (at its mip).
// - Pipelines in a render pass: the pipeline's color_formats and depth_format equal the pass's
//   attachments' formats (dynamic-rendering rule), and its samples equal theirs.
// - Multisampling: a texture's or pipeline's samples is 1, 2, 4 or 8 and one the device has
//   (DeviceInfo::color_sample_counts for colour formats, depth_sample_counts for depth; the
//   message names the device's counts). A multisampled texture is Tex2D with one mip and one
//   layer, usage exactly kTextureRenderTarget (never sampled or storage: the RHI has no
//   per-sample shader path), and not an integer format; write_texture and read_texture refuse it
//   (resolve it and read the resolve target). Every attachment of a pass has the same samples.
// - Resolves: an attachment's resolve target exists only on a multisampled attachment; it is a
//   single-sample Tex2D of the same format and size with kTextureRenderTarget, no attachment or
//   sampled texture of the same pass, and used once. Colour resolves average the samples; depth
//   resolves take sample 0 and need DeviceInfo::depth_resolve. The pass leaves it as written
//   (sampled after a later pass declares it so).
// - Bind groups: at a draw or dispatch, every set the pipeline's layout names (non-null) has a
//   group bound whose layout is compatible: the same object, or the same entries (binding,
//   type, stages, texture type, and storage format for storage textures) in any order.
// - Texture access: a group's sampled texture must have been declared sampled (the pass's
//   `sampled`, or uploaded by write_texture) in every mip and layer; a storage texture must be
//   in the compute pass's `storage` list. The state is tracked as commands are recorded.
// - Push constants do NOT survive set_pipeline: after it the block is undefined, and a draw or
//   dispatch with a pipeline whose push_constant_size is non-zero needs the whole block written
//   since the last set_pipeline. Offsets and sizes are multiples of 4 inside the block.
// - Buffer offsets in bind groups are multiples of kBufferOffsetAlignment (uniform and
//   storage alike); index-buffer offsets are multiples of the index size.
// - Storage textures have a linear, uncompressed, non-depth format equal to the layout's
//   storage_format; a Tex2D storage binding of an array texture binds layer 0.
// - Timers: at most kMaxTimersPerList per list, never nested, anywhere in a list (inside or
//   outside passes). Labels nest and are balanced at submit.
// - Submissions (frames in flight): submit returns a SubmissionId and does not wait. A
//   submission is known complete once wait(id) returned, is_complete(id) answered true, or
//   wait_idle, read_texture or read_buffer ran after it (completion is in order: knowing id
//   complete knows every earlier one). Results (timer_results(id), take_readbacks(id)) exist
//   only for a submission known complete. write_buffer into an Upload buffer (written in
//   place) that a submission not known complete reads (bind group, vertex or index buffer) is
//   refused, naming the buffer and the submission: keep one copy per frame in flight and write
//   the copy whose submission completed (FrameRing). GpuOnly buffers and textures are written
//   in queue order and need no such care. wait(id) has a bound; past it, rhi::Error names the
//   submission.
// - Indirect commands: the argument (and count) buffers have kBufferIndirect, offsets are
//   multiples of kIndirectOffsetAlignment, every record lies inside the buffer, draw_count and
//   max_draws are > 0 and stride is a multiple of 4 no smaller than the record. Indexed
//   indirect draws need the index buffer bound at offset 0 (GL reads first_index from the
//   buffer's start): put an offset into first_index instead. The values
//   themselves are the GPU's: a draw's vertices and instances must lie in what is bound, as for
//   direct draws. The count form needs DeviceInfo::draw_indirect_count.
// - Readbacks: read_texture in a list is outside any pass, on a single-sample texture, at most
//   kMaxReadbacksPerList per list.
// - Destruction: an object may be dropped right after the submit that uses it; every backend
//   defers freeing what the GPU may still read until the submissions made so far completed.

// Records work. One-shot: Device::begin_commands() -> record -> Device::submit(). Lists are
// submitted in the order they were recorded (texture state is tracked at record time).
class CommandList {
public:
    virtual ~CommandList() = default;
    CommandList(const CommandList&) = delete;
    CommandList& operator=(const CommandList&) = delete;

    void begin_render_pass(const RenderPassDesc& desc);
    void end_render_pass();
    void begin_compute_pass(const ComputePassDesc& desc);
    void end_compute_pass();

    // Default viewport and scissor: the whole attachment area, set by begin_render_pass.
    void set_viewport(float x, float y, float width, float height);
    void set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height);

    void set_pipeline(const Pipeline& pipeline);
    void set_bind_group(uint32_t index, const BindGroup& group);
    // Writes [offset, offset + size) of the current pipeline's push-constant block.
    void push_constants(const void* data, uint32_t size, uint32_t offset = 0);
    void set_vertex_buffer(uint32_t slot, const Buffer& buffer, uint64_t offset = 0);
    void set_index_buffer(const Buffer& buffer, IndexType type, uint64_t offset = 0);

    void draw(uint32_t vertex_count, uint32_t instance_count = 1, uint32_t first_vertex = 0, uint32_t first_instance = 0);
    void draw_indexed(uint32_t index_count, uint32_t instance_count = 1, uint32_t first_index = 0, int32_t vertex_offset = 0,
                      uint32_t first_instance = 0);
    void dispatch(uint32_t x, uint32_t y = 1, uint32_t z = 1);

    // Indirect work: the arguments are read by the GPU from `args` (kBufferIndirect) when the
    // command runs, so a compute pass earlier in the list may write them (the RHI orders all
    // memory between passes). `draw_count` records of `stride` bytes (at least the record's
    // size, a multiple of 4) start at `offset` (a multiple of kIndirectOffsetAlignment) and lie
    // inside the buffer; draw_count > 0. Backends without multi-draw loop over the records.
    void draw_indirect(const Buffer& args, uint64_t offset = 0, uint32_t draw_count = 1, uint32_t stride = sizeof(DrawIndirectArgs));
    void draw_indexed_indirect(const Buffer& args, uint64_t offset = 0, uint32_t draw_count = 1,
                               uint32_t stride = sizeof(DrawIndexedIndirectArgs));
    // As draw_indexed_indirect, but the GPU reads the number of draws from the uint32 at
    // `count_offset` of `count` (kBufferIndirect) and draws min(that, max_draws) records:
    // a count past max_draws never reads past the records checked here. Needs
    // DeviceInfo::draw_indirect_count (else Unsupported, feature "indirect draw count").
    void draw_indexed_indirect_count(const Buffer& args, uint64_t offset, const Buffer& count, uint64_t count_offset, uint32_t max_draws,
                                     uint32_t stride = sizeof(DrawIndexedIndirectArgs));
    // One DispatchIndirectArgs at `offset`; a compute pass. Group counts past the device's limit
    // are undefined (the GPU reads them; nothing can check them here).
    void dispatch_indirect(const Buffer& args, uint64_t offset = 0);

    // GPU timers: one open at a time (they do not nest). Results after the submission finished.
    void begin_timer(const std::string& name);
    void end_timer();
    // Copies the subresource, as it is at this point of the list, for the CPU: the bytes come
    // back from Device::take_readbacks(submission) once the submission completed, in recording
    // order (tightly packed rows, row 0 = top, as Device::read_texture). Outside passes.
    void read_texture(const Texture& texture, uint32_t mip = 0, uint32_t layer = 0);
    // Debug labels for RenderDoc / Nsight / KHR_debug; these nest.
    void push_label(const std::string& name);
    void pop_label();

protected:
    explicit CommandList(const Device& device) : device_(&device) {}

    // The backend contract: every do_ hook of HM_RHI_COMMAND_LIST_COMMANDS (commands.h), called
    // only after the checks above passed (docs/porting.md: what each may assume and must do).
    HM_RHI_COMMAND_LIST_COMMANDS(HM_RHI_DECLARE_HOOK)

private:
    friend class Device;
    // Notes a buffer the list reads (for write_buffer's check against pending submissions).
    void use(const Buffer& buffer) {
        if (used_.empty() || used_.back() != &buffer) used_.push_back(&buffer);
    }
    enum class PassKind : uint8_t { None, Render, Compute };
    // Throws unless a pass of `kind` is open (and the list is still recording).
    void require(PassKind kind, const char* call) const;
    void require_recording(const char* call) const;
    void reset_pass_state(PassKind kind, const std::string& name);
    // Checks bind groups, vertex/index buffers and push constants before a draw or dispatch.
    void check_bindings(const char* call, bool indexed);
    // Checks an indirect buffer range: kBufferIndirect, offset alignment, `count` records of
    // `size` bytes every `stride` inside the buffer.
    void check_indirect(const char* call, const Buffer& args, uint64_t offset, uint32_t count, uint32_t stride, uint32_t size) const;
    void check_indirect_index_offset(const char* call) const;
    void check_group_access(uint32_t index, const BindGroup& group) const;
    [[noreturn]] void fail(const std::string& call, const std::string& problem) const;

    const Device* device_;
    bool submitted_ = false;
    PassKind pass_ = PassKind::None;
    std::string pass_name_;
    std::vector<Format> pass_colors_;
    Format pass_depth_ = Format::Undefined;
    uint32_t pass_samples_ = 1;
    const Pipeline* pipeline_ = nullptr;
    std::array<const BindGroup*, kMaxBindGroups> groups_{};
    uint32_t groups_checked_ = 0;  // sets found compatible with pipeline_ since it was set
    uint32_t vertex_slots_ = 0;    // bit per slot set in this pass
    bool index_bound_ = false;
    uint64_t index_offset_ = 0;  // of the bound index buffer (indexed indirect draws need 0)
    uint32_t push_words_ = 0;    // 4-byte words of the block written since set_pipeline
    bool timer_open_ = false;
    std::string open_timer_;
    uint32_t timers_ = 0;
    uint32_t readbacks_ = 0;
    uint32_t labels_ = 0;
    std::vector<const Buffer*> used_;
};

// A window's presentable images. acquire() returns the texture to render into this frame
// (a colour attachment of format()); present() shows it.
class Swapchain {
public:
    virtual ~Swapchain() = default;
    virtual Format format() const = 0;
    virtual uint32_t width() const = 0;
    virtual uint32_t height() const = 0;
    // Returns null while the window is minimised (zero size); skip the frame then. A second
    // acquire() before present() returns the same image.
    const Texture* acquire();
    // Throws unless acquire() returned an image since the last present().
    void present();
    // Call after the window's framebuffer changed size (an acquired image stays valid until
    // its present()).
    void resize(uint32_t width, uint32_t height) { do_resize(width, height); }

protected:
    virtual const Texture* do_acquire() = 0;
    virtual void do_present() = 0;
    virtual void do_resize(uint32_t width, uint32_t height) = 0;

private:
    const Texture* acquired_ = nullptr;
};

class Device {
public:
    virtual ~Device() = default;
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

    virtual const DeviceInfo& info() const = 0;

    std::unique_ptr<Buffer> create_buffer(const BufferDesc& desc);
    std::unique_ptr<Texture> create_texture(const TextureDesc& desc);
    std::unique_ptr<Sampler> create_sampler(const SamplerDesc& desc);
    std::unique_ptr<Shader> create_shader(const ShaderDesc& desc);
    std::unique_ptr<BindGroupLayout> create_bind_group_layout(const BindGroupLayoutDesc& desc);
    std::unique_ptr<BindGroup> create_bind_group(const BindGroupDesc& desc);
    // Both check the shaders' resources against desc.layout (rhi::validate_layout) and throw
    // rhi::Error naming shader, set, binding and type on a mismatch.
    std::unique_ptr<Pipeline> create_graphics_pipeline(const GraphicsPipelineDesc& desc);
    std::unique_ptr<Pipeline> create_compute_pipeline(const ComputePipelineDesc& desc);
    // Only on a device made with DeviceDesc::window (DeviceInfo::presentable).
    std::unique_ptr<Swapchain> create_swapchain(uint32_t width, uint32_t height, bool vsync);

    // Upload: GpuOnly buffers go through a staging copy (waits); Upload buffers are written in place.
    void write_buffer(Buffer& buffer, uint64_t offset, std::span<const std::byte> data);
    // Tightly packed rows, row 0 = v 0 (never flipped for one backend). Waits for completion.
    // The subresource is then ready to be sampled.
    void write_texture(Texture& texture, uint32_t mip, uint32_t layer, std::span<const std::byte> data);
    // Waits for all submitted work, then reads. Tightly packed rows, row 0 = top of the image
    // (same rows on every backend). Reading a subresource nothing wrote gives a Warning message.
    std::vector<std::byte> read_texture(const Texture& texture, uint32_t mip = 0, uint32_t layer = 0);
    // size 0 = to the end of the buffer.
    std::vector<std::byte> read_buffer(const Buffer& buffer, uint64_t offset = 0, uint64_t size = 0);

    std::unique_ptr<CommandList> begin_commands();
    // Hands the list to the GPU and returns at once (it does not wait for the GPU). Throws
    // rhi::Error if the backend cannot submit it (the message names the submission).
    SubmissionId submit(CommandList& commands);
    // Blocks until submission `id` (and so every earlier one) completed; throws rhi::Error naming
    // it after `timeout`, or if the device was lost. wait(0) returns at once.
    void wait(SubmissionId id, std::chrono::milliseconds timeout = kDefaultWaitTimeout);
    // Whether submission `id` completed; never blocks.
    bool is_complete(SubmissionId id);
    // The last submission made (0: none yet).
    SubmissionId last_submission() const { return submitted_; }
    // Waits for everything (teardown, tests, uploads); the frame path uses wait(id).
    void wait_idle();
    // Timers of submission `id`, in recording order; the submission must be known complete
    // (wait, is_complete). Kept for the last kKeptResults submissions.
    std::vector<TimerResult> timer_results(SubmissionId id);
    // The bytes of the list's read_texture calls, in recording order; the submission must be
    // known complete. Hands them over: a second call gets nothing.
    std::vector<std::vector<std::byte>> take_readbacks(SubmissionId id);
    // Timers of the most recent submission, in recording order (waits for it).
    std::vector<TimerResult> timer_results() { return timer_results(wait_last()); }
    static constexpr size_t kKeptResults = 64;

    // Validation-layer / KHR_debug / RHI messages since the last call. Tests fail on any Error
    // or Warning.
    std::vector<Message> take_messages();
    // RHI objects currently alive on this device (soak tests assert it returns to its start).
    virtual uint64_t live_objects() const = 0;
    // GPU memory held for RHI buffers and textures, in bytes, now and at its highest since the
    // device was created (benchmarks report the peak). Vulkan: the sum of vkAllocateMemory sizes
    // (staging buffers included; driver-internal memory not). GL cannot see its allocations: an
    // estimate from buffer sizes and texture storage sizes (texel size x mips x layers).
    virtual uint64_t allocated_bytes() const = 0;
    virtual uint64_t peak_allocated_bytes() const = 0;

protected:
    Device() = default;

    // What a completed user submission produced: timers (recording order) and readbacks (the
    // list's read_texture calls in order), returned once by do_collect(id).
    struct SubmissionResults {
        std::vector<TimerResult> timers;
        std::vector<std::vector<std::byte>> readbacks;
    };
    // The backend contract: every do_ hook of HM_RHI_DEVICE_COMMANDS (commands.h), called only
    // after the checks above passed (docs/porting.md: what each may assume and must do). In
    // short: do_write_buffer's data is not empty and fits; do_write_texture's is exactly one
    // tightly packed level (image_bytes()); do_read_buffer's size is > 0 and fits; do_submit's
    // list came from this device's do_begin_commands, is complete, and `id` is one more than the
    // last; do_wait(id <= last submitted) returns false once `timeout` passed and throws on
    // device loss; do_collect(id) is called once per submission, after it completed, and the
    // backend may then forget it; do_take_messages returns the API's own messages since the
    // last call.
    HM_RHI_DEVICE_COMMANDS(HM_RHI_DECLARE_HOOK)

private:
    // Records that every submission up to `id` completed, and collects their results.
    void completed(SubmissionId id);
    SubmissionId wait_last();
    [[noreturn]] void fail_pending(const std::string& call, SubmissionId id) const;
    std::vector<Message> messages_;  // the validation layer's warnings
    SubmissionId submitted_ = 0;     // the last submission
    SubmissionId known_complete_ = 0;
    SubmissionId collected_ = 0;  // results gathered up to here
    std::map<SubmissionId, SubmissionResults> results_;
};

// K slots for what a renderer writes each frame (uniforms, light lists, instance data) with K
// frames in flight: slot i's copies are written only once the submission that last read them
// completed. K = 1 waits for the previous frame before writing, as a renderer without overlap.
class FrameRing {
public:
    explicit FrameRing(uint32_t count) : used_(std::max(count, 1u), 0) {}
    uint32_t count() const { return uint32_t(used_.size()); }
    // Moves to the next slot and waits (bounded) for the submission that last used it.
    uint32_t next(Device& device, std::chrono::milliseconds timeout = kDefaultWaitTimeout) {
        slot_ = (slot_ + 1) % count();
        device.wait(used_[slot_], timeout);
        used_[slot_] = 0;
        return slot_;
    }
    uint32_t slot() const { return slot_; }
    // The submission that reads the current slot.
    void submitted(SubmissionId id) { used_[slot_] = id; }

private:
    std::vector<SubmissionId> used_;
    uint32_t slot_ = 0;
};

// Creates the backend the desc names. Throws rhi::Error if it cannot start (no driver, no
// display, OSMesa missing), naming the other backend as an option.
std::unique_ptr<Device> create_device(const DeviceDesc& desc);

}  // namespace hm::rhi
