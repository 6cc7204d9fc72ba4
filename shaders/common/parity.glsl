// Exact arithmetic helpers. Mesa's SPIR-V (lavapipe) and GLSL (llvmpipe) front ends fuse and
// reorder `mat * vec`, dot, normalize and mix differently (PLATFORM.md rule 4-5), which flips
// edges in EQUAL depth tests and moves shading by a few ULP. Every product that decides a
// position or a lighting value goes through these explicit, `precise` fma chains instead, so
// both backends evaluate the same operations in the same order.
#ifndef HM_PARITY_GLSL
#define HM_PARITY_GLSL

vec4 hm_mul(mat4 m, vec4 v) {
    precise vec4 r = m[0] * v.x;
    r = fma(m[1], vec4(v.y), r);
    r = fma(m[2], vec4(v.z), r);
    r = fma(m[3], vec4(v.w), r);
    return r;
}

vec3 hm_mul3(mat3 m, vec3 v) {
    precise vec3 r = m[0] * v.x;
    r = fma(m[1], vec3(v.y), r);
    r = fma(m[2], vec3(v.z), r);
    return r;
}

float hm_dot(vec3 a, vec3 b) {
    precise float r = a.x * b.x;
    r = fma(a.y, b.y, r);
    r = fma(a.z, b.z, r);
    return r;
}

float hm_dot2(vec2 a, vec2 b) {
    precise float r = a.x * b.x;
    r = fma(a.y, b.y, r);
    return r;
}

// normalize() with a guard: the zero vector stays zero instead of becoming NaN.
vec3 hm_normalize(vec3 v) {
    precise float len2 = hm_dot(v, v);
    return len2 > 1e-30 ? v * inversesqrt(len2) : vec3(0.0);
}

vec3 hm_mix(vec3 a, vec3 b, float t) {
    precise vec3 r = fma(b - a, vec3(t), a);
    return r;
}

float hm_mixf(float a, float b, float t) {
    precise float r = fma(b - a, t, a);
    return r;
}

vec3 hm_cross(vec3 a, vec3 b) { return cross(a, b); }  // cross is exact on both (PLATFORM.md)

#endif
