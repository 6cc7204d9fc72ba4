// Names and sizes of the RHI's enums, used in every message the RHI and its backends print,
// and the known driver defects every backend applies to its DeviceInfo.
#include "hm/rhi/types.h"

#include <algorithm>
#include <cmath>

namespace hm::rhi {

const char* to_string(Backend b) {
    switch (b) {
#define HM_BACKEND(Enum, name, ns, build, programs) \
    case Backend::Enum:                             \
        return #name;
#include "hm/rhi/backends.def"
#undef HM_BACKEND
    }
    return "?";
}

const char* to_string(GlContext c) {
    switch (c) {
        case GlContext::Osmesa: return "osmesa";
        case GlContext::Egl: return "egl";
        case GlContext::External: return "external";
    }
    return "?";
}

const char* to_string(Format f) {
    switch (f) {
        case Format::Undefined: return "Undefined";
        case Format::RGBA8: return "RGBA8";
        case Format::RGBA8_SRGB: return "RGBA8_SRGB";
        case Format::BGRA8: return "BGRA8";
        case Format::BGRA8_SRGB: return "BGRA8_SRGB";
        case Format::RGBA16F: return "RGBA16F";
        case Format::RGBA32F: return "RGBA32F";
        case Format::R11G11B10F: return "R11G11B10F";
        case Format::RGB10A2: return "RGB10A2";
        case Format::R8: return "R8";
        case Format::RG8: return "RG8";
        case Format::RG16F: return "RG16F";
        case Format::R16F: return "R16F";
        case Format::R32F: return "R32F";
        case Format::RG32F: return "RG32F";
        case Format::R32UI: return "R32UI";
        case Format::BC5: return "BC5";
        case Format::D32F: return "D32F";
    }
    return "?";
}

bool is_depth(Format f) { return f == Format::D32F; }
bool is_compressed(Format f) { return f == Format::BC5; }
bool is_srgb(Format f) { return f == Format::RGBA8_SRGB || f == Format::BGRA8_SRGB; }

uint32_t texel_size(Format f) {
    switch (f) {
        case Format::R8: return 1;
        case Format::RG8:
        case Format::R16F: return 2;
        case Format::RGBA8:
        case Format::RGBA8_SRGB:
        case Format::BGRA8:
        case Format::BGRA8_SRGB:
        case Format::R11G11B10F:
        case Format::RGB10A2:
        case Format::RG16F:
        case Format::R32F:
        case Format::R32UI:
        case Format::D32F: return 4;
        case Format::RGBA16F:
        case Format::RG32F: return 8;
        case Format::RGBA32F: return 16;
        case Format::BC5: return 16;  // per 4x4 block
        case Format::Undefined: return 0;
    }
    return 0;
}

uint64_t image_bytes(Format f, uint32_t width, uint32_t height) {
    if (is_compressed(f)) return uint64_t((width + 3) / 4) * ((height + 3) / 4) * texel_size(f);
    return uint64_t(width) * height * texel_size(f);
}

float half_to_float(uint16_t h) {
    const uint32_t sign = (h >> 15) & 1, exp = (h >> 10) & 0x1f, mant = h & 0x3ff;
    float v;
    if (exp == 0)
        v = std::ldexp(float(mant), -24);
    else if (exp == 31)
        v = mant ? NAN : INFINITY;
    else
        v = std::ldexp(float(mant | 0x400), int(exp) - 25);
    return sign ? -v : v;
}

const char* to_string(TextureType t) {
    switch (t) {
        case TextureType::Tex2D: return "2D";
        case TextureType::Tex2DArray: return "2D array";
        case TextureType::Cube: return "cube";
    }
    return "?";
}

const char* to_string(Topology t) {
    switch (t) {
        case Topology::TriangleList: return "TriangleList";
        case Topology::TriangleStrip: return "TriangleStrip";
        case Topology::LineList: return "LineList";
        case Topology::LineStrip: return "LineStrip";
        case Topology::PointList: return "PointList";
    }
    return "?";
}

const char* to_string(CompareOp op) {
    switch (op) {
        case CompareOp::Never: return "NEVER";
        case CompareOp::Less: return "LESS";
        case CompareOp::Equal: return "EQUAL";
        case CompareOp::LessOrEqual: return "LESS_OR_EQUAL";
        case CompareOp::Greater: return "GREATER";
        case CompareOp::NotEqual: return "NOT_EQUAL";
        case CompareOp::GreaterOrEqual: return "GREATER_OR_EQUAL";
        case CompareOp::Always: return "ALWAYS";
    }
    return "?";
}

const char* to_string(ShaderStage s) {
    switch (s) {
        case kStageVertex: return "vertex";
        case kStageFragment: return "fragment";
        case kStageCompute: return "compute";
        default: return "several stages";
    }
}

const char* to_string(BindingType t) {
    switch (t) {
        case BindingType::UniformBuffer: return "uniform buffer";
        case BindingType::StorageBuffer: return "storage buffer";
        case BindingType::SampledTexture: return "sampled texture";
        case BindingType::StorageTexture: return "storage texture";
    }
    return "?";
}

const char* to_string(TimerSource s) {
    switch (s) {
        case TimerSource::GpuTimestamp: return "gpu timestamps";
        case TimerSource::WallClockFinish: return "wall clock around glFinish (llvmpipe timer queries under-report)";
        case TimerSource::NotMeasured: return "not measured (null backend)";
        case TimerSource::PassBoundary: return "GPU timestamps at pass boundaries (WebGPU: a point inside a pass counts at its end)";
    }
    return "?";
}

uint32_t vertex_format_size(VertexFormat f) {
    switch (f) {
        case VertexFormat::Float: return 4;
        case VertexFormat::Float2: return 8;
        case VertexFormat::Float3: return 12;
        case VertexFormat::Float4: return 16;
        case VertexFormat::UByte4Norm: return 4;
        case VertexFormat::UShort2Norm: return 4;
        case VertexFormat::Uint: return 4;
    }
    return 0;
}

std::string sample_counts_string(uint32_t mask) {
    std::string s;
    for (uint32_t n = 1; n <= 64; n *= 2)
        if (mask & n) s += (s.empty() ? "" : ", ") + std::to_string(n);
    return s.empty() ? "none" : s;
}

void apply_known_driver_defects(DeviceInfo& info, const DeviceDesc& desc) {
    info.max_anisotropy = std::max(1.0f, std::min(info.max_anisotropy, desc.max_anisotropy));
    // Mesa 22.3's gallivm (lavapipe and llvmpipe) filters anisotropically so badly that a
    // minified checker is noise: against a 4x4-supersampled reference the demo torus's error
    // (linear RMSE) is 0.134 with 8x anisotropy and 0.022 without (SwiftShader: 0.021 / 0.023).
    // Measured on Mesa 22.3.6 only; later versions are left alone until measured.
    const bool gallivm = info.device_name.find("llvmpipe") != std::string::npos;
    if (gallivm && info.driver.find("Mesa 22.") != std::string::npos && info.max_anisotropy > 1.0f) {
        info.max_anisotropy = 1.0f;
        info.driver_notes.push_back(
            "anisotropic filtering off: Mesa 22.x llvmpipe/lavapipe filters anisotropically worse than "
            "trilinear (docs/testing.md)");
    }
}

const char* to_string(MessageType t) {
    switch (t) {
        case MessageType::Validation: return "validation";
        case MessageType::Performance: return "performance";
        case MessageType::Other: return "other";
    }
    return "?";
}

}  // namespace hm::rhi
