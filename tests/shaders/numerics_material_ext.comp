#version 460
#extension GL_GOOGLE_include_directive : require
// Numerics harness (tests/numerics): the KHR_materials_* functions of
// shaders/common/material_ext.glsl over an input grid. Input: the sheen albedo table (64 vec4),
// then per case 3 vec4:
//   (NdotV, NdotL, NdotH, VdotH), (ior, specularFactor, sheenRoughness, clearcoatRoughness),
//   (specularColorFactor.rgb, clearcoatFactor)
// output (4 vec4):
//   0: hm_ior_f0(ior), hm_dielectric_f0(ior, specularColor, specular)
//   1: hm_fresnel_f90(dielectric f0, specular, VdotH), hm_clearcoat_weight(clearcoat, NdotV)
//   2: D_Charlie(NdotH, alpha_g), V_Charlie(NdotV, NdotL, alpha_g), hm_sheen_brdf, hm_clearcoat_brdf
//   3: hm_sheen_albedo(NdotV, r), hm_sheen_scaling(specularColor as sheen colour, NdotV, NdotL, r), alpha_g, 0
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
// The sheen albedo table rides ahead of the cases (64 vec4), as in the renderer's buffer.
#define HM_SHEEN_ALBEDO(k) inputs[(k) >> 2][(k) & 3]
#include "material_ext.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };
layout(push_constant, std140) uniform Push { uvec4 count; } pc;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count.x) return;
    vec4 d = inputs[64u + 3u * i];
    vec4 p = inputs[64u + 3u * i + 1u];
    vec4 c = inputs[64u + 3u * i + 2u];
    float NdotV = d.x, NdotL = d.y, NdotH = d.z, VdotH = d.w;
    vec3 f0 = hm_dielectric_f0(p.x, c.rgb, p.y);
    outputs[4u * i] = vec4(hm_ior_f0(p.x), f0);
    outputs[4u * i + 1u] = vec4(hm_fresnel_f90(f0, p.y, VdotH), hm_clearcoat_weight(c.w, NdotV));
    float ag = hm_sheen_alpha(p.z);
    outputs[4u * i + 2u] = vec4(D_Charlie(NdotH, ag), V_Charlie(NdotV, NdotL, ag), hm_sheen_brdf(NdotV, NdotL, NdotH, p.z),
                                hm_clearcoat_brdf(NdotV, NdotL, NdotH, p.w));
    outputs[4u * i + 3u] = vec4(hm_sheen_albedo(NdotV, p.z), hm_sheen_scaling(c.rgb, NdotV, NdotL, p.z), ag, 0.0);
}
