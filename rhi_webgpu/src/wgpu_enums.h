// Enum values of the library, where they differ from the header's (webgpu.h is a newer Dawn:
// it inserted formats such as R16Unorm into WGPUTextureFormat and CoreFeaturesAndLimits at the
// head of WGPUFeatureName). Read from the library's own messages, which name each value
// ("TextureFormat::RGBA8Unorm"); tests/reliability/webgpu_library_test.cpp checks every one.
#pragma once

#include "wgpu_api.h"

namespace hm::webgpu::lib {

// An X-macro list, kept by hand (clang-format re-indents each line after the first).
// clang-format off
#define HM_LIB_FORMATS(X)                                                                                    \
    X(R8Unorm, 0x01) X(R16Float, 0x07) X(RG8Unorm, 0x08) X(R32Float, 0x0C) X(R32Uint, 0x0D) X(RG16Float, 0x11)  \
    X(RGBA8Unorm, 0x12) X(RGBA8UnormSrgb, 0x13) X(BGRA8Unorm, 0x17) X(BGRA8UnormSrgb, 0x18)                    \
    X(RGB10A2Unorm, 0x1A) X(RG11B10Ufloat, 0x1B) X(RG32Float, 0x1D) X(RGBA16Float, 0x22)                        \
    X(RGBA32Float, 0x23) X(Depth32Float, 0x2A) X(BC5RGUnorm, 0x34)
#define HM_LIB_FORMAT_CONST(name, value) inline constexpr WGPUTextureFormat name = WGPUTextureFormat(value);
HM_LIB_FORMATS(HM_LIB_FORMAT_CONST)
#undef HM_LIB_FORMAT_CONST

#define HM_LIB_FEATURES(X)                                                                                   \
    X(DepthClipControl, 0x01) X(TimestampQuery, 0x03) X(TextureCompressionBC, 0x04)                            \
    X(RG11B10UfloatRenderable, 0x0B) X(Float32Filterable, 0x0D) X(Float32Blendable, 0x0E)
#define HM_LIB_FEATURE_CONST(name, value) inline constexpr WGPUFeatureName name = WGPUFeatureName(value);
HM_LIB_FEATURES(HM_LIB_FEATURE_CONST)
#undef HM_LIB_FEATURE_CONST
// clang-format on

}  // namespace hm::webgpu::lib
