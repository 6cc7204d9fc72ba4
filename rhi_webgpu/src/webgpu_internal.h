// The WebGPU backend's objects, shared by its device (webgpu_device.cpp) and its command lists
// (webgpu_commands.cpp). Nothing here is checked: the validation layer above did that.
#pragma once

#include <array>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hm/rhi/device.h"
#include "spirv_bridge.h"
#include "webgpu_pipeline_cache.h"
#include "wgpu_api.h"

namespace hm::webgpu {

class WebGpuDevice;

// Owns one WebGPU handle and releases it (Dawn keeps what a pending submission uses alive, so
// releasing at once is the RHI's deferred free).
template <class T, void (*Release)(T)>
class Handle {
public:
    Handle() = default;
    explicit Handle(T h) : h_(h) {}
    Handle(Handle&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
    Handle& operator=(Handle&& o) noexcept {
        if (this != &o) {
            reset();
            h_ = std::exchange(o.h_, nullptr);
        }
        return *this;
    }
    ~Handle() { reset(); }
    void reset() {
        if (h_) Release(h_);
        h_ = nullptr;
    }
    T get() const { return h_; }
    explicit operator bool() const { return h_ != nullptr; }

private:
    T h_ = nullptr;
};

#define HM_WGPU_RELEASER(Type, fn) \
    inline void release_##Type(WGPU##Type h) { api().fn(h); }
HM_WGPU_RELEASER(Buffer, BufferRelease)
HM_WGPU_RELEASER(Texture, TextureRelease)
HM_WGPU_RELEASER(TextureView, TextureViewRelease)
HM_WGPU_RELEASER(Sampler, SamplerRelease)
HM_WGPU_RELEASER(ShaderModule, ShaderModuleRelease)
HM_WGPU_RELEASER(BindGroupLayout, BindGroupLayoutRelease)
HM_WGPU_RELEASER(BindGroup, BindGroupRelease)
HM_WGPU_RELEASER(PipelineLayout, PipelineLayoutRelease)
HM_WGPU_RELEASER(RenderPipeline, RenderPipelineRelease)
HM_WGPU_RELEASER(ComputePipeline, ComputePipelineRelease)
HM_WGPU_RELEASER(QuerySet, QuerySetRelease)
HM_WGPU_RELEASER(CommandEncoder, CommandEncoderRelease)
HM_WGPU_RELEASER(CommandBuffer, CommandBufferRelease)
#undef HM_WGPU_RELEASER
using BufferH = Handle<WGPUBuffer, release_Buffer>;
using TextureH = Handle<WGPUTexture, release_Texture>;
using ViewH = Handle<WGPUTextureView, release_TextureView>;
using SamplerH = Handle<WGPUSampler, release_Sampler>;
using ModuleH = Handle<WGPUShaderModule, release_ShaderModule>;
using LayoutH = Handle<WGPUBindGroupLayout, release_BindGroupLayout>;
using GroupH = Handle<WGPUBindGroup, release_BindGroup>;
using PipelineLayoutH = Handle<WGPUPipelineLayout, release_PipelineLayout>;
using RenderPipelineH = Handle<WGPURenderPipeline, release_RenderPipeline>;
using ComputePipelineH = Handle<WGPUComputePipeline, release_ComputePipeline>;
using QuerySetH = Handle<WGPUQuerySet, release_QuerySet>;
using EncoderH = Handle<WGPUCommandEncoder, release_CommandEncoder>;
using CommandBufferH = Handle<WGPUCommandBuffer, release_CommandBuffer>;

// Counts a live RHI object on its device.
class Live {
public:
    explicit Live(uint64_t& c) : c_(c) { ++c_; }
    ~Live() { --c_; }
    Live(const Live&) = delete;
    Live& operator=(const Live&) = delete;

private:
    uint64_t& c_;
};

// What a sampled texture binding needs in WebGPU, decided by the bound texture's format and
// sampler (WebGPU types bind-group-layout entries by sample type; the RHI's layouts do not).
enum class SampleKind : char { Float = 'f', Unfilterable = 'u', Depth = 'd', Uint = 'i' };
// A layout key's access mark for an entry no stage of the pipeline uses (left out of the
// WebGPU layout and bind group).
inline constexpr char kUnusedEntry = 'x';

class WgBuffer final : public rhi::Buffer {
public:
    WgBuffer(WebGpuDevice& d, const rhi::BufferDesc& desc);
    ~WgBuffer() override;
    WGPUBuffer handle() const { return buffer_.get(); }
    uint64_t wgpu_size() const { return size_; }

private:
    WebGpuDevice& device_;
    Live live_;
    uint64_t size_ = 0;
    BufferH buffer_;
};

class WgTexture final : public rhi::Texture {
public:
    WgTexture(WebGpuDevice& d, const rhi::TextureDesc& desc);
    ~WgTexture() override;
    WGPUTexture handle() const { return texture_.get(); }
    // The format WebGPU holds it in (wider than the RHI's for storage formats WebGPU lacks).
    rhi::Format wgpu_format() const { return wgpu_format_; }
    // A 2D view of one mip and layer (attachments, resolve targets, storage).
    WGPUTextureView view_2d(uint32_t mip, uint32_t layer) const;
    // The whole texture as its RHI type (sampling).
    WGPUTextureView sampled_view() const;
    // Storage binding: every layer of one mip as the layout's type.
    WGPUTextureView storage_view(uint32_t mip, rhi::TextureType type) const;
    // Records that `layer` of `mip` was written; true once all six faces of that cube level have
    // been (WebGpuDevice::refresh_cube_borders).
    bool note_cube_write(uint32_t mip, uint32_t layer);

private:
    WebGpuDevice& device_;
    Live live_;
    uint64_t bytes_ = 0;
    rhi::Format wgpu_format_;
    TextureH texture_;
    mutable std::map<std::string, ViewH> views_;
    std::vector<uint8_t> faces_written_;  // per mip of a cube: a bit per face written
};

class WgSampler final : public rhi::Sampler {
public:
    WgSampler(WebGpuDevice& d, const rhi::SamplerDesc& desc);
    WGPUSampler handle() const { return sampler_.get(); }
    // The same sampler with nearest filters (WebGPU cannot filter depth or unfilterable formats).
    WGPUSampler nearest() const { return nearest_.get(); }

private:
    Live live_;
    SamplerH sampler_, nearest_;
};

class WgShader final : public rhi::Shader {
public:
    WgShader(WebGpuDevice& d, const rhi::ShaderDesc& desc);
    // The module for this shader with its push-constant block moved to `push_set` (-1: none).
    // push_storage: as a read-only storage block (push_block_needs_storage in spirv_bridge.h).
    WGPUShaderModule module(int push_set, bool push_storage) const;
    const std::map<std::pair<uint32_t, uint32_t>, ResourceAccess>& access() const { return access_; }
    bool push_needs_storage() const { return push_needs_storage_; }

private:
    WebGpuDevice& device_;
    Live live_;
    std::map<std::pair<uint32_t, uint32_t>, ResourceAccess> access_;
    bool push_needs_storage_ = false;
    mutable std::map<std::pair<int, bool>, ModuleH> modules_;
};

class WgBindGroupLayout final : public rhi::BindGroupLayout {
public:
    WgBindGroupLayout(WebGpuDevice& d, const rhi::BindGroupLayoutDesc& desc) : rhi::BindGroupLayout(desc), live_(*live_counter(d)) {}
    static uint64_t* live_counter(WebGpuDevice& d);

private:
    Live live_;
};

// A resolved group: the WebGPU bind groups are made when a pipeline first uses it, for the
// layout that pipeline needs (the sample kinds come from here, storage access from the shader).
class WgBindGroup final : public rhi::BindGroup {
public:
    WgBindGroup(WebGpuDevice& d, const rhi::BindGroupDesc& desc);
    // One char per layout entry (SampleKind for sampled textures, '-' otherwise).
    const std::string& kinds() const { return kinds_; }
    // The group for a layout key (WebGpuDevice::layout_key); `push`: with the push ring entry.
    WGPUBindGroup group(const std::string& key, WGPUBindGroupLayout layout, bool push) const;

private:
    WebGpuDevice& device_;
    Live live_;
    rhi::BindGroupDesc desc_;
    std::string kinds_;
    mutable std::map<std::string, GroupH> groups_;
};

class WgPipeline final : public rhi::Pipeline {
public:
    WgPipeline(WebGpuDevice& d, const rhi::GraphicsPipelineDesc& desc);
    WgPipeline(WebGpuDevice& d, const rhi::ComputePipelineDesc& desc);
    // The set the push-constant block lives in (-1: none) and whether it has a group of its own.
    int push_set() const { return push_set_; }
    bool push_dedicated() const { return push_dedicated_; }
    bool push_storage() const { return push_storage_; }
    uint32_t set_count() const { return set_count_; }
    // The layout key of set s given the groups bound (null where none is needed).
    std::string set_key(uint32_t s, const WgBindGroup* group) const;
    WGPURenderPipeline render(const std::array<std::string, rhi::kMaxBindGroups>& keys) const;
    WGPUComputePipeline compute(const std::array<std::string, rhi::kMaxBindGroups>& keys) const;

private:
    void init_layout();
    void check_webgpu_limits() const;
    WGPUPipelineLayout pipeline_layout(const std::array<std::string, rhi::kMaxBindGroups>& keys) const;
    WebGpuDevice& device_;
    Live live_;
    rhi::GraphicsPipelineDesc gdesc_;
    rhi::ComputePipelineDesc cdesc_;
    int push_set_ = -1;
    bool push_dedicated_ = false;
    bool push_storage_ = false;  // the push block is a read-only storage block in every stage
    uint32_t set_count_ = 0;
    std::map<std::pair<uint32_t, uint32_t>, ResourceAccess> access_;
    mutable std::map<std::string, RenderPipelineH> render_;
    mutable std::map<std::string, ComputePipelineH> compute_;
    mutable std::map<std::string, PipelineLayoutH> layouts_;
};

// The window's swapchain: the frame is drawn into a texture of the RHI's (the surface's format
// with sRGB encoding), copied into the surface's current texture at present() (WebGPU lends a
// surface texture only between getCurrentTexture and present; the RHI's acquire() hands out
// one texture that stays valid until present()).
class WgSwapchain final : public rhi::Swapchain {
public:
    WgSwapchain(WebGpuDevice& d, uint32_t width, uint32_t height, bool vsync);
    ~WgSwapchain() override;
    rhi::Format format() const override { return format_; }
    uint32_t width() const override { return width_; }
    uint32_t height() const override { return height_; }

protected:
    const rhi::Texture* do_acquire() override { return texture_.get(); }
    void do_present() override;
    void do_resize(uint32_t width, uint32_t height) override;

private:
    WebGpuDevice& device_;
    WGPUTextureFormat surface_format_ = WGPUTextureFormat_Undefined;
    rhi::Format format_ = rhi::Format::BGRA8_SRGB;
    WGPUPresentMode present_mode_ = WGPUPresentMode_Fifo;
    WGPUCompositeAlphaMode alpha_ = WGPUCompositeAlphaMode_Auto;
    uint32_t width_ = 0, height_ = 0;
    std::unique_ptr<rhi::Texture> texture_;
};

// One submission's pending work: its readback buffers and timer queries.
struct Readback {
    BufferH buffer;
    uint32_t width = 0, height = 0, row_bytes = 0, padded_row = 0, rows = 0;
    uint32_t texel = 0, rhi_texel = 0;  // a widened storage format keeps the first rhi_texel bytes
};

class WebGpuDevice final : public rhi::Device {
public:
    explicit WebGpuDevice(const rhi::DeviceDesc& desc);
    ~WebGpuDevice() override;
    const rhi::DeviceInfo& info() const override { return info_; }
    uint64_t live_objects() const override { return live_; }
    uint64_t allocated_bytes() const override { return allocated_; }
    uint64_t peak_allocated_bytes() const override { return peak_; }

    WGPUDevice device() const { return device_; }
    WGPUAdapter adapter() const { return adapter_; }
    WGPUSurface surface() const { return surface_; }
    WGPUQueue queue() const { return queue_; }
    WGPUInstance instance() const { return instance_; }
    uint64_t& live() { return live_; }
    void charge(int64_t bytes) {
        allocated_ += uint64_t(bytes);
        peak_ = std::max(peak_, allocated_);
    }
    bool float32_filterable() const { return float32_filterable_; }
    uint32_t max_storage_buffers_per_stage() const { return max_storage_buffers_; }
    // Runs `make` inside a validation error scope; throws rhi::Error "<what>: <Dawn's message>".
    template <class F>
    auto checked(const std::string& what, F&& make) {
        push_scope();
        auto result = make();
        pop_scope(what);
        return result;
    }
    void push_scope();
    void pop_scope(const std::string& what);
    // The bind group layout for a key (device-wide cache; Dawn dedupes equal layouts anyway).
    WGPUBindGroupLayout bind_group_layout(const rhi::BindGroupLayoutDesc* desc, const std::string& key);
    // Layout key: one char per entry (kind, storage access), plus kPushUniform or kPushStorage
    // when it carries the ring ('\0': it does not).
    static std::string layout_key(const rhi::BindGroupLayoutDesc& desc, const std::string& kinds, const std::string& access, char push);
    WGPUBuffer push_ring() const { return ring_.get(); }
    WGPUBindGroup push_group(bool storage);
    WGPUBindGroup empty_group();
    // Reserves a 256-byte slot of the push ring for data written at the next submit.
    uint32_t push_slot();
    // Waits for every submission (internal uses: readbacks, the ring's wrap).
    void wait_all();
    void process_events();
    // Blocks until `done` is true, processing Dawn's events (bounded).
    void wait_for(const bool& done, const char* what);
    std::vector<std::byte> read_subresource_now(const rhi::Texture& t, uint32_t mip, uint32_t layer);
    void record_readback(WGPUCommandEncoder enc, const rhi::Texture& t, uint32_t mip, uint32_t layer, Readback& out);
    std::vector<std::byte> finish_readback(Readback& rb);
    void error(const std::string& text) { messages_.push_back({rhi::MessageSeverity::Error, text, rhi::MessageType::Validation}); }
    std::chrono::steady_clock::time_point created() const { return created_; }

protected:
    HM_RHI_DEVICE_OVERRIDES  // every do_ hook of rhi/include/hm/rhi/commands.h

private:
    struct Pending {
        std::vector<Readback> readbacks;
        std::vector<std::string> timer_names;
        BufferH timer_readback;  // resolved timestamps, 2 per timer
        uint32_t timer_count = 0;
    };
    void submit_buffer(WGPUCommandBuffer cb, rhi::SubmissionId id);
    void throw_if_lost(const std::string& call) const;
    // SwiftShader: a draw that samples one cube level, so its cross-face borders are prepared
    // before a compute shader samples it (see cube_border_refresh_).
    void refresh_cube_borders(const WgTexture& t, uint32_t mip);

    rhi::DeviceInfo info_;
    BlobCache blob_cache_;  // the on-disk pipeline cache (before the device: Dawn calls it)
    WGPUInstance instance_ = nullptr;
    WGPUSurface surface_ = nullptr;  // from DeviceDesc::window (NativeWindow): the viewer's
    WGPUAdapter adapter_ = nullptr;
    WGPUDevice device_ = nullptr;
    WGPUQueue queue_ = nullptr;
    bool float32_filterable_ = false;
    bool timestamps_ = false;
    uint32_t max_storage_buffers_ = 8;  // maxStorageBuffersPerShaderStage (WebGPU's default until the adapter says)
    // SwiftShader derives the border texels seamless cube filtering reads only when a draw or a
    // blit reads the image, never for a compute dispatch (rhi_vulkan's do_write_texture has the
    // same workaround with a blit, which WebGPU lacks): written cube levels get a 1x1 draw.
    bool cube_border_refresh_ = false;
    struct CubeRefresh {
        ModuleH module;
        LayoutH layout;
        PipelineLayoutH pipeline_layout;
        RenderPipelineH pipeline;
        TextureH target;
        ViewH target_view;
        SamplerH sampler;
    } cube_refresh_;
    uint64_t live_ = 0, allocated_ = 0, peak_ = 0;
    std::vector<rhi::Message> messages_;
    std::vector<std::string> scope_errors_;
    bool lost_ = false;
    std::string lost_message_;
    std::map<std::string, LayoutH> layouts_;
    BufferH ring_;
    GroupH push_groups_[2], empty_group_;  // the push group: uniform, read-only storage
    uint32_t ring_head_ = 0;
    std::vector<std::byte> ring_cpu_;  // the ring's bytes; [dirty_lo_, dirty_hi_) not yet written
    uint32_t dirty_lo_ = UINT32_MAX, dirty_hi_ = 0;
    void flush_ring();
    rhi::SubmissionId submitted_ = 0;
    rhi::SubmissionId completed_ = 0;
    std::map<rhi::SubmissionId, Pending> pending_;
    std::chrono::steady_clock::time_point created_ = std::chrono::steady_clock::now();
    friend class WgCommandList;

public:
    // Push data staged for the ring (written by the command lists, flushed at submit).
    std::byte* ring_bytes(uint32_t slot);
    static constexpr uint32_t kRingSlot = 256;
    static constexpr uint32_t kRingSlots = 8192;
    double timestamp_period_ns = 1.0;
    bool has_timestamps() const { return timestamps_; }
    void stage_pending(rhi::SubmissionId id, Pending p) { pending_[id] = std::move(p); }
    using PendingWork = Pending;
};

WGPUTextureFormat to_wgpu(rhi::Format f);
std::unique_ptr<rhi::CommandList> make_command_list(WebGpuDevice& device);

}  // namespace hm::webgpu
