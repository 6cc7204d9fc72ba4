// The null backend: every Device and CommandList method of the contract, with no GPU behind it.
// Uploads are kept in host memory and read back as written; whatever a draw or dispatch would
// have written reads as zeros; timers report 0 ms as TimerSource::NotMeasured.
#pragma once
#include <memory>

#include "hm/rhi/device.h"

namespace hm::null {

std::unique_ptr<rhi::Device> create_device(const rhi::DeviceDesc& desc);
// The null backend's stand-in for a driver's debug callback: `device` (made by create_device
// above) returns `message` from its next take_messages(). Tests use it to reach the message
// path on the null device as they do through KHR_debug and VK_EXT_debug_utils on the others.
void inject_message(rhi::Device& device, rhi::Message message);
// A GPU that stops (tests of the submission rules): while held, submissions made stay pending,
// is_complete answers false and wait gives up at once as if its bound had passed. Releasing
// completes them all.
void hold_submissions(rhi::Device& device, bool hold);

}  // namespace hm::null
