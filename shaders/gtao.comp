#version 460
#extension GL_GOOGLE_include_directive : require
// GTAO (Jimenez et al. 2016; the slice/horizon formulation of XeGTAO) with bent normals, from
// the prepass depth (reverse-Z) and world-space normals. Per pixel: `directions` slices through
// the view vector, rotated by interleaved gradient noise; along each slice, `steps` samples per
// side (quadratically spaced out to `radius` world units, jittered) find the highest horizon,
// with a distance falloff so far occluders fade to the unoccluded horizon, and a sample beyond the
// radius stands for the column of assumed thickness behind it; a thin sheet's samples (a
// double-sided surface) cover only the angles between them. The cosine-weighted
// visibility of each slice is integrated in closed form and divided by that of an unoccluded
// slice (so an open plane is exactly 1 whatever the slice count). Output RGBA8:
// rgb = world-space bent normal (0.5 + 0.5 n), a = AO. Pixels without geometry get AO 1.
// All arithmetic is `precise` with explicit fma (parity between lavapipe and llvmpipe).
layout(local_size_x = 8, local_size_y = 8) in;

#include "bindings.glsl"
#include "parity.glsl"
#include "gtao.glsl"

layout(set = 3, binding = 0) uniform sampler2D gtao_depth;
layout(set = 3, binding = 1) uniform sampler2D gtao_normal;
layout(set = 3, binding = 2, rgba8) uniform writeonly image2D gtao_out;

layout(push_constant, std140) uniform GtaoPush {
    mat4 inv_projection;
    vec4 params;   // x: radius (world), y: largest screen radius (px), z: falloff range (fraction of radius), w: px per world unit at w = 1
    uvec4 counts;  // x: directions, y: steps per side, z: 1 = perspective, w: unused
    vec4 axes;     // x, y: sign of the view axes along +pixel x / +pixel y; z: thickness (fraction of the radius)
} pc;

vec3 view_position(ivec2 p, float depth) {
    precise vec2 ndc = fma(vec2(p) + 0.5, 2.0 * global.screen_size.zw, vec2(-1.0));
    vec4 v = hm_mul(pc.inv_projection, vec4(ndc, depth, 1.0));
    precise vec3 r = v.xyz / v.w;
    return r;
}

// World-space normal to view space and back (the view matrix is a rigid transform).
vec3 to_view(vec3 n) { return hm_mul3(mat3(global.view), n); }
vec3 to_world(vec3 v) { return vec3(hm_dot(global.view[0].xyz, v), hm_dot(global.view[1].xyz, v), hm_dot(global.view[2].xyz, v)); }

// Thin sheets (double-sided surfaces: the prepass writes their normal's alpha as 1/3) are not a
// height field: a grille standing over the ground, or its holes, leaves open what lies below and
// behind it. Their samples occlude only the angles they span, kept as a bitmask of 32 sectors of
// equal cosine-weighted measure across the slice, from n - pi/2 to n + pi/2.
// The slice's cosine-weighted measure from angle 0 to h (negative h: from h to 0, negated),
// increasing in h over the hemisphere.
float slice_measure(float h, float n, float cos_n, float sin_n) {
    precise float f = gtao_integrate_arc(h, n, cos_n, sin_n);
    return h >= 0.0 ? f : -f;
}

// The sectors whose centres lie within [u0, u1] (fractions of the slice's measure).
uint sector_bits(float u0, float u1) {
    precise float a = clamp(fma(u0, 32.0, 0.5), 0.0, 32.0), b = clamp(fma(u1, 32.0, 0.5), 0.0, 32.0);
    const uint lo = uint(a), hi = uint(b);  // bits lo .. hi - 1
    if (hi <= lo) return 0u;
    const uint upper = hi >= 32u ? 0xffffffffu : (1u << hi) - 1u;
    return upper & ~((1u << lo) - 1u);
}

void main() {
    const ivec2 size = ivec2(global.screen_size.xy);
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= size.x || p.y >= size.y) return;

    const float depth = texelFetch(gtao_depth, p, 0).r;
    const vec3 nw = hm_normalize(fma(texelFetch(gtao_normal, p, 0).xyz, vec3(2.0), vec3(-1.0)));
    if (depth <= 0.0 || hm_dot(nw, nw) == 0.0) {  // nothing drawn here
        imageStore(gtao_out, p, vec4(fma(nw, vec3(0.5), vec3(0.5)), 1.0));
        return;
    }
    const bool perspective = pc.counts.z != 0u;
    const vec3 P = view_position(p, depth);
    const vec3 N = hm_normalize(to_view(nw));
    const vec3 V = perspective ? hm_normalize(-P) : vec3(0.0, 0.0, 1.0);

    const float radius = pc.params.x;
    precise float w = perspective ? -P.z : 1.0;
    precise float radius_px = min(pc.params.w * radius / max(w, 1e-6), pc.params.y);
    if (!(radius_px >= 1.0)) {  // the radius covers less than a pixel: nothing can occlude
        imageStore(gtao_out, p, vec4(fma(nw, vec3(0.5), vec3(0.5)), 1.0));
        return;
    }
    precise float falloff_range = pc.params.z * radius;
    precise float falloff_mul = -1.0 / falloff_range;
    precise float falloff_add = (radius - falloff_range) / falloff_range + 1.0;
    precise float full_radius = radius - falloff_range;  // occluders count fully within this
    precise float thickness = pc.axes.z * radius;

    const uint directions = max(pc.counts.x, 1u), steps = max(pc.counts.y, 1u);
    const float noise_slice = gtao_noise(p), noise_step = gtao_noise2(p);
    const vec2 center = vec2(p) + 0.5;

    precise float visibility = 0.0, unoccluded = 0.0;
    precise vec3 bent = vec3(0.0);
    for (uint slice = 0u; slice < directions; ++slice) {
        precise float phi = (float(slice) + noise_slice) * (GTAO_PI / float(directions));
        const vec2 omega = vec2(cos(phi), sin(phi));  // in pixels, +y = down the rows
        const vec3 dir = vec3(omega.x * pc.axes.x, omega.y * pc.axes.y, 0.0);
        // The slice plane holds V and dir; its normal is `axis`.
        precise vec3 ortho = dir - V * hm_dot(dir, V);
        const vec3 axis = hm_normalize(cross(ortho, V));
        precise vec3 proj_n = N - axis * hm_dot(N, axis);
        const float proj_len = length(proj_n);
        if (!(proj_len > 1e-4)) continue;
        precise float cos_n = clamp(hm_dot(proj_n, V) / proj_len, -1.0, 1.0);
        const float sign_n = hm_dot(ortho, proj_n) >= 0.0 ? 1.0 : -1.0;
        precise float n = sign_n * gtao_acos(cos_n);
        const float sin_n = sin(n);
        // Lowest horizons: the tangent plane on each side (cos(n + pi/2), cos(n - pi/2)).
        const float low_pos = -sin_n, low_neg = sin_n;
        float hcos_pos = low_pos, hcos_neg = low_neg;
        // Thin sheets: each side's previous sample (whether it was a sheet within the radius, and
        // its cosine from V). Two consecutive sheet samples cover the angles between them; a sheet
        // sample next to a hole or the ground beyond the sheet's edge covers nothing toward it
        // (half the angle toward the ground below the demo's grille over-darkened the ground
        // there: 0.0314 against 0.0283 at the reference preset, 320x180).
        const float m_lo = slice_measure(n - GTAO_HALF_PI, n, cos_n, sin_n);
        const float m_total = slice_measure(n + GTAO_HALF_PI, n, cos_n, sin_n) - m_lo;
        float prev_cos[2] = float[2](0.0, 0.0);
        bool prev_thin[2] = bool[2](false, false);
        uint thin_mask = 0u;
        for (uint step = 0u; step < steps; ++step) {
            precise float s = (float(step) + noise_step) / float(steps);
            precise float dist_px = fma(s * s, radius_px, 1.5);  // at least 1.5 px: never the pixel itself
            for (int side = 0; side < 2; ++side) {
                const float sgn = side == 0 ? 1.0 : -1.0;
                const ivec2 q = ivec2(floor(fma(omega, vec2(sgn * dist_px), center)));
                if (q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y) continue;
                const float dq = texelFetch(gtao_depth, q, 0).r;
                if (dq <= 0.0) continue;  // background: no occluder
                const vec3 S = view_position(q, dq);
                precise vec3 delta = S - P;
                float len = length(delta);
                if (!(len > 0.0)) continue;
                precise float c_raw = clamp(hm_dot(delta, V) / len, -1.0, 1.0);
                const bool sheet = texelFetch(gtao_normal, q, 0).a < 0.5;
                const bool thin = sheet && len <= radius - 0.5 * falloff_range;  // a sheet within the radius
                if (thin && prev_thin[side]) {
                    precise float a0 = gtao_acos(prev_cos[side]) * sgn, a1 = gtao_acos(c_raw) * sgn;
                    const float lo = clamp(min(a0, a1), n - GTAO_HALF_PI, n + GTAO_HALF_PI);
                    const float hi = clamp(max(a0, a1), n - GTAO_HALF_PI, n + GTAO_HALF_PI);
                    thin_mask |= sector_bits((slice_measure(lo, n, cos_n, sin_n) - m_lo) / m_total,
                                             (slice_measure(hi, n, cos_n, sin_n) - m_lo) / m_total);
                }
                prev_thin[side] = thin;
                prev_cos[side] = c_raw;
                if (sheet) continue;  // a sheet is not a height field: no horizon, no column
                if (len > full_radius) {
                    // The thickness heuristic: one depth layer hides what lies behind the surface
                    // it holds, so a sample stands for a column behind it, away from the eye. A
                    // sample beyond the radius (a sphere's front, seen from the ground between
                    // spheres) may have its column inside the radius (the sphere's flank, which
                    // the truth's rays hit): the column's first point there is the horizon,
                    // weighted down as it lies deeper behind the surface (none at `thickness`).
                    const vec3 d = perspective ? hm_normalize(S) : vec3(0.0, 0.0, -1.0);
                    precise float b = hm_dot(delta, d);
                    precise float disc = b * b - (len * len - full_radius * full_radius);
                    if (b < 0.0 && disc >= 0.0) {
                        precise float t = -b - sqrt(disc);
                        if (t < thickness) {
                            delta = fma(d, vec3(t), delta);
                            len = fma(t / thickness, falloff_range, full_radius);  // the falloff's weight: 1 - t / thickness
                        }
                    }
                }
                precise float c = hm_dot(delta, V) / len;
                precise float weight = clamp(fma(len, falloff_mul, falloff_add), 0.0, 1.0);
                if (side == 0) hcos_pos = max(hcos_pos, hm_mixf(low_pos, c, weight));
                else hcos_neg = max(hcos_neg, hm_mixf(low_neg, c, weight));
            }
        }
        // Horizon angles from V (negative side negative), clamped to the visible hemisphere.
        precise float h0 = n + clamp(-gtao_acos(hcos_neg) - n, -GTAO_HALF_PI, GTAO_HALF_PI);
        precise float h1 = n + clamp(gtao_acos(hcos_pos) - n, -GTAO_HALF_PI, GTAO_HALF_PI);
        precise float slice_vis = gtao_integrate_arc(h0, n, cos_n, sin_n) + gtao_integrate_arc(h1, n, cos_n, sin_n);
        if (thin_mask != 0u) {  // the sheets' sectors between the horizons
            const uint open = sector_bits((slice_measure(h0, n, cos_n, sin_n) - m_lo) / m_total,
                                          (slice_measure(h1, n, cos_n, sin_n) - m_lo) / m_total);
            slice_vis = max(slice_vis - float(bitCount(thin_mask & open)) * (1.0 / 32.0) * m_total, 0.0);
        }
        visibility += proj_len * slice_vis;
        unoccluded += proj_len * fma(n, sin_n, cos_n);
        const vec2 t = gtao_slice_bent(h0, h1, n);
        const vec3 ortho_n = hm_normalize(ortho);
        bent += (ortho_n * t.x + V * t.y) * proj_len;
    }
    precise float ao = unoccluded > 0.0 ? clamp(visibility / unoccluded, 0.0, 1.0) : 1.0;
    vec3 bent_w = hm_normalize(to_world(hm_normalize(bent)));
    if (hm_dot(bent_w, bent_w) == 0.0) bent_w = nw;
    imageStore(gtao_out, p, vec4(fma(bent_w, vec3(0.5), vec3(0.5)), ao));
}
