// Command recording: passes with automatic layout transitions, state binding, draws, timers.
//
// Layouts are tracked on each texture as commands are *recorded*, so command lists must be
// submitted in the order they were recorded (the usual one-list-per-frame pattern does this).
#include <algorithm>

#include "vk_internal.h"

namespace hm::vk {
namespace {

constexpr uint32_t kMaxTimers = 64;  // per command list

const char* layout_name(VkImageLayout l) {
    switch (l) {
        case VK_IMAGE_LAYOUT_UNDEFINED: return "UNDEFINED (never written)";
        case VK_IMAGE_LAYOUT_GENERAL: return "GENERAL (storage image)";
        case VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL: return "COLOR_ATTACHMENT_OPTIMAL";
        case VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL: return "DEPTH_ATTACHMENT_OPTIMAL";
        case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL: return "SHADER_READ_ONLY_OPTIMAL";
        case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL: return "TRANSFER_SRC_OPTIMAL";
        case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL: return "TRANSFER_DST_OPTIMAL";
        case VK_IMAGE_LAYOUT_PRESENT_SRC_KHR: return "PRESENT_SRC_KHR";
        default: return "another layout";
    }
}

VkAttachmentLoadOp to_vk(rhi::LoadOp op) {
    switch (op) {
        case rhi::LoadOp::Load: return VK_ATTACHMENT_LOAD_OP_LOAD;
        case rhi::LoadOp::Clear: return VK_ATTACHMENT_LOAD_OP_CLEAR;
        case rhi::LoadOp::DontCare: return VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    }
    return VK_ATTACHMENT_LOAD_OP_LOAD;
}

VkAttachmentStoreOp to_vk(rhi::StoreOp op) {
    return op == rhi::StoreOp::Store ? VK_ATTACHMENT_STORE_OP_STORE : VK_ATTACHMENT_STORE_OP_DONT_CARE;
}

bool same_layout(const rhi::BindGroupLayout& a, const rhi::BindGroupLayout& b) {
    if (&a == &b) return true;
    const auto& x = a.desc().entries;
    const auto& y = b.desc().entries;
    if (x.size() != y.size()) return false;
    for (size_t i = 0; i < x.size(); ++i) {
        if (x[i].binding != y[i].binding || x[i].type != y[i].type || x[i].stages != y[i].stages) return false;
    }
    return true;
}

}  // namespace

void add_transition(std::vector<VkImageMemoryBarrier2>& out, const VulkanTexture& t, uint32_t mip,
                    uint32_t mip_count, uint32_t layer, uint32_t layer_count, VkImageLayout new_layout) {
    auto barrier = [&](VkImageLayout old_layout, uint32_t m, uint32_t mc, uint32_t l, uint32_t lc) {
        VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
        b.srcStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        b.srcAccessMask = VK_ACCESS_2_MEMORY_WRITE_BIT;
        b.dstStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        b.dstAccessMask = VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT;
        b.oldLayout = old_layout;
        b.newLayout = new_layout;
        b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        b.image = t.image();
        b.subresourceRange = {t.aspect(), m, mc, l, lc};
        out.push_back(b);
    };
    // One barrier for the whole range when it is uniform (the common case), else one per
    // subresource that actually changes.
    const VkImageLayout first = t.layout(mip, layer);
    bool uniform = true;
    for (uint32_t m = mip; m < mip + mip_count; ++m)
        for (uint32_t l = layer; l < layer + layer_count; ++l) uniform = uniform && t.layout(m, l) == first;
    if (uniform) {
        if (first != new_layout) barrier(first, mip, mip_count, layer, layer_count);
    } else {
        for (uint32_t m = mip; m < mip + mip_count; ++m)
            for (uint32_t l = layer; l < layer + layer_count; ++l)
                if (t.layout(m, l) != new_layout) barrier(t.layout(m, l), m, 1, l, 1);
    }
    for (uint32_t m = mip; m < mip + mip_count; ++m)
        for (uint32_t l = layer; l < layer + layer_count; ++l) t.set_layout(m, l, new_layout);
}

void emit_barriers(VkCommandBuffer cmd, const std::vector<VkImageMemoryBarrier2>& images) {
    VkMemoryBarrier2 global{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    global.srcStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    global.srcAccessMask = VK_ACCESS_2_MEMORY_WRITE_BIT;
    global.dstStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    global.dstAccessMask = VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &global;
    dep.imageMemoryBarrierCount = uint32_t(images.size());
    dep.pImageMemoryBarriers = images.data();
    vkCmdPipelineBarrier2(cmd, &dep);
}

// ---- lifetime ----------------------------------------------------------------------------------

VulkanCommandList::VulkanCommandList(VulkanDevice& device) : device_(device), rec_(std::make_unique<Recording>()) {
    rec_->cmd = device.allocate_command_buffer();
    if (device.caps().timestamp_valid_bits > 0) {
        VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
        qi.queryCount = kMaxTimers * 2;
        VkResult r = vkCreateQueryPool(device.device(), &qi, nullptr, &rec_->queries);
        if (r != VK_SUCCESS) {
            device.discard_recording(std::move(rec_));
            check(r, "vkCreateQueryPool", "command list timers");
        }
        // Reset here because a reset is not allowed inside a render pass, where a timer may begin.
        vkCmdResetQueryPool(rec_->cmd, rec_->queries, 0, qi.queryCount);
    }
}

VulkanCommandList::~VulkanCommandList() {
    if (!rec_) return;  // submitted: the device owns the recording now
    // Never submitted, so the GPU never saw it: free at once.
    device_.discard_recording(std::move(rec_));
}

VkCommandBuffer VulkanCommandList::cmd() const { return rec_->cmd; }

void VulkanCommandList::require_recording(const char* what) const {
    if (!rec_) {
        fail(std::string("Vulkan: CommandList::") + what +
             " after the list was submitted; lists are one-shot, call Device::begin_commands() again");
    }
}

std::unique_ptr<Recording> VulkanCommandList::finish() {
    require_recording("submit");
    if (pass_ != Pass::None) fail("Vulkan: submit() while pass '" + pass_name_ + "' is open; end the pass first");
    if (timer_open_) fail("Vulkan: submit() with timer '" + rec_->timer_names.back() + "' open; call end_timer()");
    if (label_depth_ != 0) fail("Vulkan: submit() with " + std::to_string(label_depth_) + " debug label(s) open; call pop_label()");
    return std::move(rec_);
}

// ---- passes ------------------------------------------------------------------------------------

void VulkanCommandList::begin_render_pass(const rhi::RenderPassDesc& desc) {
    require_recording("begin_render_pass");
    const std::string who = "Vulkan: begin_render_pass('" + desc.name + "')";
    if (pass_ != Pass::None) fail(who + " while pass '" + pass_name_ + "' is still open; end it first");
    if (desc.colors.empty() && !desc.depth) fail(who + ": no colour or depth attachment");

    std::vector<const VulkanTexture*> colors;
    for (size_t i = 0; i < desc.colors.size(); ++i) {
        const auto& c = desc.colors[i];
        const std::string at = who + ": colour attachment " + std::to_string(i);
        if (!c.texture) fail(at + " has no texture");
        const auto& t = static_cast<const VulkanTexture&>(*c.texture);
        if (!(t.desc().usage & rhi::kTextureRenderTarget)) fail(at + " ('" + t.name() + "') lacks kTextureRenderTarget; add it to TextureDesc::usage");
        if (rhi::is_depth(t.desc().format)) fail(at + " ('" + t.name() + "') has a depth format; use RenderPassDesc::depth");
        if (c.mip >= t.desc().mips || c.layer >= t.desc().layers) fail(at + " ('" + t.name() + "'): mip/layer out of range");
        colors.push_back(&t);
    }
    const VulkanTexture* depth = nullptr;
    if (desc.depth) {
        const std::string at = who + ": depth attachment";
        if (!desc.depth->texture) fail(at + " has no texture");
        depth = static_cast<const VulkanTexture*>(desc.depth->texture);
        if (!(depth->desc().usage & rhi::kTextureRenderTarget)) fail(at + " ('" + depth->name() + "') lacks kTextureRenderTarget; add it to TextureDesc::usage");
        if (!rhi::is_depth(depth->desc().format)) fail(at + " ('" + depth->name() + "') is not a depth format");
        if (desc.depth->layer >= depth->desc().layers) fail(at + " ('" + depth->name() + "'): layer out of range");
    }
    const uint32_t w = colors.empty() ? depth->width() : colors[0]->width(desc.colors[0].mip);
    const uint32_t h = colors.empty() ? depth->height() : colors[0]->height(desc.colors[0].mip);
    for (size_t i = 0; i < colors.size(); ++i) {
        if (colors[i]->width(desc.colors[i].mip) < w || colors[i]->height(desc.colors[i].mip) < h)
            fail(who + ": colour attachment " + std::to_string(i) + " is smaller than the first attachment");
    }
    if (depth && (depth->width() < w || depth->height() < h)) fail(who + ": the depth attachment is smaller than the colour attachments");

    // Sampled first, attachments second, in separate barrier batches: barriers of one batch are
    // unordered, and a texture may be sampled at one mip while rendered at another.
    std::vector<VkImageMemoryBarrier2> barriers;
    for (const rhi::Texture* s : desc.sampled) {
        if (!s) fail(who + ": null texture in RenderPassDesc::sampled");
        const auto& t = static_cast<const VulkanTexture&>(*s);
        if (!(t.desc().usage & rhi::kTextureSampled)) fail(who + ": sampled texture '" + t.name() + "' lacks kTextureSampled");
        add_transition(barriers, t, 0, t.desc().mips, 0, t.desc().layers, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    }
    emit_barriers(cmd(), barriers);
    barriers.clear();
    for (size_t i = 0; i < colors.size(); ++i) {
        add_transition(barriers, *colors[i], desc.colors[i].mip, 1, desc.colors[i].layer, 1,
                       VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    }
    if (depth) add_transition(barriers, *depth, 0, 1, desc.depth->layer, 1, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL);
    if (!barriers.empty()) emit_barriers(cmd(), barriers);

    std::vector<VkRenderingAttachmentInfo> color_infos;
    for (size_t i = 0; i < colors.size(); ++i) {
        const auto& c = desc.colors[i];
        VkRenderingAttachmentInfo a{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
        a.imageView = colors[i]->attachment_view(c.mip, c.layer);
        a.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        a.loadOp = to_vk(c.load);
        a.storeOp = to_vk(c.store);
        if (colors[i]->desc().format == rhi::Format::R32UI) {
            for (int k = 0; k < 4; ++k) a.clearValue.color.uint32[k] = uint32_t(c.clear[k]);
        } else {
            for (int k = 0; k < 4; ++k) a.clearValue.color.float32[k] = c.clear[k];
        }
        color_infos.push_back(a);
    }
    VkRenderingAttachmentInfo depth_info{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    if (depth) {
        depth_info.imageView = depth->attachment_view(0, desc.depth->layer);
        depth_info.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
        depth_info.loadOp = to_vk(desc.depth->load);
        depth_info.storeOp = to_vk(desc.depth->store);
        depth_info.clearValue.depthStencil = {desc.depth->clear, 0};
    }
    VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
    ri.renderArea = {{0, 0}, {w, h}};
    ri.layerCount = 1;
    ri.colorAttachmentCount = uint32_t(color_infos.size());
    ri.pColorAttachments = color_infos.data();
    ri.pDepthAttachment = depth ? &depth_info : nullptr;
    vkCmdBeginRendering(cmd(), &ri);

    pass_ = Pass::Render;
    pass_name_ = desc.name;
    pipeline_ = nullptr;
    groups_ = {};
    dirty_groups_ = 0;
    index_bound_ = false;
    set_viewport(0, 0, float(w), float(h));
    set_scissor(0, 0, w, h);
}

void VulkanCommandList::end_render_pass() {
    require_recording("end_render_pass");
    if (pass_ != Pass::Render) fail("Vulkan: end_render_pass() without an open render pass");
    vkCmdEndRendering(cmd());
    pass_ = Pass::None;
}

void VulkanCommandList::begin_compute_pass(const rhi::ComputePassDesc& desc) {
    require_recording("begin_compute_pass");
    const std::string who = "Vulkan: begin_compute_pass('" + desc.name + "')";
    if (pass_ != Pass::None) fail(who + " while pass '" + pass_name_ + "' is still open; end it first");
    std::vector<VkImageMemoryBarrier2> barriers;
    for (const rhi::Texture* s : desc.sampled) {
        if (!s) fail(who + ": null texture in ComputePassDesc::sampled");
        const auto& t = static_cast<const VulkanTexture&>(*s);
        if (!(t.desc().usage & rhi::kTextureSampled)) fail(who + ": sampled texture '" + t.name() + "' lacks kTextureSampled");
        add_transition(barriers, t, 0, t.desc().mips, 0, t.desc().layers, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    }
    emit_barriers(cmd(), barriers);
    barriers.clear();
    for (const rhi::Texture* s : desc.storage) {
        if (!s) fail(who + ": null texture in ComputePassDesc::storage");
        const auto& t = static_cast<const VulkanTexture&>(*s);
        if (!(t.desc().usage & rhi::kTextureStorage)) fail(who + ": storage texture '" + t.name() + "' lacks kTextureStorage; add it to TextureDesc::usage");
        add_transition(barriers, t, 0, t.desc().mips, 0, t.desc().layers, VK_IMAGE_LAYOUT_GENERAL);
    }
    if (!barriers.empty()) emit_barriers(cmd(), barriers);
    pass_ = Pass::Compute;
    pass_name_ = desc.name;
    pipeline_ = nullptr;
    groups_ = {};
    dirty_groups_ = 0;
}

void VulkanCommandList::end_compute_pass() {
    require_recording("end_compute_pass");
    if (pass_ != Pass::Compute) fail("Vulkan: end_compute_pass() without an open compute pass");
    pass_ = Pass::None;
}

// ---- state -------------------------------------------------------------------------------------

void VulkanCommandList::set_viewport(float x, float y, float width, float height) {
    require_recording("set_viewport");
    if (pass_ != Pass::Render) fail("Vulkan: set_viewport() outside a render pass");
    // Positive height on purpose: the Y flip lives in the projection matrix (PLATFORM.md).
    VkViewport vp{x, y, width, height, 0.0f, 1.0f};
    vkCmdSetViewport(cmd(), 0, 1, &vp);
}

void VulkanCommandList::set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height) {
    require_recording("set_scissor");
    if (pass_ != Pass::Render) fail("Vulkan: set_scissor() outside a render pass");
    VkRect2D r{{x, y}, {width, height}};
    vkCmdSetScissor(cmd(), 0, 1, &r);
}

void VulkanCommandList::set_pipeline(const rhi::Pipeline& pipeline) {
    require_recording("set_pipeline");
    const auto& p = static_cast<const VulkanPipeline&>(pipeline);
    if (pass_ == Pass::None) fail("Vulkan: set_pipeline('" + p.name() + "') outside a pass; begin a pass first");
    if (p.is_compute() != (pass_ == Pass::Compute)) {
        fail("Vulkan: set_pipeline('" + p.name() + "'): a " + (p.is_compute() ? "compute" : "graphics") +
             " pipeline in " + (pass_ == Pass::Compute ? "compute" : "render") + " pass '" + pass_name_ + "'");
    }
    vkCmdBindPipeline(cmd(), p.bind_point(), p.handle());
    pipeline_ = &p;
    dirty_groups_ = (1u << rhi::kMaxBindGroups) - 1;  // rebind under the new pipeline layout
}

void VulkanCommandList::set_bind_group(uint32_t index, const rhi::BindGroup& group) {
    require_recording("set_bind_group");
    if (pass_ == Pass::None) fail("Vulkan: set_bind_group(" + std::to_string(index) + ", '" + group.name() + "') outside a pass");
    if (index >= rhi::kMaxBindGroups) fail("Vulkan: set_bind_group(" + std::to_string(index) + "): at most rhi::kMaxBindGroups groups");
    const auto& g = static_cast<const VulkanBindGroup&>(group);
    check_group_textures(index, g);
    groups_[index] = &g;
    dirty_groups_ |= 1u << index;
}

void VulkanCommandList::check_group_textures(uint32_t index, const VulkanBindGroup& group) {
    // Layouts do not change inside a pass, so checking once at bind time is enough.
    for (const auto& use : group.textures()) {
        const VulkanTexture& t = *use.texture;
        bool ok = true;
        VkImageLayout found = VK_IMAGE_LAYOUT_UNDEFINED;
        const VkImageLayout want = use.storage ? VK_IMAGE_LAYOUT_GENERAL : VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        const uint32_t m0 = use.storage ? use.mip : 0;
        const uint32_t m1 = use.storage ? use.mip + 1 : t.desc().mips;
        for (uint32_t m = m0; m < m1 && ok; ++m) {
            for (uint32_t l = 0; l < t.desc().layers && ok; ++l) {
                if (t.layout(m, l) != want) {
                    ok = false;
                    found = t.layout(m, l);
                }
            }
        }
        if (ok) continue;
        const char* fix = use.storage ? "add it to ComputePassDesc::storage"
                          : pass_ == Pass::Render ? "add it to RenderPassDesc::sampled"
                                                  : "add it to ComputePassDesc::sampled";
        device_.add_message(rhi::MessageSeverity::Error,
                            "Vulkan (RHI misuse): pass '" + pass_name_ + "': bind group '" + group.name() + "' (set " +
                                std::to_string(index) + ", binding " + std::to_string(use.binding) + ") " +
                                (use.storage ? "writes" : "samples") + " texture '" + t.name() +
                                "', which is in layout " + layout_name(found) + " here; " + fix);
    }
}

void VulkanCommandList::flush_bind_groups() {
    const auto& groups = pipeline_->layout().groups;
    for (uint32_t i = 0; i < groups.size(); ++i) {
        if (!(dirty_groups_ & (1u << i)) || !groups[i]) continue;
        const VulkanBindGroup* g = groups_[i];
        if (!g) {
            // Unbound sets are fine while no shader uses them; the validation layer reports a
            // set that a shader does use.
            continue;
        }
        if (!same_layout(g->layout(), *groups[i])) {
            fail("Vulkan: pass '" + pass_name_ + "': bind group '" + g->name() + "' at set " + std::to_string(i) +
                 " has layout '" + g->layout().name() + "' but pipeline '" + pipeline_->name() + "' expects '" +
                 groups[i]->name() + "'");
        }
        VkDescriptorSet set = g->handle();
        vkCmdBindDescriptorSets(cmd(), pipeline_->bind_point(), pipeline_->layout_handle(), i, 1, &set, 0, nullptr);
        dirty_groups_ &= ~(1u << i);
    }
}

void VulkanCommandList::push_constants(const void* data, uint32_t size, uint32_t offset) {
    require_recording("push_constants");
    if (!pipeline_) fail("Vulkan: push_constants() before set_pipeline() in pass '" + pass_name_ + "'");
    const uint32_t limit = pipeline_->layout().push_constant_size;
    if (offset + size > limit || size % 4 || offset % 4) {
        fail("Vulkan: push_constants(" + std::to_string(size) + " bytes at " + std::to_string(offset) +
             ") in pass '" + pass_name_ + "': pipeline '" + pipeline_->name() + "' declares push_constant_size " +
             std::to_string(limit) + " (offset and size must be multiples of 4); raise PipelineLayoutDesc::push_constant_size");
    }
    if (size) vkCmdPushConstants(cmd(), pipeline_->layout_handle(), pipeline_->push_stages(), offset, size, data);
}

void VulkanCommandList::set_vertex_buffer(uint32_t slot, const rhi::Buffer& buffer, uint64_t offset) {
    require_recording("set_vertex_buffer");
    if (pass_ != Pass::Render) fail("Vulkan: set_vertex_buffer() outside a render pass");
    const auto& b = static_cast<const VulkanBuffer&>(buffer);
    if (!(b.desc().usage & rhi::kBufferVertex)) fail("Vulkan: set_vertex_buffer('" + b.name() + "'): lacks kBufferVertex; add it to BufferDesc::usage");
    VkBuffer h = b.handle();
    vkCmdBindVertexBuffers(cmd(), slot, 1, &h, &offset);
}

void VulkanCommandList::set_index_buffer(const rhi::Buffer& buffer, rhi::IndexType type, uint64_t offset) {
    require_recording("set_index_buffer");
    if (pass_ != Pass::Render) fail("Vulkan: set_index_buffer() outside a render pass");
    const auto& b = static_cast<const VulkanBuffer&>(buffer);
    if (!(b.desc().usage & rhi::kBufferIndex)) fail("Vulkan: set_index_buffer('" + b.name() + "'): lacks kBufferIndex; add it to BufferDesc::usage");
    vkCmdBindIndexBuffer(cmd(), b.handle(), offset, type == rhi::IndexType::U16 ? VK_INDEX_TYPE_UINT16 : VK_INDEX_TYPE_UINT32);
    index_bound_ = true;
}

// ---- work --------------------------------------------------------------------------------------

void VulkanCommandList::draw(uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex,
                             uint32_t first_instance) {
    require_recording("draw");
    if (pass_ != Pass::Render) fail("Vulkan: draw() outside a render pass");
    if (!pipeline_) fail("Vulkan: draw() in pass '" + pass_name_ + "' without a pipeline; call set_pipeline() first");
    flush_bind_groups();
    vkCmdDraw(cmd(), vertex_count, instance_count, first_vertex, first_instance);
}

void VulkanCommandList::draw_indexed(uint32_t index_count, uint32_t instance_count, uint32_t first_index,
                                     int32_t vertex_offset, uint32_t first_instance) {
    require_recording("draw_indexed");
    if (pass_ != Pass::Render) fail("Vulkan: draw_indexed() outside a render pass");
    if (!pipeline_) fail("Vulkan: draw_indexed() in pass '" + pass_name_ + "' without a pipeline; call set_pipeline() first");
    if (!index_bound_) fail("Vulkan: draw_indexed() in pass '" + pass_name_ + "' without an index buffer; call set_index_buffer() first");
    flush_bind_groups();
    vkCmdDrawIndexed(cmd(), index_count, instance_count, first_index, vertex_offset, first_instance);
}

void VulkanCommandList::dispatch(uint32_t x, uint32_t y, uint32_t z) {
    require_recording("dispatch");
    if (pass_ != Pass::Compute) fail("Vulkan: dispatch() outside a compute pass");
    if (!pipeline_) fail("Vulkan: dispatch() in pass '" + pass_name_ + "' without a pipeline; call set_pipeline() first");
    flush_bind_groups();
    vkCmdDispatch(cmd(), x, y, z);
}

// ---- timers and labels -------------------------------------------------------------------------

void VulkanCommandList::begin_timer(const std::string& name) {
    require_recording("begin_timer");
    if (timer_open_) fail("Vulkan: begin_timer('" + name + "') while '" + rec_->timer_names.back() + "' is open; timers do not nest");
    if (rec_->timer_names.size() >= kMaxTimers) fail("Vulkan: begin_timer('" + name + "'): more than " + std::to_string(kMaxTimers) + " timers in one command list");
    const uint32_t q = uint32_t(rec_->timer_names.size()) * 2;
    rec_->timer_names.push_back(name);
    timer_open_ = true;
    if (rec_->queries) vkCmdWriteTimestamp2(cmd(), VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, rec_->queries, q);
}

void VulkanCommandList::end_timer() {
    require_recording("end_timer");
    if (!timer_open_) fail("Vulkan: end_timer() without begin_timer()");
    const uint32_t q = uint32_t(rec_->timer_names.size()) * 2 - 1;
    timer_open_ = false;
    // ALL_COMMANDS: the timestamp is written once everything recorded before it has finished.
    if (rec_->queries) vkCmdWriteTimestamp2(cmd(), VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, rec_->queries, q);
}

void VulkanCommandList::push_label(const std::string& name) {
    require_recording("push_label");
    ++label_depth_;
    if (!device_.cmd_begin_label) return;
    VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
    label.pLabelName = name.c_str();
    device_.cmd_begin_label(cmd(), &label);
}

void VulkanCommandList::pop_label() {
    require_recording("pop_label");
    if (label_depth_ == 0) fail("Vulkan: pop_label() without push_label()");
    --label_depth_;
    if (device_.cmd_end_label) device_.cmd_end_label(cmd());
}

}  // namespace hm::vk
