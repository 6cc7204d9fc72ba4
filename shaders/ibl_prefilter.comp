#version 460
#extension GL_GOOGLE_include_directive : require
// GGX-prefiltered environment for one mip (roughness = mip / (mips - 1)): importance-sampled
// D around N = V = R, each sample read from the source mip whose texel solid angle matches
// the sample's (PDF-based source-mip selection, Karis 2013 / Filament), which removes the
// fireflies of a fixed-mip lookup at a few hundred samples.
#include "ibl.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(set = 0, binding = 0) uniform samplerCube source;
layout(set = 0, binding = 1, rgba16f) uniform writeonly imageCube target;
// x: target face size, y: samples, z: source face size (mip 0), w: source mip count; roughness.
layout(push_constant, std140) uniform Push { uvec4 params; vec4 roughness; } pc;

// Direction through texel (x, y) of cube face f (Vulkan/GL face order and orientation).
vec3 face_direction(uint f, vec2 st) {
    vec2 c = fma(st, vec2(2.0), vec2(-1.0));
    float s = c.x, t = c.y;
    vec3 d;
    if (f == 0u) d = vec3(1.0, -t, -s);
    else if (f == 1u) d = vec3(-1.0, -t, s);
    else if (f == 2u) d = vec3(s, 1.0, t);
    else if (f == 3u) d = vec3(s, -1.0, -t);
    else if (f == 4u) d = vec3(s, -t, 1.0);
    else d = vec3(-s, -t, -1.0);
    return hm_normalize(d);
}

void main() {
    uvec3 p = gl_GlobalInvocationID;
    uint size = pc.params.x;
    if (p.x >= size || p.y >= size) return;
    vec3 N = face_direction(p.z, (vec2(p.xy) + 0.5) / float(size));
    float roughness = pc.roughness.x;
    if (roughness <= 0.0) {  // mirror: the source itself
        imageStore(target, ivec3(p), vec4(textureLod(source, N, 0.0).rgb, 1.0));
        return;
    }
    float a = hm_alpha(roughness);
    uint samples = pc.params.y;
    float src_size = float(pc.params.z);
    float max_lod = float(pc.params.w) - 1.0;
    precise float texel_solid_angle = 4.0 * HM_PI / (6.0 * src_size * src_size);
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    for (uint i = 0u; i < samples; ++i) {
        vec3 H = hm_to_world(hm_sample_ggx(hm_hammersley(i, samples), a), N);
        float NdotH = hm_dot(N, H);
        precise vec3 L = H * (2.0 * NdotH) - N;
        float NdotL = hm_dot(N, L);
        if (NdotL <= 0.0) continue;
        // pdf of L with V = N: D * NdotH / (4 VdotH) = D / 4.
        precise float pdf = D_GGX(NdotH, a) * 0.25;
        precise float sample_solid_angle = 1.0 / (float(samples) * pdf + 1e-6);
        precise float lod = clamp(0.5 * log2(sample_solid_angle / texel_solid_angle) + 1.0, 0.0, max_lod);
        sum = fma(textureLod(source, L, lod).rgb, vec3(NdotL), sum);
        weight += NdotL;  // a plain sum: nothing to contract
    }
    imageStore(target, ivec3(p), vec4(sum / max(weight, 1e-6), 1.0));
}
