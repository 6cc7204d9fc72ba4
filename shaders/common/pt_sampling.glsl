// Sampling for the path tracer: a counter-based random sequence (reproducible: a sample is a
// function of pixel, sample index, seed and draw count only), cosine and GGX visible-normal
// (Heitz 2018) sampling with their densities, and the environment's importance sampling over
// its cube texels (renderer/passes/path_trace_pass.cpp builds the distribution).
#ifndef HM_PT_SAMPLING_GLSL
#define HM_PT_SAMPLING_GLSL

#include "brdf.glsl"
#include "ibl.glsl"
#include "pt_scene.glsl"

float pt_rand(inout uint state) {
    state = state * 747796405u + 2891336453u;
    uint w = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    w = (w >> 22u) ^ w;
    return float(w >> 8) * (1.0 / 16777216.0);  // [0, 1)
}

vec3 pt_cosine_sample(vec2 u) {
    float r = sqrt(u.x), phi = 2.0 * HM_PI * u.y;
    return vec3(r * cos(phi), r * sin(phi), sqrt(max(0.0, 1.0 - u.x)));
}

// Smith G1 of the height-correlated GGX (the masking of one direction).
float pt_g1(float NdotV, float a) {
    float a2 = a * a;
    return 2.0 * NdotV / (NdotV + sqrt(a2 + (1.0 - a2) * NdotV * NdotV));
}

// A half vector from the distribution of visible normals; v is the view direction in the
// frame whose +Z is the normal.
vec3 pt_sample_vndf(vec3 v, float a, vec2 u) {
    vec3 vh = normalize(vec3(a * v.x, a * v.y, v.z));
    float lensq = vh.x * vh.x + vh.y * vh.y;
    vec3 t1 = lensq > 0.0 ? vec3(-vh.y, vh.x, 0.0) * inversesqrt(lensq) : vec3(1.0, 0.0, 0.0);
    vec3 t2 = cross(vh, t1);
    float r = sqrt(u.x), phi = 2.0 * HM_PI * u.y;
    float p1 = r * cos(phi), p2 = r * sin(phi);
    float s = 0.5 * (1.0 + vh.z);
    p2 = (1.0 - s) * sqrt(max(0.0, 1.0 - p1 * p1)) + s * p2;
    vec3 nh = p1 * t1 + p2 * t2 + sqrt(max(0.0, 1.0 - p1 * p1 - p2 * p2)) * vh;
    return normalize(vec3(a * nh.x, a * nh.y, max(0.0, nh.z)));
}

// Density (solid angle of L) of reflecting V about a VNDF-sampled half vector.
float pt_vndf_pdf(float NdotV, float NdotH, float a) {
    return D_GGX(NdotH, a) * pt_g1(NdotV, a) / (4.0 * NdotV);
}

// A new direction at a scattering event of KHR_materials_volume_scatter, from the
// Henyey-Greenstein phase function about the travel direction `fwd`: the text's
// p(v, l; g) = (1 - g^2) / (4 pi (1 + g^2 + 2 g v.l)^(3/2)) with v = -fwd, so g > 0 scatters
// forward. The sample is exact (inverse CDF of cos theta = fwd.l), so phase / pdf = 1.
vec3 pt_sample_hg(vec3 fwd, float g, vec2 u) {
    float c;
    if (abs(g) < 1e-3) {
        c = 1.0 - 2.0 * u.x;
    } else {
        float q = (1.0 - g * g) / (1.0 - g + 2.0 * g * u.x);
        c = (1.0 + g * g - q * q) / (2.0 * g);
    }
    c = clamp(c, -1.0, 1.0);
    float sn = sqrt(max(0.0, 1.0 - c * c)), phi = 2.0 * HM_PI * u.y;
    return hm_to_world(vec3(sn * cos(phi), sn * sin(phi), c), fwd);
}

// ---- Environment --------------------------------------------------------------------------------
// Radiance from world direction d, as the skybox shows it.
vec3 pt_env_radiance(vec3 d) { return textureLod(pt_env, hm_rotate_y(d, global.ibl_rotation), 0.0).rgb * global.ibl_intensity; }

vec3 pt_cube_direction(uint f, float s, float t) {
    switch (f) {
        case 0u: return vec3(1.0, -t, -s);
        case 1u: return vec3(-1.0, -t, s);
        case 2u: return vec3(s, 1.0, t);
        case 3u: return vec3(s, -1.0, -t);
        case 4u: return vec3(s, -t, 1.0);
        default: return vec3(-s, -t, -1.0);
    }
}

// Face and (s, t) in [-1, 1] of a cube direction (inverse of pt_cube_direction).
uint pt_cube_face(vec3 d, out vec2 st) {
    vec3 a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        st = d.x > 0.0 ? vec2(-d.z, -d.y) / a.x : vec2(d.z, -d.y) / a.x;
        return d.x > 0.0 ? 0u : 1u;
    }
    if (a.y >= a.z) {
        st = d.y > 0.0 ? vec2(d.x, d.z) / a.y : vec2(d.x, -d.z) / a.y;
        return d.y > 0.0 ? 2u : 3u;
    }
    st = d.z > 0.0 ? vec2(d.x, -d.y) / a.z : vec2(-d.x, -d.y) / a.z;
    return d.z > 0.0 ? 4u : 5u;
}

// First index in [begin, begin + n) whose CDF value exceeds u.
uint pt_search(uint begin, uint n, float u) {
    uint lo = 0u, hi = n - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) / 2u;
        if (pt_floats[PT_ENV_CDF + begin + mid] > u) hi = mid;
        else lo = mid + 1u;
    }
    return lo;
}

float pt_cdf_step(uint begin, uint i) { return pt_floats[PT_ENV_CDF + begin + i] - (i > 0u ? pt_floats[PT_ENV_CDF + begin + i - 1u] : 0.0); }

// Density (solid angle) of pt_env_sample choosing world direction d. n: face size.
float pt_env_pdf(vec3 d, uint n) {
    vec2 st;
    uint f = pt_cube_face(hm_rotate_y(d, global.ibl_rotation), st);
    uint x = min(uint((st.x * 0.5 + 0.5) * float(n)), n - 1u), y = min(uint((st.y * 0.5 + 0.5) * float(n)), n - 1u);
    uint row = f * n + y;
    float p = pt_cdf_step(0u, row) * pt_cdf_step(6u * n + row * n, x);
    float j = 1.0 + dot(st, st);
    return p * float(n * n) * 0.25 * j * sqrt(j);
}

// A world direction from the environment's distribution (row, then texel, then uniform in the
// texel's (s, t) square) and its density.
vec3 pt_env_sample(vec4 u, uint n, out float pdf) {
    uint row = pt_search(0u, 6u * n, u.x);
    uint x = pt_search(6u * n + row * n, n, u.y);
    uint f = row / n, y = row % n;
    vec2 st = (vec2(x, y) + u.zw) / float(n) * 2.0 - 1.0;
    float p = pt_cdf_step(0u, row) * pt_cdf_step(6u * n + row * n, x);
    float j = 1.0 + dot(st, st);
    pdf = p * float(n * n) * 0.25 * j * sqrt(j);
    return hm_rotate_y(normalize(pt_cube_direction(f, st.x, st.y)), -global.ibl_rotation);
}

#endif
