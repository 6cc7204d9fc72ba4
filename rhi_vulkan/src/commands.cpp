// Command recording: passes with automatic layout transitions, state binding, draws, timers.
//
// Layouts follow the RHI's one state tracker (rhi::Texture::state/transition), kept on each texture
// as commands are *recorded*, so command lists must be submitted in the order they were recorded
// (the usual one-list-per-frame pattern does this).
#include <algorithm>

#include "vk_internal.h"

namespace hm::vk {
namespace {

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

}  // namespace

VkImageLayout vk_layout(const VulkanTexture& t, rhi::TextureAccess a) {
    switch (a) {
        case rhi::TextureAccess::Undefined: return VK_IMAGE_LAYOUT_UNDEFINED;
        case rhi::TextureAccess::Sampled: return VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        case rhi::TextureAccess::Attachment:
            return (t.aspect() & VK_IMAGE_ASPECT_DEPTH_BIT) ? VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL
                                                            : VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        case rhi::TextureAccess::Storage: return VK_IMAGE_LAYOUT_GENERAL;
        case rhi::TextureAccess::CopySrc: return VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        case rhi::TextureAccess::CopyDst: return VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        case rhi::TextureAccess::Present: return VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    }
    return VK_IMAGE_LAYOUT_UNDEFINED;
}

// The layer above's tracker (rhi::Texture::transition) says what changes; this turns each change
// into an image barrier.
void add_transition(std::vector<VkImageMemoryBarrier2>& out, const VulkanTexture& t, uint32_t mip, uint32_t mip_count, uint32_t layer,
                    uint32_t layer_count, rhi::TextureAccess to) {
    t.transition(mip, mip_count, layer, layer_count, to, [&](rhi::TextureAccess from, uint32_t m, uint32_t mc, uint32_t l, uint32_t lc) {
        VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
        b.srcStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        b.srcAccessMask = VK_ACCESS_2_MEMORY_WRITE_BIT;
        b.dstStageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
        b.dstAccessMask = VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT;
        b.oldLayout = vk_layout(t, from);
        b.newLayout = vk_layout(t, to);
        b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        b.image = t.image();
        b.subresourceRange = {t.aspect(), m, mc, l, lc};
        out.push_back(b);
    });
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

VulkanCommandList::VulkanCommandList(VulkanDevice& device)
    : rhi::CommandList(device), device_(device), rec_(device.begin_recording()), cmd_(rec_->cmd), fn_(device.command_fns()) {
    // Reset here because a reset is not allowed inside a render pass, where a timer may begin.
    if (rec_->queries) vkCmdResetQueryPool(rec_->cmd, rec_->queries, 0, rhi::kMaxTimersPerList * 2);
}

VulkanCommandList::~VulkanCommandList() {
    if (!rec_) return;  // submitted: the device owns the recording now
    // Never submitted, so the GPU never saw it: free at once.
    device_.discard_recording(std::move(rec_));
}

std::unique_ptr<Recording> VulkanCommandList::finish() { return std::move(rec_); }

// ---- passes ------------------------------------------------------------------------------------

void VulkanCommandList::do_begin_render_pass(const rhi::RenderPassDesc& desc) {
    std::vector<const VulkanTexture*> colors;
    for (const auto& c : desc.colors) colors.push_back(static_cast<const VulkanTexture*>(c.texture));
    const auto* depth = desc.depth ? static_cast<const VulkanTexture*>(desc.depth->texture) : nullptr;
    const uint32_t w = colors.empty() ? depth->width() : colors[0]->width(desc.colors[0].mip);
    const uint32_t h = colors.empty() ? depth->height() : colors[0]->height(desc.colors[0].mip);

    // Sampled first, attachments second, in separate barrier batches: barriers of one batch are
    // unordered, and a texture may be sampled at one mip while rendered at another.
    std::vector<VkImageMemoryBarrier2> barriers;
    for (const rhi::Texture* s : desc.sampled) {
        const auto& t = static_cast<const VulkanTexture&>(*s);
        add_transition(barriers, t, 0, t.desc().mips, 0, t.desc().layers, rhi::TextureAccess::Sampled);
    }
    emit_barriers(cmd(), barriers);
    barriers.clear();
    for (size_t i = 0; i < colors.size(); ++i) {
        add_transition(barriers, *colors[i], desc.colors[i].mip, 1, desc.colors[i].layer, 1, rhi::TextureAccess::Attachment);
    }
    if (depth) add_transition(barriers, *depth, 0, 1, desc.depth->layer, 1, rhi::TextureAccess::Attachment);
    // Resolve targets are written at the end of rendering, in the attachment layouts.
    for (const auto& c : desc.colors)
        if (c.resolve) add_transition(barriers, static_cast<const VulkanTexture&>(*c.resolve), 0, 1, 0, 1, rhi::TextureAccess::Attachment);
    if (depth && desc.depth->resolve)
        add_transition(barriers, static_cast<const VulkanTexture&>(*desc.depth->resolve), 0, 1, 0, 1, rhi::TextureAccess::Attachment);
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
        if (c.resolve) {
            a.resolveMode = VK_RESOLVE_MODE_AVERAGE_BIT;
            a.resolveImageView = static_cast<const VulkanTexture*>(c.resolve)->attachment_view(0, 0);
            a.resolveImageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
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
        if (desc.depth->resolve) {
            depth_info.resolveMode = VK_RESOLVE_MODE_SAMPLE_ZERO_BIT;
            depth_info.resolveImageView = static_cast<const VulkanTexture*>(desc.depth->resolve)->attachment_view(0, 0);
            depth_info.resolveImageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
        }
    }
    VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
    ri.renderArea = {{0, 0}, {w, h}};
    ri.layerCount = 1;
    ri.colorAttachmentCount = uint32_t(color_infos.size());
    ri.pColorAttachments = color_infos.data();
    ri.pDepthAttachment = depth ? &depth_info : nullptr;
    vkCmdBeginRendering(cmd(), &ri);

    pipeline_ = nullptr;
    groups_ = {};
    dirty_groups_ = 0;
    do_set_viewport(0, 0, float(w), float(h));
    do_set_scissor(0, 0, w, h);
}

void VulkanCommandList::do_end_render_pass() { vkCmdEndRendering(cmd()); }

void VulkanCommandList::do_begin_compute_pass(const rhi::ComputePassDesc& desc) {
    std::vector<VkImageMemoryBarrier2> barriers;
    for (const rhi::Texture* s : desc.sampled) {
        const auto& t = static_cast<const VulkanTexture&>(*s);
        add_transition(barriers, t, 0, t.desc().mips, 0, t.desc().layers, rhi::TextureAccess::Sampled);
    }
    emit_barriers(cmd(), barriers);
    barriers.clear();
    for (const rhi::Texture* s : desc.storage) {
        const auto& t = static_cast<const VulkanTexture&>(*s);
        add_transition(barriers, t, 0, t.desc().mips, 0, t.desc().layers, rhi::TextureAccess::Storage);
    }
    if (!barriers.empty()) emit_barriers(cmd(), barriers);
    pipeline_ = nullptr;
    groups_ = {};
    dirty_groups_ = 0;
}

void VulkanCommandList::do_end_compute_pass() {}

// ---- state -------------------------------------------------------------------------------------

void VulkanCommandList::do_set_viewport(float x, float y, float width, float height) {
    // Positive height on purpose: the Y flip lives in the projection matrix (PLATFORM.md).
    VkViewport vp{x, y, width, height, 0.0f, 1.0f};
    vkCmdSetViewport(cmd(), 0, 1, &vp);
}

void VulkanCommandList::do_set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height) {
    VkRect2D r{{x, y}, {width, height}};
    vkCmdSetScissor(cmd(), 0, 1, &r);
}

void VulkanCommandList::do_set_pipeline(const rhi::Pipeline& pipeline) {
    const auto& p = static_cast<const VulkanPipeline&>(pipeline);
    fn_.bind_pipeline(cmd(), p.bind_point(), p.handle());
    // Sets stay bound across a pipeline change for as long as the two layouts are compatible
    // (Vulkan's rule: the same set layouts up to that set, the same push-constant range); from
    // the first set that differs on, rebind under the new layout.
    uint32_t keep = 0;
    if (pipeline_ && pipeline_->bind_point() == p.bind_point() && pipeline_->layout().push_constant_size == p.layout().push_constant_size &&
        pipeline_->push_stages() == p.push_stages()) {
        const auto& a = pipeline_->layout().groups;
        const auto& b = p.layout().groups;
        while (keep < a.size() && keep < b.size() && a[keep] == b[keep]) ++keep;
    }
    pipeline_ = &p;
    dirty_groups_ |= ((1u << rhi::kMaxBindGroups) - 1) & ~((1u << keep) - 1);
}

void VulkanCommandList::do_set_bind_group(uint32_t index, const rhi::BindGroup& group) {
    groups_[index] = &static_cast<const VulkanBindGroup&>(group);
    dirty_groups_ |= 1u << index;
}

void VulkanCommandList::flush_bind_groups() {
    if (!dirty_groups_) return;
    const auto& groups = pipeline_->layout().groups;
    for (uint32_t i = 0; i < groups.size(); ++i) {
        if (!(dirty_groups_ & (1u << i)) || !groups[i]) continue;
        VkDescriptorSet set = groups_[i]->handle();
        fn_.bind_descriptor_sets(cmd(), pipeline_->bind_point(), pipeline_->layout_handle(), i, 1, &set, 0, nullptr);
        dirty_groups_ &= ~(1u << i);
    }
}

void VulkanCommandList::do_push_constants(const void* data, uint32_t size, uint32_t offset) {
    fn_.push_constants(cmd(), pipeline_->layout_handle(), pipeline_->push_stages(), offset, size, data);
}

void VulkanCommandList::do_set_vertex_buffer(uint32_t slot, const rhi::Buffer& buffer, uint64_t offset) {
    VkBuffer h = static_cast<const VulkanBuffer&>(buffer).handle();
    fn_.bind_vertex_buffers(cmd(), slot, 1, &h, &offset);
}

void VulkanCommandList::do_set_index_buffer(const rhi::Buffer& buffer, rhi::IndexType type, uint64_t offset) {
    fn_.bind_index_buffer(cmd(), static_cast<const VulkanBuffer&>(buffer).handle(), offset,
                          type == rhi::IndexType::U16 ? VK_INDEX_TYPE_UINT16 : VK_INDEX_TYPE_UINT32);
}

// ---- work --------------------------------------------------------------------------------------

void VulkanCommandList::do_draw(uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex, uint32_t first_instance) {
    flush_bind_groups();
    fn_.draw(cmd(), vertex_count, instance_count, first_vertex, first_instance);
}

void VulkanCommandList::do_draw_indexed(uint32_t index_count, uint32_t instance_count, uint32_t first_index, int32_t vertex_offset,
                                        uint32_t first_instance) {
    flush_bind_groups();
    fn_.draw_indexed(cmd(), index_count, instance_count, first_index, vertex_offset, first_instance);
}

void VulkanCommandList::do_dispatch(uint32_t x, uint32_t y, uint32_t z) {
    flush_bind_groups();
    fn_.dispatch(cmd(), x, y, z);
}

void VulkanCommandList::do_draw_indirect(const rhi::Buffer& args, uint64_t offset, uint32_t draw_count, uint32_t stride) {
    flush_bind_groups();
    VkBuffer h = static_cast<const VulkanBuffer&>(args).handle();
    if (fn_.multi_draw_indirect) return fn_.draw_indirect(cmd(), h, offset, draw_count, stride);
    for (uint32_t i = 0; i < draw_count; ++i) fn_.draw_indirect(cmd(), h, offset + uint64_t(i) * stride, 1, stride);
}

void VulkanCommandList::do_draw_indexed_indirect(const rhi::Buffer& args, uint64_t offset, uint32_t draw_count, uint32_t stride) {
    flush_bind_groups();
    VkBuffer h = static_cast<const VulkanBuffer&>(args).handle();
    if (fn_.multi_draw_indirect) return fn_.draw_indexed_indirect(cmd(), h, offset, draw_count, stride);
    for (uint32_t i = 0; i < draw_count; ++i) fn_.draw_indexed_indirect(cmd(), h, offset + uint64_t(i) * stride, 1, stride);
}

void VulkanCommandList::do_draw_indexed_indirect_count(const rhi::Buffer& args, uint64_t offset, const rhi::Buffer& count,
                                                       uint64_t count_offset, uint32_t max_draws, uint32_t stride) {
    flush_bind_groups();
    fn_.draw_indexed_indirect_count(cmd(), static_cast<const VulkanBuffer&>(args).handle(), offset,
                                    static_cast<const VulkanBuffer&>(count).handle(), count_offset, max_draws, stride);
}

void VulkanCommandList::do_dispatch_indirect(const rhi::Buffer& args, uint64_t offset) {
    flush_bind_groups();
    fn_.dispatch_indirect(cmd(), static_cast<const VulkanBuffer&>(args).handle(), offset);
}

// ---- timers and labels -------------------------------------------------------------------------

void VulkanCommandList::do_begin_timer(const std::string& name) {
    const uint32_t q = uint32_t(rec_->timer_names.size()) * 2;
    rec_->timer_names.push_back(name);
    if (rec_->queries) vkCmdWriteTimestamp2(cmd(), VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, rec_->queries, q);
}

void VulkanCommandList::do_end_timer() {
    const uint32_t q = uint32_t(rec_->timer_names.size()) * 2 - 1;
    // ALL_COMMANDS: the timestamp is written once everything recorded before it has finished.
    if (rec_->queries) vkCmdWriteTimestamp2(cmd(), VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, rec_->queries, q);
}

void VulkanCommandList::do_push_label(const std::string& name) {
    if (!device_.cmd_begin_label) return;
    VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
    label.pLabelName = name.c_str();
    device_.cmd_begin_label(cmd(), &label);
}

void VulkanCommandList::do_pop_label() {
    if (device_.cmd_end_label) device_.cmd_end_label(cmd());
}

}  // namespace hm::vk

namespace hm::vk {

void VulkanCommandList::do_read_texture(const rhi::Texture& texture, uint32_t mip, uint32_t layer) {
    const auto& t = static_cast<const VulkanTexture&>(texture);
    const uint64_t bytes = rhi::image_bytes(t.desc().format, t.width(mip), t.height(mip));
    rec_->readbacks.push_back(
        std::make_unique<RawBuffer>(device_, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, rhi::Memory::Readback, t.name() + " (readback)"));
    const rhi::TextureAccess before = t.state(mip, layer);
    std::vector<VkImageMemoryBarrier2> barriers;
    add_transition(barriers, t, mip, 1, layer, 1, rhi::TextureAccess::CopySrc);
    emit_barriers(cmd(), barriers);
    VkBufferImageCopy region{};
    region.imageSubresource = {t.aspect(), mip, layer, 1};
    region.imageExtent = {t.width(mip), t.height(mip), 1};
    vkCmdCopyImageToBuffer(cmd(), t.image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, rec_->readbacks.back()->handle(), 1, &region);
    // Back to where it was, so the layouts later commands assume stay true; the copy's write
    // reaches the host through the fence (a host-visible, coherent readback buffer).
    barriers.clear();
    if (before != rhi::TextureAccess::Undefined) add_transition(barriers, t, mip, 1, layer, 1, before);
    emit_barriers(cmd(), barriers);
}

}  // namespace hm::vk
