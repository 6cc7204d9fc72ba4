// The validation the whole suite relies on is really on: a deliberate synchronization hazard
// reaches take_messages() on Vulkan (Khronos layer with synchronization validation), and a
// deliberate GL error reaches it through KHR_debug on GL. Both go around the RHI (which never
// produces either) through the backends' internal headers.
#include <catch2/catch.hpp>

#include <algorithm>

#include "gl_device_impl.h"
#include "harness.h"
#include "vk_internal.h"

using namespace hm;

namespace {

bool any_contains(const std::vector<rhi::Message>& msgs, const std::string& text) {
    return std::any_of(msgs.begin(), msgs.end(), [&](const rhi::Message& m) { return m.text.find(text) != std::string::npos; });
}

std::string joined(const std::vector<rhi::Message>& msgs) {
    std::string s;
    for (const auto& m : msgs) s += m.text.substr(0, 300) + "\n";
    return s;
}

}  // namespace

TEST_CASE("a deliberate misuse below the RHI is reported by the validation the tests rely on", "[reliability][validation]") {
    const auto& cfg = test::backend_under_test();
    auto d = test::make_device(cfg);
    if (cfg.backend == rhi::Backend::Vulkan) {
        auto& vd = dynamic_cast<vk::VulkanDevice&>(*d);
        auto buf = d->create_buffer({.size = 256, .usage = rhi::kBufferStorage, .name = "hazard target"});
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
        test::require_no_messages(*d, "fills with a barrier");
        // Without it: a write-after-write hazard only synchronization validation can see.
        vd.immediate([&](VkCommandBuffer cb) {
            vkCmdFillBuffer(cb, vb, 0, 256, 1);
            vkCmdFillBuffer(cb, vb, 0, 256, 2);
        });
        const auto msgs = d->take_messages();
        INFO(joined(msgs));
        CHECK(any_contains(msgs, "SYNC-HAZARD-WRITE-AFTER-WRITE"));
    } else if (cfg.backend == rhi::Backend::GL) {
        auto& gd = dynamic_cast<gl::GlDevice&>(*d);
        test::require_no_messages(*d, "before the GL error");
        gd.gl().Enable(0x7FFF);  // not a capability: GL_INVALID_ENUM
        const auto msgs = d->take_messages();
        INFO(joined(msgs));
        REQUIRE(!msgs.empty());
        CHECK((any_contains(msgs, "INVALID_ENUM") || any_contains(msgs, "invalid enum") || any_contains(msgs, "GL_INVALID")));
    } else {
        FAIL("no below-the-RHI validation is known for backend " << cfg.name << "; add its deliberate error here");
    }
    test::require_no_messages(*d, "after the deliberate error");
}
