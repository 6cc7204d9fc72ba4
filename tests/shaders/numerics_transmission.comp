#version 460
#extension GL_GOOGLE_include_directive : require
// Numerics harness (tests/numerics): the KHR_materials_transmission, _volume and _dispersion
// functions of shaders/common/material_ext.glsl over an input grid. Per case 5 vec4 in:
//   (N, alpha), (V, ior), (L, dispersion), (NdotV, NdotL, NdotH, HdotV), (HdotL, roughness, size, d)
//   and the attenuation (rgb colour, distance) in a sixth
// output (3 vec4):
//   0: hm_transmission_half(N, V, L), hm_transmission_btdf(dots, alpha)
//   1: hm_volume_attenuation(colour, distance, d), hm_transmission_lod(size, roughness, ior)
//   2: hm_dispersion_iors(ior, dispersion), hm_transmission_vis(dots, alpha)
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
#include "material_ext.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };
layout(push_constant, std140) uniform Push { uvec4 count; } pc;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count.x) return;
    vec4 n = inputs[6u * i], v = inputs[6u * i + 1u], l = inputs[6u * i + 2u];
    vec4 d = inputs[6u * i + 3u], e = inputs[6u * i + 4u], att = inputs[6u * i + 5u];
    float a = n.w;
    outputs[3u * i] = vec4(hm_transmission_half(n.xyz, v.xyz, l.xyz), hm_transmission_btdf(d.x, d.y, d.z, d.w, e.x, a));
    outputs[3u * i + 1u] = vec4(hm_volume_attenuation(att.rgb, att.a, e.w), hm_transmission_lod(e.z, e.y, v.w));
    outputs[3u * i + 2u] = vec4(hm_dispersion_iors(v.w, l.w), hm_transmission_vis(d.x, d.y, d.w, e.x, a));
}
