// Cascaded shadow-map lookup: cascade chosen by view depth, receiver pushed along its normal
// (normal offset, in shadow-map texels) to avoid acne, PCF over a (2r+1)^2 texel box. The
// cascades' PCF (hm_pcf_plane) compares each tap against the receiver's plane there and spans
// at most the pixel's footprint; hm_pcf is its flat box (the numerics tests' entry point).
// Shadow maps are reverse-Z like the camera: larger depth = nearer the light; the sampler
// compares GREATER_OR_EQUAL (lit when the receiver is at least as near as the occluder).
#ifndef HM_SHADOW_GLSL
#define HM_SHADOW_GLSL

#include "parity.glsl"

uint hm_select_cascade(float view_depth, vec4 splits, uint count) {
    uint c = 0u;
    for (uint i = 0u; i + 1u < count; ++i)
        if (view_depth > splits[i]) c = i + 1u;
    return c;
}

// Normal offset (world units) that keeps a lit plane out of its own shadow. Moving the
// receiver by d along its normal puts it d / cos(theta) nearer the light, while the PCF
// footprint (taps at +-radius texels, each a bilinear 2x2 compare: +-(radius + 1) texels)
// reaches points of the same plane up to tan(theta) (radius + 1) texels nearer. So the offset
// needs sin(theta) (radius + 1) texels, plus a constant margin (`texels`) for depth
// quantisation and position error. theta is the angle between the normal and the light.
// hm_pcf_plane's taps follow the receiver's plane, so only the bilinear 2x2 of one tap is left
// to cover: it passes radius 0.
float hm_shadow_normal_offset(float NdotL, float texel_world, float texels, int radius) {
    precise float sin_theta = sqrt(max(1.0 - NdotL * NdotL, 0.0));
    precise float t = fma(float(radius + 1), sin_theta, texels);
    return t * texel_world;
}

// Receiver position in a cascade's shadow-map space (uv in [0,1], z = reverse-Z depth).
vec3 hm_shadow_coord(mat4 light_vp, vec3 world, vec3 N, float offset_world) {
    vec4 p = hm_mul(light_vp, vec4(fma(N, vec3(offset_world), world), 1.0));
    vec3 ndc = p.xyz / p.w;
    return vec3(fma(ndc.xy, vec2(0.5), vec2(0.5)), ndc.z);
}

// Receiver-plane depth slope (issue 35): d(depth)/d(uv) of the plane through the receiver with
// normal N, in an orthographic (affine) light space such as a cascade's. There the plane's
// normal is A^-T N, parallel to cross(A t1, A t2) for two tangents t1, t2 of N (A: light_vp's
// linear part); uv = ndc / 2 + 1/2. A receiver seen edge-on by the light (n.z = 0) gets 0.
vec2 hm_shadow_receiver_slope(mat4 light_vp, vec3 N) {
    vec3 h = abs(N.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 t1 = hm_cross(N, h);
    vec3 t2 = hm_cross(N, t1);
    vec3 n = hm_cross(hm_mul(light_vp, vec4(t1, 0.0)).xyz, hm_mul(light_vp, vec4(t2, 0.0)).xyz);
    if (n.z == 0.0) return vec2(0.0);
    precise vec2 g = (-2.0 * n.xy) / n.z;
    return g;
}

// PCF of a delta light's shadow (issue 35): each of the (2r+1)^2 taps compares against the
// receiver's plane at that tap (`slope`: hm_shadow_receiver_slope), so a wide kernel needs no
// normal offset beyond one bilinear cell; and the taps are spaced by at most one texel and by
// at most the pixel's footprint in the map (`footprint`, uv, per axis) over the taps, so the
// kernel filters what the pixel covers and does not blur the hard edge beyond it.
float hm_pcf_plane(vec3 coord, float layer, int radius, float texel, vec2 slope, vec2 footprint) {
    if (any(lessThan(coord.xy, vec2(0.0))) || any(greaterThan(coord.xy, vec2(1.0))) || coord.z <= 0.0 || coord.z > 1.0)
        return 1.0;  // outside the cascade: lit
    precise vec2 step_uv = min(vec2(texel), footprint / float(2 * radius + 1));
    precise vec2 dz = slope * step_uv;
    float sum = 0.0;
    for (int y = -radius; y <= radius; ++y)
        for (int x = -radius; x <= radius; ++x) {
            precise float z = fma(float(x), dz.x, fma(float(y), dz.y, coord.z));
            sum += texture(shadow_map, vec4(fma(vec2(x, y), step_uv, coord.xy), layer, z));
        }
    float taps = float((2 * radius + 1) * (2 * radius + 1));
    return sum / taps;
}

// PCF over a (2r+1)^2 texel box on a receiver taken as flat in the map: hm_pcf_plane with no
// slope and no footprint limit (its taps then sit exactly one texel apart at coord.z).
float hm_pcf(vec3 coord, float layer, int radius, float texel) {
    return hm_pcf_plane(coord, layer, radius, texel, vec2(0.0), vec2(3.0e38));
}

#endif
