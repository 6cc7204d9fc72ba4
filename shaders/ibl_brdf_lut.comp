#version 460
#extension GL_GOOGLE_include_directive : require
// Split-sum BRDF LUT: x = NdotV, y = perceptual roughness (texel centres), RG = (A, B).
#include "ibl.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rg16f) uniform writeonly image2D lut;
layout(push_constant, std140) uniform Push { uvec4 size_samples; } pc;  // x: size, y: samples

void main() {
    uvec2 p = gl_GlobalInvocationID.xy;
    uint n = pc.size_samples.x;
    if (p.x >= n || p.y >= n) return;
    // Texels edge to edge (hm_dfg_lut_uv): the first and last rows and columns hold NdotV and
    // roughness 0 and 1 exactly, so a lookup at roughness 1 reads roughness 1, not n-0.5 / n.
    float NdotV = float(p.x) / float(n - 1u);
    float roughness = float(p.y) / float(n - 1u);
    imageStore(lut, ivec2(p), vec4(hm_integrate_dfg(NdotV, roughness, pc.size_samples.y), 0.0, 0.0));
}
