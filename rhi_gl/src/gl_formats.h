// RHI enums -> GL enums. One table per concept so a porter sees every mapping in one place.
#pragma once

#include "gl_api.h"
#include "hm/rhi/types.h"

namespace hm::gl {

struct GlFormat {
    GLenum internal = 0;  // glTextureStorage*
    GLenum format = 0;    // pixel transfer (upload / readback); 0 for compressed
    GLenum type = 0;
    bool compressed = false;
    bool integer = false;  // cleared with glClearNamedFramebufferuiv
};

GlFormat gl_format(rhi::Format f);
// The format glBindImageTexture needs for a storage binding declared with `f`.
GLenum gl_image_format(rhi::Format f);
GLenum gl_compare(rhi::CompareOp op);
GLenum gl_blend_factor(rhi::BlendFactor f);
GLenum gl_blend_op(rhi::BlendOp op);
GLenum gl_wrap(rhi::Wrap w);
GLenum gl_min_filter(rhi::Filter min, rhi::Filter mip);
GLenum gl_topology(rhi::Topology t);
GLenum gl_texture_target(rhi::TextureType t);

struct GlVertexFormat {
    GLint components = 0;
    GLenum type = 0;
    bool normalized = false;
    bool integer = false;  // glVertexArrayAttribIFormat
};
GlVertexFormat gl_vertex_format(rhi::VertexFormat f);

}  // namespace hm::gl
