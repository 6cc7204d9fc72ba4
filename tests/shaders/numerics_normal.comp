#version 460
#extension GL_GOOGLE_include_directive : require
// Numerics harness (tests/numerics): the real functions of shaders/common/normal.glsl and
// parity.glsl. Per case, input: (texel.rgb, normal scale), (geometric normal, unnormalised),
// (tangent xyz, handedness w); output (4 vec4):
//   0: hm_decode_normal_rgb(texel.rgb, scale)
//   1: hm_decode_normal_bc5(texel.rg, scale)
//   2: hm_normalize(normal)
//   3: hm_perturb_normal(hm_normalize(normal), tangent, output 0), as the forward pass calls it
#include "normal.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };
layout(push_constant, std140) uniform Push { uvec4 count; } pc;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count.x) return;
    vec4 texel = inputs[3u * i];
    vec3 normal = inputs[3u * i + 1u].xyz;
    vec4 tangent = inputs[3u * i + 2u];
    vec3 ts = hm_decode_normal_rgb(texel.rgb, texel.w);
    vec3 N = hm_normalize(normal);
    outputs[4u * i] = vec4(ts, 0.0);
    outputs[4u * i + 1u] = vec4(hm_decode_normal_bc5(texel.rg, texel.w), 0.0);
    outputs[4u * i + 2u] = vec4(N, 0.0);
    outputs[4u * i + 3u] = vec4(hm_perturb_normal(N, tangent, ts), 0.0);
}
