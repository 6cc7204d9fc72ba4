// The OpenGL 4.5 core backend. Context from OSMesa, EGL (surfaceless / device) or an external
// window, chosen at run time (libOSMesa is loaded with dlopen, so it need not exist).
#pragma once
#include <memory>

#include "hm/rhi/device.h"

namespace hm::gl {

// Throws rhi::Error when the requested context provider cannot start (message suggests the
// other providers and --backend vulkan).
std::unique_ptr<rhi::Device> create_device(const rhi::DeviceDesc& desc);

}  // namespace hm::gl
