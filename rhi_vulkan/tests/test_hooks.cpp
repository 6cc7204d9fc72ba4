// The Vulkan backend's hooks for the shared reliability tests (tests/support/backend_hooks.h):
// a deliberate synchronization hazard that only the Khronos layer's synchronization validation
// can see, and a message sent through the VK_EXT_debug_utils callback.
#include <catch2/catch.hpp>

#include "backend_hooks.h"
#include "harness.h"
#include "vk_internal.h"

using namespace hm;

namespace {

void provoke_error_below_rhi(rhi::Device& d) {
    auto& vd = dynamic_cast<vk::VulkanDevice&>(d);
    auto buf = d.create_buffer({.size = 256, .usage = rhi::kBufferStorage, .name = "hazard target"});
    const VkBuffer vb = dynamic_cast<vk::VulkanBuffer&>(*buf).handle();
    // With a barrier between the two writes: clean.
    vd.immediate([&](VkCommandBuffer cb) {
        vkCmdFillBuffer(cb, vb, 0, 256, 1);
        VkMemoryBarrier2 mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
        mb.srcStageMask = mb.dstStageMask = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;
        mb.srcAccessMask = mb.dstAccessMask = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
        dep.memoryBarrierCount = 1;
        dep.pMemoryBarriers = &mb;
        vkCmdPipelineBarrier2(cb, &dep);
        vkCmdFillBuffer(cb, vb, 0, 256, 2);
    });
    test::require_no_messages(d, "fills with a barrier");
    // Without it: a write-after-write hazard only synchronization validation can see.
    vd.immediate([&](VkCommandBuffer cb) {
        vkCmdFillBuffer(cb, vb, 0, 256, 1);
        vkCmdFillBuffer(cb, vb, 0, 256, 2);
    });
    const auto msgs = d.take_messages();
    INFO(test::joined_messages(msgs));
    CHECK(test::any_message_contains(msgs, "SYNC-HAZARD-WRITE-AFTER-WRITE"));
}

void fabricate_message(rhi::Device& d, rhi::MessageType type, const char* text) {
    VkDebugUtilsMessengerCallbackDataEXT data{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CALLBACK_DATA_EXT};
    data.pMessage = text;
    const VkDebugUtilsMessageTypeFlagsEXT bits = type == rhi::MessageType::Performance  ? VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT
                                                 : type == rhi::MessageType::Validation ? VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT
                                                                                        : VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT;
    vk::debug_callback(VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT, bits, &data, &dynamic_cast<vk::VulkanDevice&>(d));
}

const test::BackendHooks kHooks{.provoke_error_below_rhi = provoke_error_below_rhi, .fabricate_message = fabricate_message};
const bool registered = test::register_backend_hooks(rhi::Backend::Vulkan, kHooks);

}  // namespace
