// The Dawn C API the backend calls, resolved from the library at run time (dlopen): one list
// (HM_WGPU_FUNCTIONS) names every function, so "is each function we call in the library" is one
// loop (wgpu_api.cpp) and a test (tests/reliability/webgpu_library_test.cpp). Types and enums come
// from Dawn's webgpu.h (npm react-native-webgpu), a newer Dawn than the library: every struct
// the backend passes is checked against the library's behaviour by the conformance suite, and
// the four functions whose names differ between the two are declared here from the library.
#pragma once

#define WGPU_SKIP_DECLARATIONS
#include <webgpu/webgpu.h>

#include <string>
#include <vector>

namespace hm::webgpu {

// The library's immediate-data entry points (the header calls them ...SetImmediates).
using WgpuSetImmediateData = void (*)(void* encoder, uint32_t offset, void const* data, size_t size);

// An X-macro list, kept by hand (clang-format re-indents each line after the first).
// clang-format off
#define HM_WGPU_FUNCTIONS(X)                                                                                          \
    X(CreateInstance) X(InstanceRequestAdapter) X(InstanceProcessEvents) X(InstanceRelease) X(AdapterGetInfo)         \
    X(AdapterInfoFreeMembers) X(AdapterGetLimits) X(AdapterHasFeature) X(AdapterRequestDevice) X(AdapterRelease)      \
    X(DeviceCreateBuffer) X(DeviceCreateTexture) X(DeviceCreateSampler) X(DeviceCreateShaderModule)                   \
    X(DeviceCreateBindGroupLayout) X(DeviceCreateBindGroup) X(DeviceCreatePipelineLayout)                             \
    X(DeviceCreateRenderPipeline) X(DeviceCreateComputePipeline) X(DeviceCreateCommandEncoder)                        \
    X(DeviceCreateQuerySet) X(DeviceGetQueue) X(DeviceRelease) X(DevicePushErrorScope) X(DevicePopErrorScope)         \
    X(DeviceHasFeature) X(DeviceGetLimits) X(BufferMapAsync) X(BufferGetConstMappedRange) X(BufferUnmap)              \
    X(BufferRelease) X(TextureCreateView) X(TextureRelease) X(TextureViewRelease) X(SamplerRelease)                   \
    X(ShaderModuleRelease) X(BindGroupLayoutRelease) X(BindGroupRelease) X(PipelineLayoutRelease)                     \
    X(RenderPipelineRelease) X(ComputePipelineRelease) X(QuerySetRelease) X(QueueSubmit) X(QueueWriteBuffer)          \
    X(QueueWriteTexture) X(QueueOnSubmittedWorkDone) X(QueueRelease) X(CommandEncoderBeginRenderPass)                 \
    X(CommandEncoderBeginComputePass) X(CommandEncoderCopyTextureToBuffer) X(CommandEncoderCopyBufferToBuffer)        \
    X(CommandEncoderResolveQuerySet) X(CommandEncoderFinish) X(CommandEncoderRelease)                                 \
    X(CommandEncoderPushDebugGroup) X(CommandEncoderPopDebugGroup) X(CommandBufferRelease)                            \
    X(RenderPassEncoderSetPipeline) X(RenderPassEncoderSetBindGroup) X(RenderPassEncoderSetVertexBuffer)              \
    X(RenderPassEncoderSetIndexBuffer) X(RenderPassEncoderSetViewport) X(RenderPassEncoderSetScissorRect)             \
    X(RenderPassEncoderDraw) X(RenderPassEncoderDrawIndexed) X(RenderPassEncoderEnd) X(RenderPassEncoderRelease)      \
    X(RenderPassEncoderDrawIndirect) X(RenderPassEncoderDrawIndexedIndirect) X(ComputePassEncoderDispatchWorkgroupsIndirect) \
    X(RenderPassEncoderPushDebugGroup) X(RenderPassEncoderPopDebugGroup) X(ComputePassEncoderSetPipeline)             \
    X(ComputePassEncoderSetBindGroup) X(ComputePassEncoderDispatchWorkgroups) X(ComputePassEncoderEnd)                \
    X(ComputePassEncoderRelease) X(ComputePassEncoderPushDebugGroup) X(ComputePassEncoderPopDebugGroup)             \
    X(InstanceCreateSurface) X(SurfaceGetCapabilities) X(SurfaceCapabilitiesFreeMembers) X(SurfaceConfigure)         \
    X(SurfaceUnconfigure) X(SurfaceGetCurrentTexture) X(SurfacePresent) X(SurfaceRelease)                             \
    X(CommandEncoderCopyTextureToTexture)
// clang-format on

struct Api {
#define HM_WGPU_MEMBER(name) WGPUProc##name name = nullptr;
    HM_WGPU_FUNCTIONS(HM_WGPU_MEMBER)
#undef HM_WGPU_MEMBER
    std::vector<std::string> missing;  // names of functions the library lacks
    std::string path;
};

// The process's one copy of the table (the library stays loaded). Throws rhi::Error
// "WebGPU backend unavailable: ..." when the library cannot be opened or lacks a function.
const Api& api();
// The table without the throw on missing functions (the library test lists them).
const Api& load_api();

inline WGPUStringView view(const std::string& s) { return {s.data(), s.size()}; }
inline std::string str(WGPUStringView s) {
    if (!s.data) return {};
    return s.length == WGPU_STRLEN ? std::string(s.data) : std::string(s.data, s.length);
}

}  // namespace hm::webgpu
