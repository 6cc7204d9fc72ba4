#version 460
#extension GL_GOOGLE_include_directive : require
// Edge-aware spatial filter of the raw GTAO: a 5x5 binomial kernel whose taps are weighted by
// depth similarity (relative view-depth difference, tent falloff to zero at `tolerance`), so AO
// does not bleed across silhouettes. Filters AO and the bent normal (renormalised). Background
// taps (depth 0) never contribute; background pixels are copied. Output RGBA8 like the input.
layout(local_size_x = 8, local_size_y = 8) in;

#include "bindings.glsl"
#include "parity.glsl"

layout(set = 3, binding = 0) uniform sampler2D filter_depth;
layout(set = 3, binding = 1) uniform sampler2D filter_ao;
layout(set = 3, binding = 2, rgba8) uniform writeonly image2D filter_out;

layout(push_constant, std140) uniform FilterPush {
    vec4 inv_projection_z;  // rows 2 and 3 of the inverse projection: view z and w of (ndc, depth, 1)
    vec4 inv_projection_w;
    vec4 params;            // x: relative depth tolerance
} pc;

// View-space depth (positive distance along the view axis) of a pixel.
float view_depth(ivec2 p, float depth) {
    precise vec2 ndc = fma(vec2(p) + 0.5, 2.0 * global.screen_size.zw, vec2(-1.0));
    precise float z = fma(pc.inv_projection_z.x, ndc.x, fma(pc.inv_projection_z.y, ndc.y, fma(pc.inv_projection_z.z, depth, pc.inv_projection_z.w)));
    precise float w = fma(pc.inv_projection_w.x, ndc.x, fma(pc.inv_projection_w.y, ndc.y, fma(pc.inv_projection_w.z, depth, pc.inv_projection_w.w)));
    precise float r = -z / w;
    return r;
}

void main() {
    const ivec2 size = ivec2(global.screen_size.xy);
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= size.x || p.y >= size.y) return;
    const float depth = texelFetch(filter_depth, p, 0).r;
    const vec4 center = texelFetch(filter_ao, p, 0);
    if (depth <= 0.0) {
        imageStore(filter_out, p, center);
        return;
    }
    const float zc = view_depth(p, depth);
    precise float inv_tol = 1.0 / max(pc.params.x * abs(zc), 1e-6);
    const float kBinomial[5] = float[5](1.0, 4.0, 6.0, 4.0, 1.0);
    precise float sum_w = 0.0, sum_ao = 0.0;
    precise vec3 sum_n = vec3(0.0);
    for (int y = -2; y <= 2; ++y)
        for (int x = -2; x <= 2; ++x) {
            const ivec2 q = clamp(p + ivec2(x, y), ivec2(0), size - 1);
            const float dq = texelFetch(filter_depth, q, 0).r;
            if (dq <= 0.0) continue;
            precise float dz = abs(view_depth(q, dq) - zc);
            precise float w = kBinomial[x + 2] * kBinomial[y + 2] * max(0.0, fma(-dz, inv_tol, 1.0));
            const vec4 t = texelFetch(filter_ao, q, 0);
            sum_w += w;
            sum_ao = fma(t.a, w, sum_ao);
            sum_n = fma(fma(t.rgb, vec3(2.0), vec3(-1.0)), vec3(w), sum_n);
        }
    if (!(sum_w > 0.0)) {
        imageStore(filter_out, p, center);
        return;
    }
    precise float ao = clamp(sum_ao / sum_w, 0.0, 1.0);
    vec3 n = hm_normalize(sum_n);
    if (hm_dot(n, n) == 0.0) n = fma(center.rgb, vec3(2.0), vec3(-1.0));
    imageStore(filter_out, p, vec4(fma(n, vec3(0.5), vec3(0.5)), ao));
}
