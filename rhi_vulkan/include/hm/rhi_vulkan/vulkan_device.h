// The Vulkan 1.3 backend (dynamic rendering, synchronization2).
#pragma once
#include <memory>

#include "hm/rhi/device.h"

namespace hm::vk {

// Throws rhi::Error when no Vulkan 1.3 device can be created (message suggests --backend gl).
std::unique_ptr<rhi::Device> create_device(const rhi::DeviceDesc& desc);

}  // namespace hm::vk
