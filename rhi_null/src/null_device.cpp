// The null backend: the whole backend contract (rhi/include/hm/rhi/device.h) with nothing
// behind it. The validation layer above it has checked every call, so each method here only
// keeps what a caller can observe without a GPU: live objects, allocated bytes, uploaded data,
// timer names and labels.
#include "hm/rhi_null/null_device.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <utility>

namespace hm::null {
namespace {

class NullDevice;

// Counts one live object on its device for as long as it exists.
class Live {
public:
    explicit Live(uint64_t& counter) : counter_(counter) { ++counter_; }
    ~Live() { --counter_; }
    Live(const Live&) = delete;
    Live& operator=(const Live&) = delete;

private:
    uint64_t& counter_;
};

// Bytes charged to allocated_bytes() while the object lives.
class Charge {
public:
    Charge(uint64_t& now, uint64_t& peak, uint64_t bytes) : now_(now), bytes_(bytes) {
        now_ += bytes_;
        peak = std::max(peak, now_);
    }
    ~Charge() { now_ -= bytes_; }
    Charge(const Charge&) = delete;
    Charge& operator=(const Charge&) = delete;

private:
    uint64_t& now_;
    uint64_t bytes_;
};

struct Counters {
    uint64_t live = 0;
    uint64_t allocated = 0;
    uint64_t peak = 0;
};

class NullBuffer final : public rhi::Buffer {
public:
    NullBuffer(Counters& c, const rhi::BufferDesc& d) : rhi::Buffer(d), live_(c.live), charge_(c.allocated, c.peak, d.size) {}
    // Host copy of what write_buffer stored; allocated on the first write.
    std::vector<std::byte>& bytes() {
        if (bytes_.empty()) bytes_.resize(desc_.size);
        return bytes_;
    }
    const std::vector<std::byte>* stored() const { return bytes_.empty() ? nullptr : &bytes_; }

private:
    Live live_;
    Charge charge_;
    std::vector<std::byte> bytes_;
};

uint64_t storage_bytes(const rhi::TextureDesc& d) {
    uint64_t bytes = 0;
    for (uint32_t m = 0; m < d.mips; ++m)
        bytes += rhi::image_bytes(d.format, std::max(1u, d.width >> m), std::max(1u, d.height >> m)) * d.layers;
    return bytes * d.samples;
}

class NullTexture final : public rhi::Texture {
public:
    NullTexture(Counters& c, const rhi::TextureDesc& d) : rhi::Texture(d), live_(c.live), charge_(c.allocated, c.peak, storage_bytes(d)) {}
    // Levels written by write_texture, by (mip, layer).
    std::map<std::pair<uint32_t, uint32_t>, std::vector<std::byte>> levels;

private:
    Live live_;
    Charge charge_;
};

// Objects that hold nothing but their desc and a live count.
template <class Base, class Desc>
class NullObject final : public Base {
public:
    NullObject(Counters& c, const Desc& d) : Base(d), live_(c.live) {}

private:
    Live live_;
};

class NullPipeline final : public rhi::Pipeline {
public:
    NullPipeline(Counters& c, const rhi::GraphicsPipelineDesc& d) : rhi::Pipeline(d), live_(c.live) {}
    NullPipeline(Counters& c, const rhi::ComputePipelineDesc& d) : rhi::Pipeline(d), live_(c.live) {}

private:
    Live live_;
};

class NullCommandList final : public rhi::CommandList {
public:
    explicit NullCommandList(const rhi::Device& device) : rhi::CommandList(device) {}
    std::vector<std::string> timers;  // in recording order
    std::vector<std::vector<std::byte>> readbacks;

    HM_RHI_COMMAND_LIST_OVERRIDES  // every do_ hook of rhi/include/hm/rhi/commands.h
};

class NullSwapchain final : public rhi::Swapchain {
public:
    NullSwapchain(rhi::Device& device, uint32_t w, uint32_t h) : device_(device) { do_resize(w, h); }
    rhi::Format format() const override { return rhi::Format::BGRA8_SRGB; }
    uint32_t width() const override { return image_ ? image_->desc().width : 0; }
    uint32_t height() const override { return image_ ? image_->desc().height : 0; }
    const rhi::Texture* do_acquire() override { return image_.get(); }
    void do_present() override {}
    void do_resize(uint32_t w, uint32_t h) override {
        image_.reset();
        if (w && h)
            image_ = device_.create_texture(
                {.format = format(), .width = w, .height = h, .usage = rhi::kTextureRenderTarget, .name = "null swapchain image"});
    }

private:
    rhi::Device& device_;
    std::unique_ptr<rhi::Texture> image_;
};

std::vector<std::byte> level_bytes(const rhi::Texture& t, uint32_t mip, uint32_t layer) {
    const auto& levels = static_cast<const NullTexture&>(t).levels;
    if (auto it = levels.find({mip, layer}); it != levels.end()) return it->second;
    return std::vector<std::byte>(rhi::image_bytes(t.desc().format, t.width(mip), t.height(mip)));
}

// Recording keeps only what a caller can observe: timer names and readbacks.
void NullCommandList::do_begin_render_pass(const rhi::RenderPassDesc&) {}
void NullCommandList::do_end_render_pass() {}
void NullCommandList::do_begin_compute_pass(const rhi::ComputePassDesc&) {}
void NullCommandList::do_end_compute_pass() {}
void NullCommandList::do_set_viewport(float, float, float, float) {}
void NullCommandList::do_set_scissor(int32_t, int32_t, uint32_t, uint32_t) {}
void NullCommandList::do_set_pipeline(const rhi::Pipeline&) {}
void NullCommandList::do_set_bind_group(uint32_t, const rhi::BindGroup&) {}
void NullCommandList::do_push_constants(const void*, uint32_t, uint32_t) {}
void NullCommandList::do_set_vertex_buffer(uint32_t, const rhi::Buffer&, uint64_t) {}
void NullCommandList::do_set_index_buffer(const rhi::Buffer&, rhi::IndexType, uint64_t) {}
void NullCommandList::do_draw(uint32_t, uint32_t, uint32_t, uint32_t) {}
void NullCommandList::do_draw_indexed(uint32_t, uint32_t, uint32_t, int32_t, uint32_t) {}
void NullCommandList::do_dispatch(uint32_t, uint32_t, uint32_t) {}
void NullCommandList::do_draw_indirect(const rhi::Buffer&, uint64_t, uint32_t, uint32_t) {}
void NullCommandList::do_draw_indexed_indirect(const rhi::Buffer&, uint64_t, uint32_t, uint32_t) {}
void NullCommandList::do_draw_indexed_indirect_count(const rhi::Buffer&, uint64_t, const rhi::Buffer&, uint64_t, uint32_t, uint32_t) {}
void NullCommandList::do_dispatch_indirect(const rhi::Buffer&, uint64_t) {}
void NullCommandList::do_begin_timer(const std::string& name) { timers.push_back(name); }
void NullCommandList::do_end_timer() {}
void NullCommandList::do_push_label(const std::string&) {}
void NullCommandList::do_pop_label() {}
// What the texture holds now: its uploaded level, or zeros (nothing draws here).
void NullCommandList::do_read_texture(const rhi::Texture& t, uint32_t mip, uint32_t layer) {
    readbacks.push_back(level_bytes(t, mip, layer));
}

class NullDevice final : public rhi::Device {
public:
    explicit NullDevice(const rhi::DeviceDesc& desc) {
        info_.backend = rhi::Backend::Null;
        info_.api_version = "none";
        info_.device_name = "null device (no GPU: validates and records, draws nothing)";
        info_.driver = "hm_rhi_null";
        info_.context = desc.window ? "window" : "headless";
        info_.presentable = desc.window.has_value();
        // Nothing is compiled, so nothing is cached (DeviceDesc::pipeline_cache_dir is ignored).
        info_.pipeline_cache.note = "off: the null backend compiles nothing";
        info_.depth_clamp = true;
        info_.bc_compression = true;
        info_.max_texture_units = 16;
        info_.max_texture_size = 16384;
        info_.max_anisotropy = 16.0f;
        // Every count the RHI knows, so the contract's multisampling rules run here too.
        info_.color_sample_counts = rhi::kKnownSampleCounts;
        info_.depth_sample_counts = rhi::kKnownSampleCounts;
        info_.depth_resolve = true;
        info_.draw_indirect_count = true;  // the whole contract, so the count form's checks run here too
        info_.indirect_first_instance = true;
        info_.bindless = true;  // texture arrays: the validation layer's checks run here too
        info_.max_bindless_textures = 4096;
        info_.bindless_note = "texture arrays (the null backend: nothing is sampled)";
        rhi::apply_known_driver_defects(info_, desc);
    }

    const rhi::DeviceInfo& info() const override { return info_; }
    uint64_t live_objects() const override { return counters_.live; }
    uint64_t allocated_bytes() const override { return counters_.allocated; }
    uint64_t peak_allocated_bytes() const override { return counters_.peak; }

protected:
    HM_RHI_DEVICE_OVERRIDES  // every do_ hook of rhi/include/hm/rhi/commands.h

public:
    void inject(rhi::Message m) { messages_.push_back(std::move(m)); }
    void hold(bool h) {
        held_ = h;
        if (!h) complete_ = last_;
    }

private:
    std::vector<rhi::Message> messages_;
    rhi::DeviceInfo info_;
    Counters counters_;
    std::map<rhi::SubmissionId, SubmissionResults> results_;  // submitted, not yet collected
    rhi::SubmissionId last_ = 0, complete_ = 0;
    bool held_ = false;
};

std::unique_ptr<rhi::Buffer> NullDevice::do_create_buffer(const rhi::BufferDesc& d) { return std::make_unique<NullBuffer>(counters_, d); }
std::unique_ptr<rhi::Texture> NullDevice::do_create_texture(const rhi::TextureDesc& d) {
    return std::make_unique<NullTexture>(counters_, d);
}
std::unique_ptr<rhi::Sampler> NullDevice::do_create_sampler(const rhi::SamplerDesc& d) {
    return std::make_unique<NullObject<rhi::Sampler, rhi::SamplerDesc>>(counters_, d);
}
std::unique_ptr<rhi::Shader> NullDevice::do_create_shader(const rhi::ShaderDesc& d) {
    return std::make_unique<NullObject<rhi::Shader, rhi::ShaderDesc>>(counters_, d);
}
std::unique_ptr<rhi::BindGroupLayout> NullDevice::do_create_bind_group_layout(const rhi::BindGroupLayoutDesc& d) {
    return std::make_unique<NullObject<rhi::BindGroupLayout, rhi::BindGroupLayoutDesc>>(counters_, d);
}
std::unique_ptr<rhi::BindGroup> NullDevice::do_create_bind_group(const rhi::BindGroupDesc& d) {
    return std::make_unique<NullObject<rhi::BindGroup, rhi::BindGroupDesc>>(counters_, d);
}
std::unique_ptr<rhi::Pipeline> NullDevice::do_create_graphics_pipeline(const rhi::GraphicsPipelineDesc& d) {
    return std::make_unique<NullPipeline>(counters_, d);
}
std::unique_ptr<rhi::Pipeline> NullDevice::do_create_compute_pipeline(const rhi::ComputePipelineDesc& d) {
    return std::make_unique<NullPipeline>(counters_, d);
}
std::unique_ptr<rhi::Swapchain> NullDevice::do_create_swapchain(uint32_t w, uint32_t h, bool) {
    return std::make_unique<NullSwapchain>(*this, w, h);
}

void NullDevice::do_write_buffer(rhi::Buffer& b, uint64_t offset, std::span<const std::byte> data) {
    std::memcpy(static_cast<NullBuffer&>(b).bytes().data() + offset, data.data(), data.size());
}
void NullDevice::do_write_texture(rhi::Texture& t, uint32_t mip, uint32_t layer, std::span<const std::byte> data) {
    static_cast<NullTexture&>(t).levels[{mip, layer}].assign(data.begin(), data.end());
}
std::vector<std::byte> NullDevice::do_read_texture(const rhi::Texture& t, uint32_t mip, uint32_t layer) {
    return level_bytes(t, mip, layer);
}
std::vector<std::byte> NullDevice::do_read_buffer(const rhi::Buffer& b, uint64_t offset, uint64_t size) {
    std::vector<std::byte> out(size);
    if (const auto* stored = static_cast<const NullBuffer&>(b).stored()) std::memcpy(out.data(), stored->data() + offset, size);
    return out;
}

std::unique_ptr<rhi::CommandList> NullDevice::do_begin_commands() { return std::make_unique<NullCommandList>(*this); }
void NullDevice::do_submit(rhi::CommandList& commands, rhi::SubmissionId id) {
    auto& list = static_cast<NullCommandList&>(commands);
    SubmissionResults r;
    for (const std::string& name : list.timers) r.timers.push_back({name, 0.0, rhi::TimerSource::NotMeasured});
    r.readbacks = std::move(list.readbacks);
    results_.emplace(id, std::move(r));
    last_ = id;
    if (!held_) complete_ = id;
}
bool NullDevice::do_wait(rhi::SubmissionId id, std::chrono::nanoseconds) { return id <= complete_; }
bool NullDevice::do_is_complete(rhi::SubmissionId id) { return id <= complete_; }
void NullDevice::do_wait_idle() { complete_ = last_; }
rhi::Device::SubmissionResults NullDevice::do_collect(rhi::SubmissionId id) {
    auto it = results_.find(id);
    SubmissionResults r = std::move(it->second);
    results_.erase(it);
    return r;
}
std::vector<rhi::Message> NullDevice::do_take_messages() { return std::exchange(messages_, {}); }

}  // namespace

std::unique_ptr<rhi::Device> create_device(const rhi::DeviceDesc& desc) { return std::make_unique<NullDevice>(desc); }

void inject_message(rhi::Device& device, rhi::Message message) { dynamic_cast<NullDevice&>(device).inject(std::move(message)); }

void hold_submissions(rhi::Device& device, bool hold) { dynamic_cast<NullDevice&>(device).hold(hold); }

}  // namespace hm::null
