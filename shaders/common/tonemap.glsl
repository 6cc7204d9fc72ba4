// Tonemapping curves: ACES filmic in Narkowicz's fit (default) and Hill's fitted RRT+ODT.
// Input is linear scene radiance times exposure; output is linear display value in [0, 1]
// (the sRGB target encodes). Negative and non-finite inputs are clamped first.
#ifndef HM_TONEMAP_GLSL
#define HM_TONEMAP_GLSL

#include "parity.glsl"

#define HM_HALF_MAX 65504.0

vec3 hm_sanitize(vec3 c) {
    // NaN fails every comparison: max(NaN, 0) may return either operand, so test explicitly.
    bvec3 bad = isnan(c);
    c = vec3(bad.x ? 0.0 : c.x, bad.y ? 0.0 : c.y, bad.z ? 0.0 : c.z);
    return clamp(c, vec3(0.0), vec3(HM_HALF_MAX));
}

vec3 aces_narkowicz(vec3 x) {
    const float a = 2.51, b = 0.03, c = 2.43, d = 0.59, e = 0.14;
    precise vec3 num = x * fma(vec3(a), x, vec3(b));
    precise vec3 den = fma(x, fma(vec3(c), x, vec3(d)), vec3(e));
    return clamp(num / den, 0.0, 1.0);
}

vec3 hm_rrt_odt_fit(vec3 v) {
    precise vec3 a = v * (v + 0.0245786) - 0.000090537;
    precise vec3 b = v * fma(vec3(0.983729), v, vec3(0.4329510)) + 0.238081;
    return a / b;
}

vec3 aces_hill(vec3 color) {
    // sRGB -> ACES AP1 (with the RRT saturation), fit, back (Stephen Hill's fit).
    const mat3 input_m = mat3(0.59719, 0.07600, 0.02840, 0.35458, 0.90834, 0.13383, 0.04823, 0.01566, 0.83777);
    const mat3 output_m = mat3(1.60475, -0.10208, -0.00327, -0.53108, 1.10813, -0.07276, -0.07367, -0.00605, 1.07602);
    vec3 c = hm_mul3(input_m, color);
    c = hm_rrt_odt_fit(c);
    return clamp(hm_mul3(output_m, c), 0.0, 1.0);
}

vec3 hm_tonemap(vec3 hdr, float exposure, uint op) {
    vec3 x = hm_sanitize(hdr) * exposure;
    if (op == 2u) return clamp(x, 0.0, 1.0);  // none: linear, clamped (the sRGB target encodes)
    return op == 1u ? aces_hill(x) : aces_narkowicz(x);
}

#endif
