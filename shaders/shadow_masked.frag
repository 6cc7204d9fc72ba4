#version 460
#extension GL_GOOGLE_include_directive : require
// Alpha-tested shadow caster: no colour output, depth comes from the rasterizer.
#include "bindings.glsl"

layout(location = 0) in vec2 v_uv;
layout(location = 1) flat in uint v_material;
layout(location = 2) in vec2 v_uv1;
layout(location = 5) in vec4 v_color;  // the alpha is forward.frag's: texture x factor x COLOR_0

void main() {
    HmUvInputs uvs = hm_uv_inputs(v_uv, v_uv1);  // before any storage read or discard
    GPUMaterialData m = materials[v_material];
    if (hm_sample(base_color_tex, hm_material_uv(v_material, TEX_BASE_COLOR, uvs)).a * m.base_color_factor.a * v_color.a < m.alpha_cutoff) discard;
}
