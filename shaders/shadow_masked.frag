#version 460
#extension GL_GOOGLE_include_directive : require
// Alpha-tested shadow caster: no colour output, depth comes from the rasterizer.
#include "bindings.glsl"

layout(location = 0) in vec2 v_uv;
layout(location = 1) flat in uint v_material;

void main() {
    GPUMaterialData m = materials[v_material];
    if (texture(base_color_tex, v_uv).a * m.base_color_factor.a < m.alpha_cutoff) discard;
}
