#version 460
#extension GL_GOOGLE_include_directive : require
// Numerics harness (tests/numerics): the real functions of shaders/common/shadow.glsl.
// Per case, input (8 vec4): (view depth, cascade count, normal offset, pcf layer),
// cascade splits, world position, normal, light view-projection (4 columns); output (2 vec4):
//   0: hm_select_cascade, hm_pcf(coord, layer, 1, 1/4) against a map cleared to 0.5
//   1: hm_shadow_coord(light_vp, world, N, offset)
layout(set = 0, binding = 2) uniform sampler2DArrayShadow shadow_map;  // what shadow.glsl samples
#include "shadow.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };
layout(push_constant, std140) uniform Push { uvec4 count; } pc;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count.x) return;
    uint b = 8u * i;
    vec4 p = inputs[b];
    mat4 vp = mat4(inputs[b + 4u], inputs[b + 5u], inputs[b + 6u], inputs[b + 7u]);
    uint cascade = hm_select_cascade(p.x, inputs[b + 1u], uint(p.y));
    vec3 coord = hm_shadow_coord(vp, inputs[b + 2u].xyz, inputs[b + 3u].xyz, p.z);
    outputs[2u * i] = vec4(float(cascade), hm_pcf(coord, p.w, 1, 0.25), 0.0, 0.0);
    outputs[2u * i + 1u] = vec4(coord, 0.0);
}
