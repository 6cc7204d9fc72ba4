// The WebGPU backend: Google's Dawn (the npm package bun-webgpu-linux-x64's libwebgpu_wrapper.so),
// loaded at run time with dlopen, on whichever adapter Dawn offers (Vulkan: SwiftShader, NVIDIA;
// Dawn's Null backend for the contract's non-image cases). docs/porting.md, "Porting to WebGPU".
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "hm/rhi/device.h"

namespace hm::webgpu {

// Throws rhi::Error "WebGPU backend unavailable: ..." when the library is missing, lacks a
// function the backend calls, or offers no adapter matching DeviceDesc::adapter.
std::unique_ptr<rhi::Device> create_device(const rhi::DeviceDesc& desc);

// The library the backend loads: $HM_WEBGPU_LIBRARY, else the path found at configure time.
std::string library_path();
// Loads the library and resolves every wgpu* function the backend calls; returns the names of
// those missing (empty: all present). Throws rhi::Error when the library cannot be opened.
std::vector<std::string> missing_functions();

}  // namespace hm::webgpu
