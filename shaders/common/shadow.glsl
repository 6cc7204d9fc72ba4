// Cascaded shadow-map lookup: cascade chosen by view depth, receiver pushed along its normal
// (normal offset, in shadow-map texels) to avoid acne, PCF over a (2r+1)^2 texel box.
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

float hm_pcf(vec3 coord, float layer, int radius, float texel) {
    if (any(lessThan(coord.xy, vec2(0.0))) || any(greaterThan(coord.xy, vec2(1.0))) || coord.z <= 0.0 || coord.z > 1.0)
        return 1.0;  // outside the cascade: lit
    float sum = 0.0;
    for (int y = -radius; y <= radius; ++y)
        for (int x = -radius; x <= radius; ++x)
            sum += texture(shadow_map, vec4(fma(vec2(x, y), vec2(texel), coord.xy), layer, coord.z));
    float taps = float((2 * radius + 1) * (2 * radius + 1));
    return sum / taps;
}

#endif
