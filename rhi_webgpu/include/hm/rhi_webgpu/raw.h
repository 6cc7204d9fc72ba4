// The WebGPU backend's device as a public seam: a program that makes its own wgpu calls
// (bench/raw_webgpu.cpp, the raw baseline of the RHI's cost on WebGPU) takes Dawn's device, its
// queue and the library's entry points from the backend, without reaching into rhi_webgpu/src
// (as bench/raw_gl.cpp takes its context from hm/rhi_gl/context.h). Types come from Dawn's
// webgpu.h: a target that includes this adds HM_WEBGPU_INCLUDE_DIR (the root CMakeLists).
#pragma once

#ifndef WGPU_SKIP_DECLARATIONS
#define WGPU_SKIP_DECLARATIONS  // entry points come from get_proc_address, never from linking
#endif
#include <webgpu/webgpu.h>

#include <string>

#include "hm/rhi/device.h"

namespace hm::webgpu {

struct RawDevice {
    WGPUDevice device = nullptr;
    WGPUQueue queue = nullptr;
    bool timestamps = false;  // the device was made with timestamp queries (Dawn's TimestampQuery feature)
};

// Dawn's handles of a device create_device made (they live as long as it). Throws rhi::Error
// when `device` is not a WebGPU device.
RawDevice raw_device(rhi::Device& device);
// An entry point of the library the backend loaded ("wgpuDeviceCreateBuffer"), or null when the
// library lacks it. Throws rhi::Error "WebGPU backend unavailable: ..." when it cannot be loaded.
WGPUProc get_proc_address(const char* name);
// Processes Dawn's events until `done` is set by a callback (bounded: throws rhi::Error naming
// `what` after rhi::kDefaultWaitTimeout).
void wait_for(rhi::Device& device, const bool& done, const char* what);
// A validation error scope around raw calls: pop_error_scope throws rhi::Error
// "WebGPU: <what>: <Dawn's message>" when a call inside it failed.
void push_error_scope(rhi::Device& device);
void pop_error_scope(rhi::Device& device, const std::string& what);
// The library's value of a format (webgpu.h is a newer Dawn, whose texture formats are numbered
// differently: rhi_webgpu/src/wgpu_enums.h).
WGPUTextureFormat texture_format(rhi::Format format);

}  // namespace hm::webgpu
