// The WebGPU command list: one WGPUCommandEncoder per list, recorded as the RHI calls arrive.
// Bind groups and the pipeline are applied at each draw or dispatch (flush): the WebGPU
// pipeline and bind groups depend on what is bound together (sample kinds, the push ring).
#include <cstring>

#include "webgpu_internal.h"

namespace hm::webgpu {
namespace {

constexpr uint32_t kMaxQueries = 2 * rhi::kMaxTimersPerList;

class WgCommandList final : public rhi::CommandList {
public:
    explicit WgCommandList(WebGpuDevice& d) : rhi::CommandList(d), device_(d) {
        encoder_ = EncoderH(api().DeviceCreateCommandEncoder(d.device(), nullptr));
    }

    WebGpuDevice& device_;
    EncoderH encoder_;
    WGPURenderPassEncoder render_ = nullptr;
    WGPUComputePassEncoder compute_ = nullptr;
    const WgPipeline* pipeline_ = nullptr;
    bool pipeline_dirty_ = true;
    std::array<const WgBindGroup*, rhi::kMaxBindGroups> groups_{};
    std::array<WGPUBindGroup, rhi::kMaxBindGroups> bound_{};
    std::array<uint32_t, rhi::kMaxBindGroups> bound_offset_{};
    WGPURenderPipeline bound_render_ = nullptr;
    WGPUComputePipeline bound_compute_ = nullptr;
    std::array<std::byte, rhi::kMaxPushConstantBytes> push_{};
    bool push_dirty_ = false;
    uint32_t push_offset_ = 0;
    uint32_t pass_width_ = 0, pass_height_ = 0;
    // Timers: timestamp indices into one query set; a point inside a pass waits for its end.
    QuerySetH queries_;
    uint32_t query_count_ = 0;
    std::vector<std::string> timer_names_;
    std::vector<uint32_t> pending_points_;
    std::vector<Readback> readbacks_;

    void reset_bindings() {
        pipeline_ = nullptr;
        groups_ = {};
        bound_ = {};
        bound_offset_ = {};
        bound_render_ = nullptr;
        bound_compute_ = nullptr;
        push_dirty_ = false;
    }

    void do_begin_render_pass(const rhi::RenderPassDesc& desc) override {
        std::vector<WGPURenderPassColorAttachment> colors;
        for (const rhi::ColorAttachment& c : desc.colors) {
            WGPURenderPassColorAttachment a = WGPU_RENDER_PASS_COLOR_ATTACHMENT_INIT;
            a.view = static_cast<const WgTexture&>(*c.texture).view_2d(c.mip, c.layer);
            a.loadOp = c.load == rhi::LoadOp::Load ? WGPULoadOp_Load : WGPULoadOp_Clear;
            a.storeOp = c.store == rhi::StoreOp::Store ? WGPUStoreOp_Store : WGPUStoreOp_Discard;
            a.clearValue = {c.clear[0], c.clear[1], c.clear[2], c.clear[3]};
            if (c.resolve) a.resolveTarget = static_cast<const WgTexture&>(*c.resolve).view_2d(0, 0);
            colors.push_back(a);
        }
        WGPURenderPassDepthStencilAttachment depth = WGPU_RENDER_PASS_DEPTH_STENCIL_ATTACHMENT_INIT;
        WGPURenderPassDescriptor rp = WGPU_RENDER_PASS_DESCRIPTOR_INIT;
        rp.label = view(desc.name);
        rp.colorAttachmentCount = colors.size();
        rp.colorAttachments = colors.data();
        const rhi::Texture* first = desc.colors.empty() ? desc.depth->texture : desc.colors[0].texture;
        uint32_t mip = desc.colors.empty() ? 0 : desc.colors[0].mip;
        pass_width_ = first->width(mip);
        pass_height_ = first->height(mip);
        if (desc.depth) {
            depth.view = static_cast<const WgTexture&>(*desc.depth->texture).view_2d(0, desc.depth->layer);
            depth.depthLoadOp = desc.depth->load == rhi::LoadOp::Load ? WGPULoadOp_Load : WGPULoadOp_Clear;
            depth.depthStoreOp = desc.depth->store == rhi::StoreOp::Store ? WGPUStoreOp_Store : WGPUStoreOp_Discard;
            depth.depthClearValue = desc.depth->clear;
            rp.depthStencilAttachment = &depth;
        }
        render_ = api().CommandEncoderBeginRenderPass(encoder_.get(), &rp);
        reset_bindings();
    }
    void do_end_render_pass() override {
        api().RenderPassEncoderEnd(render_);
        api().RenderPassEncoderRelease(render_);
        render_ = nullptr;
        write_pending_points();
    }
    void do_begin_compute_pass(const rhi::ComputePassDesc& desc) override {
        WGPUComputePassDescriptor cp = WGPU_COMPUTE_PASS_DESCRIPTOR_INIT;
        cp.label = view(desc.name);
        compute_ = api().CommandEncoderBeginComputePass(encoder_.get(), &cp);
        reset_bindings();
    }
    void do_end_compute_pass() override {
        api().ComputePassEncoderEnd(compute_);
        api().ComputePassEncoderRelease(compute_);
        compute_ = nullptr;
        write_pending_points();
    }
    void do_set_viewport(float x, float y, float w, float h) override {
        api().RenderPassEncoderSetViewport(render_, x, y, w, h, 0.0f, 1.0f);
    }
    void do_set_scissor(int32_t x, int32_t y, uint32_t w, uint32_t h) override {
        // WebGPU refuses a rectangle past the attachment: clip it (the visible result is the same).
        int64_t x0 = std::clamp<int64_t>(x, 0, pass_width_), y0 = std::clamp<int64_t>(y, 0, pass_height_);
        int64_t x1 = std::clamp<int64_t>(int64_t(x) + w, 0, pass_width_), y1 = std::clamp<int64_t>(int64_t(y) + h, 0, pass_height_);
        api().RenderPassEncoderSetScissorRect(render_, uint32_t(x0), uint32_t(y0), uint32_t(x1 - x0), uint32_t(y1 - y0));
    }
    void do_set_pipeline(const rhi::Pipeline& p) override {
        pipeline_ = static_cast<const WgPipeline*>(&p);
        push_dirty_ = false;
    }
    void do_set_bind_group(uint32_t index, const rhi::BindGroup& g) override { groups_[index] = static_cast<const WgBindGroup*>(&g); }
    void do_push_constants(const void* data, uint32_t size, uint32_t offset) override {
        std::memcpy(push_.data() + offset, data, size);
        push_dirty_ = true;
    }
    void do_set_vertex_buffer(uint32_t slot, const rhi::Buffer& b, uint64_t offset) override {
        const auto& buf = static_cast<const WgBuffer&>(b);
        api().RenderPassEncoderSetVertexBuffer(render_, slot, buf.handle(), offset, buf.wgpu_size() - offset);
    }
    void do_set_index_buffer(const rhi::Buffer& b, rhi::IndexType type, uint64_t offset) override {
        const auto& buf = static_cast<const WgBuffer&>(b);
        api().RenderPassEncoderSetIndexBuffer(render_, buf.handle(),
                                              type == rhi::IndexType::U16 ? WGPUIndexFormat_Uint16 : WGPUIndexFormat_Uint32, offset,
                                              buf.wgpu_size() - offset);
    }

    // Applies the pipeline variant and the groups the bound state needs.
    void flush() {
        const WgPipeline& p = *pipeline_;
        if (p.push_set() >= 0 && push_dirty_) {
            push_offset_ = device_.push_slot();
            std::memcpy(device_.ring_bytes(push_offset_), push_.data(), p.layout().push_constant_size);
            push_dirty_ = false;
        }
        std::array<std::string, rhi::kMaxBindGroups> keys;
        for (uint32_t s = 0; s < p.set_count(); ++s) {
            bool needs_group = s < p.layout().groups.size() && p.layout().groups[s] && !(int(s) == p.push_set() && p.push_dedicated());
            keys[s] = p.set_key(s, needs_group ? groups_[s] : nullptr);
        }
        if (render_) {
            WGPURenderPipeline rp = p.render(keys);
            if (rp != bound_render_) {
                api().RenderPassEncoderSetPipeline(render_, rp);
                bound_render_ = rp;
            }
        } else {
            WGPUComputePipeline cp = p.compute(keys);
            if (cp != bound_compute_) {
                api().ComputePassEncoderSetPipeline(compute_, cp);
                bound_compute_ = cp;
            }
        }
        for (uint32_t s = 0; s < p.set_count(); ++s) {
            bool push = int(s) == p.push_set();
            WGPUBindGroup g;
            if (push && p.push_dedicated())
                g = device_.push_group(p.push_storage());
            else if (s < p.layout().groups.size() && p.layout().groups[s])
                g = groups_[s]->group(keys[s], device_.bind_group_layout(&p.layout().groups[s]->desc(), keys[s]), push);
            else
                g = device_.empty_group();
            uint32_t offset = push ? push_offset_ : 0;
            if (g == bound_[s] && offset == bound_offset_[s]) continue;
            bound_[s] = g;
            bound_offset_[s] = offset;
            if (render_)
                api().RenderPassEncoderSetBindGroup(render_, s, g, push ? 1 : 0, push ? &offset : nullptr);
            else
                api().ComputePassEncoderSetBindGroup(compute_, s, g, push ? 1 : 0, push ? &offset : nullptr);
        }
    }

    void do_draw(uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex, uint32_t first_instance) override {
        flush();
        api().RenderPassEncoderDraw(render_, vertex_count, instance_count, first_vertex, first_instance);
    }
    void do_draw_indexed(uint32_t index_count, uint32_t instance_count, uint32_t first_index, int32_t vertex_offset,
                         uint32_t first_instance) override {
        flush();
        api().RenderPassEncoderDrawIndexed(render_, index_count, instance_count, first_index, vertex_offset, first_instance);
    }
    void do_dispatch(uint32_t x, uint32_t y, uint32_t z) override {
        flush();
        api().ComputePassEncoderDispatchWorkgroups(compute_, x, y, z);
    }
    // WebGPU has no multi-draw: one indirect draw per record. No count form
    // (DeviceInfo::draw_indirect_count is false, so the validation layer refuses it).
    void do_draw_indirect(const rhi::Buffer& args, uint64_t offset, uint32_t draw_count, uint32_t stride) override {
        flush();
        WGPUBuffer b = static_cast<const WgBuffer&>(args).handle();
        for (uint32_t i = 0; i < draw_count; ++i) api().RenderPassEncoderDrawIndirect(render_, b, offset + uint64_t(i) * stride);
    }
    void do_draw_indexed_indirect(const rhi::Buffer& args, uint64_t offset, uint32_t draw_count, uint32_t stride) override {
        flush();
        WGPUBuffer b = static_cast<const WgBuffer&>(args).handle();
        for (uint32_t i = 0; i < draw_count; ++i) api().RenderPassEncoderDrawIndexedIndirect(render_, b, offset + uint64_t(i) * stride);
    }
    void do_draw_indexed_indirect_count(const rhi::Buffer&, uint64_t, const rhi::Buffer&, uint64_t, uint32_t, uint32_t) override {
        throw rhi::Error::unsupported("indirect draw count", "WebGPU backend: WebGPU has no indirect draw count");
    }
    void do_dispatch_indirect(const rhi::Buffer& args, uint64_t offset) override {
        flush();
        api().ComputePassEncoderDispatchWorkgroupsIndirect(compute_, static_cast<const WgBuffer&>(args).handle(), offset);
    }

    // A timestamp outside any pass is an empty compute pass that writes it at its beginning
    // (WebGPU core writes timestamps only at pass boundaries); inside a pass, at the pass's end.
    void timestamp_point() {
        if (!device_.has_timestamps()) return;
        if (!queries_) {
            WGPUQuerySetDescriptor qd = WGPU_QUERY_SET_DESCRIPTOR_INIT;
            qd.type = WGPUQueryType_Timestamp;
            qd.count = kMaxQueries;
            queries_ = QuerySetH(api().DeviceCreateQuerySet(device_.device(), &qd));
        }
        uint32_t index = query_count_++;
        if (render_ || compute_)
            pending_points_.push_back(index);
        else
            write_point(index);
    }
    void write_point(uint32_t index) {
        WGPUPassTimestampWrites tw = WGPU_PASS_TIMESTAMP_WRITES_INIT;
        tw.querySet = queries_.get();
        tw.beginningOfPassWriteIndex = index;
        WGPUComputePassDescriptor cp = WGPU_COMPUTE_PASS_DESCRIPTOR_INIT;
        cp.timestampWrites = &tw;
        WGPUComputePassEncoder e = api().CommandEncoderBeginComputePass(encoder_.get(), &cp);
        api().ComputePassEncoderEnd(e);
        api().ComputePassEncoderRelease(e);
    }
    void write_pending_points() {
        for (uint32_t i : pending_points_) write_point(i);
        pending_points_.clear();
    }
    void do_begin_timer(const std::string& name) override {
        timer_names_.push_back(name);
        timestamp_point();
    }
    void do_end_timer() override { timestamp_point(); }
    void do_push_label(const std::string& name) override {
        if (render_)
            api().RenderPassEncoderPushDebugGroup(render_, view(name));
        else if (compute_)
            api().ComputePassEncoderPushDebugGroup(compute_, view(name));
        else
            api().CommandEncoderPushDebugGroup(encoder_.get(), view(name));
        label_in_pass_.push_back(render_ ? 'r' : compute_ ? 'c' : 'e');
    }
    void do_pop_label() override {
        char where = label_in_pass_.back();
        label_in_pass_.pop_back();
        // A label opened outside a pass and closed inside one (or the reverse) pops where it
        // was pushed only if that encoder is still open; WebGPU scopes labels per encoder.
        if (where == 'r' && render_)
            api().RenderPassEncoderPopDebugGroup(render_);
        else if (where == 'c' && compute_)
            api().ComputePassEncoderPopDebugGroup(compute_);
        else if (where == 'e' && !render_ && !compute_)
            api().CommandEncoderPopDebugGroup(encoder_.get());
        else
            unbalanced_labels_.push_back(where);
    }
    void do_read_texture(const rhi::Texture& t, uint32_t mip, uint32_t layer) override {
        readbacks_.emplace_back();
        device_.record_readback(encoder_.get(), t, mip, layer, readbacks_.back());
    }
    std::vector<char> label_in_pass_, unbalanced_labels_;
};

}  // namespace

std::unique_ptr<rhi::CommandList> make_command_list(WebGpuDevice& device) { return std::make_unique<WgCommandList>(device); }

void WebGpuDevice::do_submit(rhi::CommandList& commands, rhi::SubmissionId id) {
    throw_if_lost("submit");
    auto& list = static_cast<WgCommandList&>(commands);
    // Labels still open on the encoder (pushed outside a pass, popped inside one) close here.
    for (char where : list.unbalanced_labels_)
        if (where == 'e') api().CommandEncoderPopDebugGroup(list.encoder_.get());
    Pending p;
    p.readbacks = std::move(list.readbacks_);
    p.timer_names = std::move(list.timer_names_);
    if (list.query_count_) {
        WGPUBufferDescriptor bd = WGPU_BUFFER_DESCRIPTOR_INIT;
        bd.size = uint64_t(list.query_count_) * 8;
        bd.usage = WGPUBufferUsage_QueryResolve | WGPUBufferUsage_CopySrc;
        BufferH resolve(api().DeviceCreateBuffer(device_, &bd));
        bd.usage = WGPUBufferUsage_MapRead | WGPUBufferUsage_CopyDst;
        p.timer_readback = BufferH(api().DeviceCreateBuffer(device_, &bd));
        api().CommandEncoderResolveQuerySet(list.encoder_.get(), list.queries_.get(), 0, list.query_count_, resolve.get(), 0);
        api().CommandEncoderCopyBufferToBuffer(list.encoder_.get(), resolve.get(), 0, p.timer_readback.get(), 0, bd.size);
        p.timer_count = list.query_count_;
    }
    WGPUCommandBuffer cb =
        checked("submit: wgpuCommandEncoderFinish", [&] { return api().CommandEncoderFinish(list.encoder_.get(), nullptr); });
    CommandBufferH owned(cb);
    submit_buffer(cb, id);
    pending_[id] = std::move(p);
}

rhi::Device::SubmissionResults WebGpuDevice::do_collect(rhi::SubmissionId id) {
    SubmissionResults r;
    auto it = pending_.find(id);
    if (it == pending_.end()) return r;
    Pending& p = it->second;
    std::vector<uint64_t> stamps;
    if (p.timer_count) {
        Readback rb;
        rb.buffer = std::move(p.timer_readback);
        rb.row_bytes = rb.padded_row = p.timer_count * 8;
        rb.rows = 1;
        std::vector<std::byte> bytes = finish_readback(rb);
        stamps.resize(p.timer_count);
        std::memcpy(stamps.data(), bytes.data(), bytes.size());
    }
    for (size_t i = 0; i < p.timer_names.size(); ++i) {
        rhi::TimerResult t{p.timer_names[i], 0.0, rhi::TimerSource::PassBoundary};
        if (2 * i + 1 < stamps.size() && stamps[2 * i + 1] >= stamps[2 * i]) t.ms = double(stamps[2 * i + 1] - stamps[2 * i]) * 1e-6;
        if (stamps.empty()) t.source = rhi::TimerSource::NotMeasured;
        r.timers.push_back(t);
    }
    for (Readback& rb : p.readbacks) r.readbacks.push_back(finish_readback(rb));
    pending_.erase(it);
    return r;
}

}  // namespace hm::webgpu
