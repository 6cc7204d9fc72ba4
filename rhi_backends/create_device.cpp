// rhi::create_device: dispatches to the backend a DeviceDesc names.
#include "hm/rhi/device.h"
#include "hm/rhi_gl/gl_device.h"
#include "hm/rhi_null/null_device.h"
#include "hm/rhi_vulkan/vulkan_device.h"
#if HM_HAVE_WEBGPU
#include "hm/rhi_webgpu/webgpu_device.h"
#endif

namespace hm::rhi {

std::unique_ptr<Device> create_device(const DeviceDesc& desc) {
    switch (desc.backend) {
        case Backend::Vulkan: return vk::create_device(desc);
        case Backend::GL: return gl::create_device(desc);
        case Backend::Null: return null::create_device(desc);
        case Backend::WebGPU:
#if HM_HAVE_WEBGPU
            return webgpu::create_device(desc);
#else
            throw Error("WebGPU backend unavailable: this build has none (configured with -DHM_TURN_OFF=webgpu, or Dawn was missing)");
#endif
    }
    throw Error("rhi::create_device: unknown backend");
}

}  // namespace hm::rhi
