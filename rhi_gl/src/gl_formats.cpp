#include "gl_formats.h"

namespace hm::gl {

GlFormat gl_format(rhi::Format f) {
    using F = rhi::Format;
    switch (f) {
        case F::RGBA8: return {GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE};
        case F::RGBA8_SRGB: return {GL_SRGB8_ALPHA8, GL_RGBA, GL_UNSIGNED_BYTE};
        // GL has no BGRA storage; the channel order only matters for transfers, which keep the
        // bytes in BGRA order like a Vulkan B8G8R8A8 image.
        case F::BGRA8: return {GL_RGBA8, GL_BGRA, GL_UNSIGNED_BYTE};
        case F::BGRA8_SRGB: return {GL_SRGB8_ALPHA8, GL_BGRA, GL_UNSIGNED_BYTE};
        case F::RGBA16F: return {GL_RGBA16F, GL_RGBA, GL_HALF_FLOAT};
        case F::RGBA32F: return {GL_RGBA32F, GL_RGBA, GL_FLOAT};
        // Same bit layout as VK_FORMAT_B10G11R11_UFLOAT_PACK32 (R in the low bits).
        case F::R11G11B10F: return {GL_R11F_G11F_B10F, GL_RGB, GL_UNSIGNED_INT_10F_11F_11F_REV};
        // Same bit layout as VK_FORMAT_A2B10G10R10_UNORM_PACK32.
        case F::RGB10A2: return {GL_RGB10_A2, GL_RGBA, GL_UNSIGNED_INT_2_10_10_10_REV};
        case F::R8: return {GL_R8, GL_RED, GL_UNSIGNED_BYTE};
        case F::RG8: return {GL_RG8, GL_RG, GL_UNSIGNED_BYTE};
        case F::RG16F: return {GL_RG16F, GL_RG, GL_HALF_FLOAT};
        case F::R16F: return {GL_R16F, GL_RED, GL_HALF_FLOAT};
        case F::R32F: return {GL_R32F, GL_RED, GL_FLOAT};
        case F::RG32F: return {GL_RG32F, GL_RG, GL_FLOAT};
        case F::R32UI: return {GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, false, true};
        // BC5 is bit-identical to RGTC2 (core since GL 3.0).
        case F::BC5: return {GL_COMPRESSED_RG_RGTC2, 0, 0, true};
        case F::D32F: return {GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT};
        case F::Undefined: break;
    }
    throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: texture format Undefined has no GL equivalent");
}

GLenum gl_image_format(rhi::Format f) {
    using F = rhi::Format;
    switch (f) {
        case F::RGBA8:
        case F::RGBA8_SRGB:
        case F::BGRA8:
        case F::BGRA8_SRGB: return GL_RGBA8;
        case F::BC5:
        case F::D32F:
        case F::Undefined: break;
        default: return gl_format(f).internal;
    }
    throw rhi::Error(rhi::ErrorCode::Driver, std::string("GL backend: format ") + rhi::to_string(f) + " cannot be a storage image");
}

GLenum gl_compare(rhi::CompareOp op) {
    using C = rhi::CompareOp;
    switch (op) {
        case C::Never: return GL_NEVER;
        case C::Less: return GL_LESS;
        case C::Equal: return GL_EQUAL;
        case C::LessOrEqual: return GL_LEQUAL;
        case C::Greater: return GL_GREATER;
        case C::NotEqual: return GL_NOTEQUAL;
        case C::GreaterOrEqual: return GL_GEQUAL;
        case C::Always: return GL_ALWAYS;
    }
    return GL_ALWAYS;
}

GLenum gl_blend_factor(rhi::BlendFactor f) {
    using B = rhi::BlendFactor;
    switch (f) {
        case B::Zero: return GL_ZERO;
        case B::One: return GL_ONE;
        case B::SrcColor: return GL_SRC_COLOR;
        case B::OneMinusSrcColor: return GL_ONE_MINUS_SRC_COLOR;
        case B::SrcAlpha: return GL_SRC_ALPHA;
        case B::OneMinusSrcAlpha: return GL_ONE_MINUS_SRC_ALPHA;
        case B::DstColor: return GL_DST_COLOR;
        case B::OneMinusDstColor: return GL_ONE_MINUS_DST_COLOR;
        case B::DstAlpha: return GL_DST_ALPHA;
        case B::OneMinusDstAlpha: return GL_ONE_MINUS_DST_ALPHA;
    }
    return GL_ONE;
}

GLenum gl_blend_op(rhi::BlendOp op) {
    using B = rhi::BlendOp;
    switch (op) {
        case B::Add: return GL_FUNC_ADD;
        case B::Subtract: return GL_FUNC_SUBTRACT;
        case B::ReverseSubtract: return GL_FUNC_REVERSE_SUBTRACT;
        case B::Min: return GL_MIN;
        case B::Max: return GL_MAX;
    }
    return GL_FUNC_ADD;
}

GLenum gl_wrap(rhi::Wrap w) {
    using W = rhi::Wrap;
    switch (w) {
        case W::Repeat: return GL_REPEAT;
        case W::MirroredRepeat: return GL_MIRRORED_REPEAT;
        case W::ClampToEdge: return GL_CLAMP_TO_EDGE;
        case W::ClampToBorder: return GL_CLAMP_TO_BORDER;
    }
    return GL_REPEAT;
}

GLenum gl_min_filter(rhi::Filter min, rhi::Filter mip) {
    const bool lin = min == rhi::Filter::Linear;
    const bool mip_lin = mip == rhi::Filter::Linear;
    if (lin) return mip_lin ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR_MIPMAP_NEAREST;
    return mip_lin ? GL_NEAREST_MIPMAP_LINEAR : GL_NEAREST_MIPMAP_NEAREST;
}

GLenum gl_topology(rhi::Topology t) {
    using T = rhi::Topology;
    switch (t) {
        case T::TriangleList: return GL_TRIANGLES;
        case T::TriangleStrip: return GL_TRIANGLE_STRIP;
        case T::LineList: return GL_LINES;
        case T::LineStrip: return GL_LINE_STRIP;
        case T::PointList: return GL_POINTS;
    }
    return GL_TRIANGLES;
}

GLenum gl_texture_target(rhi::TextureType t) {
    switch (t) {
        case rhi::TextureType::Tex2D: return GL_TEXTURE_2D;
        case rhi::TextureType::Tex2DArray: return GL_TEXTURE_2D_ARRAY;
        case rhi::TextureType::Cube: return GL_TEXTURE_CUBE_MAP;
    }
    return GL_TEXTURE_2D;
}

GlVertexFormat gl_vertex_format(rhi::VertexFormat f) {
    using V = rhi::VertexFormat;
    switch (f) {
        case V::Float: return {1, GL_FLOAT};
        case V::Float2: return {2, GL_FLOAT};
        case V::Float3: return {3, GL_FLOAT};
        case V::Float4: return {4, GL_FLOAT};
        case V::UByte4Norm: return {4, GL_UNSIGNED_BYTE, true};
        case V::UShort2Norm: return {2, GL_UNSIGNED_SHORT, true};
        case V::Uint: return {1, GL_UNSIGNED_INT, false, true};
    }
    return {3, GL_FLOAT};
}

}  // namespace hm::gl
