#version 460
#extension GL_GOOGLE_include_directive : require
// Numerics harness (tests/numerics): the real functions of shaders/common/tonemap.glsl.
// Per case, input: (hdr.rgb, exposure); output (3 vec4):
//   0: hm_sanitize(hdr)
//   1: hm_tonemap(hdr, exposure, 0) (ACES, Narkowicz)
//   2: hm_tonemap(hdr, exposure, 1) (ACES, Hill)
#include "tonemap.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };
layout(push_constant, std140) uniform Push { uvec4 count; } pc;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count.x) return;
    vec4 c = inputs[i];
    outputs[3u * i] = vec4(hm_sanitize(c.rgb), 0.0);
    outputs[3u * i + 1u] = vec4(hm_tonemap(c.rgb, c.w, 0u), 0.0);
    outputs[3u * i + 2u] = vec4(hm_tonemap(c.rgb, c.w, 1u), 0.0);
}
