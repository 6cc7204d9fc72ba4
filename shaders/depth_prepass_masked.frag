#version 460
#extension GL_GOOGLE_include_directive : require
// Alpha-masked prepass: discards below the material's cutoff (its own pipeline, after opaque).
#include "bindings.glsl"
#include "prepass_output.glsl"

layout(location = 5) in vec4 v_color;  // the alpha is forward.frag's: texture x factor x COLOR_0

void main() {
    HmUvInputs uvs = hm_uv_inputs(v_uv, v_uv1);  // before any storage read or discard
    GPUMaterialData m = materials[v_material];
    if (hm_sample(base_color_tex, hm_material_uv(v_material, TEX_BASE_COLOR, uvs)).a * m.base_color_factor.a * v_color.a < m.alpha_cutoff) discard;
    hm_write_prepass(m, uvs);
}
