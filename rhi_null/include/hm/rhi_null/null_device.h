// The null backend: every Device and CommandList method of the contract, with no GPU behind it.
// Uploads are kept in host memory and read back as written; whatever a draw or dispatch would
// have written reads as zeros; timers report 0 ms as TimerSource::NotMeasured.
#pragma once
#include <memory>

#include "hm/rhi/device.h"

namespace hm::null {

std::unique_ptr<rhi::Device> create_device(const rhi::DeviceDesc& desc);

}  // namespace hm::null
