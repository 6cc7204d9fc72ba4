// The WebGPU backend's hooks for the shared reliability tests (tests/support/backend_hooks.h): a
// deliberate error Dawn's validation reports through the uncaptured-error callback. Dawn has no
// warning or performance note to fabricate.
#include <catch2/catch.hpp>

#include "backend_hooks.h"
#include "harness.h"
#include "hm/rhi_webgpu/webgpu_device.h"
#include "webgpu_internal.h"

using namespace hm;

namespace {

void provoke_error_below_rhi(rhi::Device& d) {
    // Dawn validates every call: a buffer that is both MapRead and Storage is refused, outside
    // any error scope, so it arrives through the uncaptured-error callback.
    auto& wd = dynamic_cast<webgpu::WebGpuDevice&>(d);
    test::require_no_messages(d, "before the WebGPU error");
    WGPUBufferDescriptor bd = WGPU_BUFFER_DESCRIPTOR_INIT;
    bd.size = 16;
    bd.usage = WGPUBufferUsage_MapRead | WGPUBufferUsage_Storage;
    if (WGPUBuffer b = webgpu::api().DeviceCreateBuffer(wd.device(), &bd)) webgpu::api().BufferRelease(b);
    wd.process_events();
    const auto msgs = d.take_messages();
    INFO(test::joined_messages(msgs));
    REQUIRE(!msgs.empty());
    CHECK(test::any_message_contains(msgs, "MapRead"));
}

const test::BackendHooks kHooks{.provoke_error_below_rhi = provoke_error_below_rhi,
                                .no_fabricate_reason = "WebGPU: Dawn has no performance-note or warning messages (only errors)"};
const bool registered = test::register_backend_hooks(rhi::Backend::WebGPU, kHooks);

}  // namespace
