#version 460
#extension GL_GOOGLE_include_directive : require
// Alpha-masked prepass: discards below the material's cutoff (its own pipeline, after opaque).
#include "bindings.glsl"
#include "prepass_output.glsl"

void main() {
    GPUMaterialData m = materials[v_material];
    vec2 uv = hm_material_uv(v_material, TEX_BASE_COLOR, v_uv, v_uv1);
    if (texture(base_color_tex, uv).a * m.base_color_factor.a < m.alpha_cutoff) discard;
    hm_write_prepass(m);
}
