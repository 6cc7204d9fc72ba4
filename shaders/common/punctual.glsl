// KHR_lights_punctual point and spot lights, as the extension defines them: intensity in
// candela, inverse-square falloff windowed by the extension's recommended smooth range window
// (range 0 = infinite), and the spot's smooth cone falloff with its scale/offset formula.
// Shared by the forward pass, the light-cull pass and the path-traced reference.
#ifndef HM_PUNCTUAL_GLSL
#define HM_PUNCTUAL_GLSL

#include "parity.glsl"

// clamp(1 - (d / range)^4, 0, 1) / d^2, or 1 / d^2 where range is 0 (KHR_lights_punctual,
// "Range Property": the recommended window).
float hm_range_attenuation(float d2, float range) {
    float inv_d2 = 1.0 / max(d2, 1e-8);
    if (range <= 0.0) return inv_d2;
    float r2 = d2 / (range * range);
    return clamp(1.0 - r2 * r2, 0.0, 1.0) * inv_d2;
}

// saturate(cd * scale + offset)^2, cd = cos of the angle between the spot axis and the
// direction from the light to the surface (the extension's "Spot" section).
float hm_spot_attenuation(GPUPunctualLight l, vec3 to_surface) {
    if (l.direction_type.w < 0.5) return 1.0;
    float cd = hm_dot(l.direction_type.xyz, to_surface);
    float a = clamp(fma(cd, l.cone.x, l.cone.y), 0.0, 1.0);
    return a * a;
}

// What a punctual light gives at p: irradiance per unit cos(theta) (lux, rgb), the unit vector
// from p to the light and the distance. (A struct, not out parameters: SPIRV-Cross's GLSL of
// an out parameter reads as uninitialised to llvmpipe's compiler, which warns.)
struct HmPunctualSample {
    vec3 irradiance;
    vec3 L;
    float dist;
};
HmPunctualSample hm_punctual_irradiance(GPUPunctualLight l, vec3 p) {
    HmPunctualSample r;
    vec3 d = l.position_range.xyz - p;
    float d2 = hm_dot(d, d);
    r.dist = sqrt(d2);
    r.L = d / max(r.dist, 1e-8);
    float att = hm_range_attenuation(d2, l.position_range.w) * hm_spot_attenuation(l, -r.L);
    r.irradiance = l.color_intensity.rgb * (l.color_intensity.w * att);
    return r;
}

#endif
