// The validation the whole suite relies on is really on: a deliberate synchronization hazard
// reaches take_messages() on Vulkan (Khronos layer with synchronization validation), and a
// deliberate GL error reaches it through KHR_debug on GL. Both go around the RHI (which never
// produces either) through the backends' internal headers. Messages are classified on purpose:
// a performance note reaches the test's output without failing it, a validation warning fails.
#include <catch2/catch.hpp>

#include <algorithm>

#include "gl_device_impl.h"
#include "harness.h"
#include "skip.h"
#include "hm/rhi_null/null_device.h"
#include "rhi_error.h"
#include "vk_internal.h"
#ifdef HM_HAVE_WEBGPU
#include "hm/rhi_webgpu/webgpu_device.h"
#include "webgpu_internal.h"
#endif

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
#ifdef HM_HAVE_WEBGPU
    } else if (cfg.backend == rhi::Backend::WebGPU) {
        // Dawn validates every call: a buffer that is both MapRead and Storage is refused, outside
        // any error scope, so it arrives through the uncaptured-error callback.
        auto& wd = dynamic_cast<webgpu::WebGpuDevice&>(*d);
        test::require_no_messages(*d, "before the WebGPU error");
        WGPUBufferDescriptor bd = WGPU_BUFFER_DESCRIPTOR_INIT;
        bd.size = 16;
        bd.usage = WGPUBufferUsage_MapRead | WGPUBufferUsage_Storage;
        if (WGPUBuffer b = webgpu::api().DeviceCreateBuffer(wd.device(), &bd)) webgpu::api().BufferRelease(b);
        wd.process_events();
        const auto msgs = d->take_messages();
        INFO(joined(msgs));
        REQUIRE(!msgs.empty());
        CHECK(any_contains(msgs, "MapRead"));
#endif
    } else {
        FAIL("no below-the-RHI validation is known for backend " << cfg.name << "; add its deliberate error here");
    }
    test::require_no_messages(*d, "after the deliberate error");
}

namespace {

// Sends one message through the backend's own debug path, as its driver would: the
// VK_EXT_debug_utils callback, the KHR_debug callback, the null backend's stand-in.
void fabricate(rhi::Device& d, rhi::MessageType type, const char* text) {
    const auto& cfg = test::backend_under_test();
    if (cfg.backend == rhi::Backend::Vulkan) {
        VkDebugUtilsMessengerCallbackDataEXT data{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CALLBACK_DATA_EXT};
        data.pMessage = text;
        const VkDebugUtilsMessageTypeFlagsEXT bits = type == rhi::MessageType::Performance ? VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT
                                                     : type == rhi::MessageType::Validation ? VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT
                                                                                            : VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT;
        vk::debug_callback(VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT, bits, &data, &dynamic_cast<vk::VulkanDevice&>(d));
    } else if (cfg.backend == rhi::Backend::GL) {
        const GLenum gl_type = type == rhi::MessageType::Performance  ? GL_DEBUG_TYPE_PERFORMANCE
                               : type == rhi::MessageType::Validation ? GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR
                                                                      : GL_DEBUG_TYPE_OTHER;
        // The NVIDIA driver's note about a storage buffer it moved to host memory came this way.
        gl::GlDevice::debug_callback(GL_DEBUG_SOURCE_API, gl_type, 131186, GL_DEBUG_SEVERITY_MEDIUM, -1, text,
                                     &dynamic_cast<gl::GlDevice&>(d));
    } else {
        null::inject_message(d, {rhi::MessageSeverity::Warning, text, type});
    }
}

}  // namespace

TEST_CASE("performance notes are reported without failing a test, validation warnings fail it", "[reliability][validation][contract]") {
    // Dawn reports errors only (uncaptured errors, device loss): it has no warning or performance
    // note to classify, and the backend no debug path to send one through.
    if (test::backend_under_test().backend == rhi::Backend::WebGPU)
        return test::skip("WebGPU: Dawn has no performance-note or warning messages (only errors)");
    auto d = test::make_device(test::backend_under_test());
    test::require_no_messages(*d, "a fresh device");

    fabricate(*d, rhi::MessageType::Performance, "fabricated: buffer object will use host memory");
    std::vector<rhi::Message> msgs = d->take_messages();
    REQUIRE(msgs.size() == 1);
    CHECK(msgs[0].type == rhi::MessageType::Performance);
    CHECK(msgs[0].severity == rhi::MessageSeverity::Warning);
    test::SortedMessages sorted = test::sort_messages(msgs);
    CHECK(sorted.failures.empty());
    CHECK(sorted.notes.size() == 1);
    // A test that asks for performance messages gets them as failures.
    CHECK(test::sort_messages(msgs, true).failures.size() == 1);
    // And through require_no_messages itself: reported, not failed.
    fabricate(*d, rhi::MessageType::Performance, "fabricated: second performance note");
    test::require_no_messages(*d, "after a performance note");

    for (const rhi::MessageType type : {rhi::MessageType::Validation, rhi::MessageType::Other}) {
        INFO(rhi::to_string(type));
        fabricate(*d, type, "fabricated: a warning that must fail");
        msgs = d->take_messages();
        REQUIRE(msgs.size() == 1);
        CHECK(msgs[0].type == type);
        sorted = test::sort_messages(msgs);
        CHECK(sorted.failures.size() == 1);
        CHECK(sorted.notes.empty());
    }
    test::require_no_messages(*d, "at the end");
}

namespace {
rhi::SubmissionId submit_timer(rhi::Device& d, const std::string& timer) {
    auto cmd = d.begin_commands();
    cmd->begin_timer(timer);
    cmd->end_timer();
    return d.submit(*cmd);
}
}  // namespace

// A GPU that never finishes, on the null device (null::hold_submissions): every wait has a bound.
TEST_CASE("a wait past its bound is an error naming the submission (null device held)", "[reliability][validation][contract]") {
    auto d = null::create_device({});
    const rhi::SubmissionId done = submit_timer(*d, "done");
    d->wait(done);
    null::hold_submissions(*d, true);
    const rhi::SubmissionId held = submit_timer(*d, "held");
    CHECK_FALSE(d->is_complete(held));
    REQUIRE_THROWS_MATCHES(d->wait(held, std::chrono::milliseconds(10)), rhi::Error,
                           test::IsRhiError(rhi::ErrorCode::Timeout, "rhi::wait(" + std::to_string(held) + "): submission " +
                                                                         std::to_string(held) + " did not complete within 10 ms"));
    REQUIRE_THROWS_MATCHES(d->timer_results(held), rhi::Error, test::IsRhiError(rhi::ErrorCode::Misuse, "has not completed yet"));
    null::hold_submissions(*d, false);
    d->wait(held);
    CHECK(d->timer_results(held).at(0).name == "held");
}
