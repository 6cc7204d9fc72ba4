// The public seam of hm/rhi_webgpu/raw.h over the backend's device and library.
#include "hm/rhi_webgpu/raw.h"

#include <dlfcn.h>

#include "webgpu_internal.h"

namespace hm::webgpu {

namespace {
WebGpuDevice& backend(rhi::Device& device, const char* what) {
    auto* d = dynamic_cast<WebGpuDevice*>(&device);
    if (!d)
        throw rhi::Error(std::string("hm::webgpu::") + what + ": the device is " + device.info().device_name +
                         ", not a WebGPU device (create it with Backend::WebGPU)");
    return *d;
}
}  // namespace

RawDevice raw_device(rhi::Device& device) {
    WebGpuDevice& d = backend(device, "raw_device");
    return {d.device(), d.queue(), d.has_timestamps()};
}

WGPUProc get_proc_address(const char* name) {
    // The library api() keeps loaded: RTLD_NOLOAD finds that copy, never a second one.
    static void* const lib = dlopen(api().path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NOLOAD);
    return lib ? reinterpret_cast<WGPUProc>(dlsym(lib, name)) : nullptr;
}

void wait_for(rhi::Device& device, const bool& done, const char* what) { backend(device, "wait_for").wait_for(done, what); }
void push_error_scope(rhi::Device& device) { backend(device, "push_error_scope").push_scope(); }
void pop_error_scope(rhi::Device& device, const std::string& what) { backend(device, "pop_error_scope").pop_scope(what); }
WGPUTextureFormat texture_format(rhi::Format format) { return to_wgpu(format); }

}  // namespace hm::webgpu
