#version 460
#extension GL_GOOGLE_include_directive : require
// Alpha-tested shadow caster: no colour output, depth comes from the rasterizer.
#include "bindings.glsl"

layout(location = 0) in vec2 v_uv;
layout(location = 1) flat in uint v_material;
layout(location = 2) in vec2 v_uv1;

void main() {
    GPUMaterialData m = materials[v_material];
    vec2 uv = hm_material_uv(v_material, TEX_BASE_COLOR, v_uv, v_uv1);
    if (texture(base_color_tex, uv).a * m.base_color_factor.a < m.alpha_cutoff) discard;
}
