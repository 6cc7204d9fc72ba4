#version 460
#extension GL_GOOGLE_include_directive : require
// Numerics harness (tests/numerics): evaluates the real BRDF functions of shaders/common/brdf.glsl
// over an input grid. Per case, input: (NdotV, NdotL, NdotH, VdotH), (perceptual roughness, f0.rgb);
// output (4 vec4):
//   0: hm_alpha(r), D_GGX(NdotH, a), V_SmithGGXCorrelated(NdotV, NdotL, a) unclamped,
//      V_SmithGGXCorrelated(max(NdotV, HM_MIN_NDOTV), NdotL, a) as the forward pass calls it
//   1: F_Schlick(f0, VdotH), Fd_Lambert()
//   2: hm_specular_brdf with NdotV clamped as in forward.frag, w: its red channel unclamped
//   3: D_GGX(NdotH, a) * V * NdotL (the radiance factor per lux), 0, 0, 0
#include "brdf.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };
layout(push_constant, std140) uniform Push { uvec4 count; } pc;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count.x) return;
    vec4 d = inputs[2u * i];
    vec4 m = inputs[2u * i + 1u];
    float NdotV = d.x, NdotL = d.y, NdotH = d.z, VdotH = d.w;
    float a = hm_alpha(m.x);
    float NdotVc = max(NdotV, HM_MIN_NDOTV);
    float D = D_GGX(NdotH, a);
    float Vc = V_SmithGGXCorrelated(NdotVc, NdotL, a);
    outputs[4u * i] = vec4(a, D, V_SmithGGXCorrelated(NdotV, NdotL, a), Vc);
    outputs[4u * i + 1u] = vec4(F_Schlick(m.yzw, VdotH), Fd_Lambert());
    vec3 spec = hm_specular_brdf(NdotVc, NdotL, NdotH, VdotH, a, m.yzw);
    outputs[4u * i + 2u] = vec4(spec, hm_specular_brdf(NdotV, NdotL, NdotH, VdotH, a, m.yzw).r);
    precise float radiance = D * Vc * NdotL;
    outputs[4u * i + 3u] = vec4(radiance, 0.0, 0.0, 0.0);
}
