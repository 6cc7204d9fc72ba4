// Tangent-space normal mapping: decode (RGB or two-channel BC5 with Z reconstructed), and a
// TBN built with a guard for degenerate tangents (zero or parallel to the normal: meshes
// without usable tangents), which falls back to the interpolated normal instead of NaN.
#ifndef HM_NORMAL_GLSL
#define HM_NORMAL_GLSL

#include "parity.glsl"

// RGB-encoded tangent-space normal, XY scaled by the material's normal scale.
vec3 hm_decode_normal_rgb(vec3 texel, float scale) {
    vec3 n = fma(texel, vec3(2.0), vec3(-1.0));
    return vec3(n.xy * scale, n.z);
}

// Two-channel (BC5 / RG) normal: Z rebuilt from X and Y, clamped at the horizon.
vec3 hm_decode_normal_bc5(vec2 texel, float scale) {
    vec2 xy = fma(texel, vec2(2.0), vec2(-1.0));
    float z = sqrt(max(0.0, 1.0 - hm_dot2(xy, xy)));
    return vec3(xy * scale, z);
}

// World-space shading normal from the geometric normal N (normalised), the interpolated
// tangent (xyz, w = handedness) and a tangent-space normal.
// Whether hm_perturb_normal applies the map: the tangent has a part off the normal and a
// handedness. Where it does not, the surface normal is kept and the map plays no part.
bool hm_tangent_frame_valid(vec3 N, vec4 tangent) {
    vec3 t = tangent.xyz - N * hm_dot(N, tangent.xyz);
    return hm_dot(t, t) >= 1e-12 && abs(tangent.w) >= 0.5;
}

vec3 hm_perturb_normal(vec3 N, vec4 tangent, vec3 ts_normal) {
    if (!hm_tangent_frame_valid(N, tangent)) return N;  // degenerate: keep the surface normal
    // Gram-Schmidt: remove the normal component so T is perpendicular even after interpolation.
    vec3 t = tangent.xyz - N * hm_dot(N, tangent.xyz);
    float t_len2 = hm_dot(t, t);
    vec3 T = t * inversesqrt(t_len2);
    vec3 B = hm_cross(N, T) * sign(tangent.w);
    precise vec3 n = T * ts_normal.x;
    n = fma(B, vec3(ts_normal.y), n);
    n = fma(N, vec3(ts_normal.z), n);
    vec3 result = hm_normalize(n);
    return hm_dot(result, result) > 0.0 ? result : N;
}

#endif
