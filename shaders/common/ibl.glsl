// Image-based lighting helpers shared by the bake (prefilter, BRDF LUT) and the forward pass.
// Split-sum: specular = prefiltered(R, roughness) * (f0 * A + B) with (A, B) from a LUT
// integrated with the SAME height-correlated Smith visibility as the direct light (brdf.glsl).
#ifndef HM_IBL_GLSL
#define HM_IBL_GLSL

#include "brdf.glsl"
#include "parity.glsl"

// Where (NdotV, roughness) lies in the split-sum LUT of `size` texels per side: the bake
// (ibl_brdf_lut.comp) stores texel i at i / (size - 1), edge to edge. With texel-centre
// addressing, roughness 1 read the row baked at 1 - 0.5 / size, whose albedo is 2 % higher
// (1.5-2.3 % over NdotV 0.5-0.9 at 64 texels): the energy compensation then fell 2 % short at
// roughness 1, which the path-traced furnace found (issue 15).
vec2 hm_dfg_lut_uv(vec2 p, vec2 size) {
    precise vec2 r = (p * (size - 1.0) + 0.5) / size;
    return r;
}

// Environment rotation about +Y (the skybox and every IBL lookup use it).
vec3 hm_rotate_y(vec3 d, float angle) {
    float c = cos(angle), s = sin(angle);
    precise float x = fma(c, d.x, s * d.z);
    precise float z = fma(-s, d.x, c * d.z);
    return vec3(x, d.y, z);
}

// acos through atan, which is bit-identical on both Mesa front ends (acos/asin are not).
float hm_acos(float x) {
    x = clamp(x, -1.0, 1.0);
    precise float s2 = 1.0 - x * x;
    return atan(sqrt(max(0.0, s2)), x);
}

vec2 hm_hammersley(uint i, uint n) {
    uint b = i;
    b = (b << 16u) | (b >> 16u);
    b = ((b & 0x55555555u) << 1u) | ((b & 0xAAAAAAAAu) >> 1u);
    b = ((b & 0x33333333u) << 2u) | ((b & 0xCCCCCCCCu) >> 2u);
    b = ((b & 0x0F0F0F0Fu) << 4u) | ((b & 0xF0F0F0F0u) >> 4u);
    b = ((b & 0x00FF00FFu) << 8u) | ((b & 0xFF00FF00u) >> 8u);
    return vec2(float(i) / float(n), float(b) * 2.3283064365386963e-10);
}

// GGX half vector around +Z for alpha `a` (Walter 2007): cos(theta) from the inverse CDF.
// Every temporary is `precise`: without it a compiler may contract `x * y - 1` into an fma on
// one front end and not the other (PLATFORM.md rule 5).
vec3 hm_sample_ggx(vec2 u, float a) {
    precise float phi = 2.0 * HM_PI * u.x;
    precise float a2m1 = a * a - 1.0;
    precise float cos_t = sqrt((1.0 - u.y) / fma(a2m1, u.y, 1.0));
    precise float sin_t = sqrt(max(0.0, 1.0 - cos_t * cos_t));
    precise vec3 h = vec3(sin_t * cos(phi), sin_t * sin(phi), cos_t);
    return h;
}

// An orthonormal basis around n (Frisvad, with the singularity handled by a branch).
void hm_basis(vec3 n, out vec3 t, out vec3 b) {
    if (n.z < -0.9999999) {
        t = vec3(0.0, -1.0, 0.0);
        b = vec3(-1.0, 0.0, 0.0);
        return;
    }
    precise float a = 1.0 / (1.0 + n.z);
    precise float c = -n.x * n.y * a;
    t = vec3(fma(-n.x * n.x, a, 1.0), c, -n.x);
    b = vec3(c, fma(-n.y * n.y, a, 1.0), -n.y);
}

vec3 hm_to_world(vec3 v, vec3 n) {
    vec3 t, b;
    hm_basis(n, t, b);
    precise vec3 r = t * v.x;
    r = fma(b, vec3(v.y), r);
    r = fma(n, vec3(v.z), r);
    return r;
}

// Split-sum DFG terms (A, B) for one (NdotV, roughness): f0 * A + B is the directional albedo
// of the specular lobe. Importance-samples D; weight 4 V NdotL VdotH / NdotH (see docs).
vec2 hm_integrate_dfg(float NdotV, float roughness, uint samples) {
    float a = hm_alpha(roughness);
    NdotV = max(NdotV, HM_MIN_NDOTV);
    precise vec3 V = vec3(sqrt(max(0.0, 1.0 - NdotV * NdotV)), 0.0, NdotV);
    float A = 0.0, B = 0.0;
    for (uint i = 0u; i < samples; ++i) {
        vec3 H = hm_sample_ggx(hm_hammersley(i, samples), a);
        float VdotH = hm_dot(V, H);
        precise vec3 L = H * (2.0 * VdotH) - V;
        float NdotL = L.z;
        float NdotH = H.z;
        if (NdotL > 0.0 && VdotH > 0.0) {
            precise float g = 4.0 * V_SmithGGXCorrelated(NdotV, NdotL, a) * NdotL * VdotH / NdotH;
            float fc = pow(1.0 - VdotH, 5.0);
            A = fma(g, 1.0 - fc, A);
            B = fma(g, fc, B);
        }
    }
    return vec2(A, B) / float(samples);
}

// Irradiance from 9 SH coefficients with the cosine lobe (and 1/pi) folded in, so the result
// times the diffuse colour is outgoing radiance.
vec3 hm_sh_irradiance(vec4 sh[9], vec3 n) {
    precise vec3 r = sh[0].rgb * 0.282095;
    r = fma(sh[1].rgb, vec3(0.488603 * n.y), r);
    r = fma(sh[2].rgb, vec3(0.488603 * n.z), r);
    r = fma(sh[3].rgb, vec3(0.488603 * n.x), r);
    r = fma(sh[4].rgb, vec3(1.092548 * n.x * n.y), r);
    r = fma(sh[5].rgb, vec3(1.092548 * n.y * n.z), r);
    r = fma(sh[6].rgb, vec3(0.315392 * fma(3.0 * n.z, n.z, -1.0)), r);
    r = fma(sh[7].rgb, vec3(1.092548 * n.x * n.z), r);
    r = fma(sh[8].rgb, vec3(0.546274 * fma(n.x, n.x, -n.y * n.y)), r);
    return max(r, vec3(0.0));
}

// Lagarde & de Rousiers 2014 specular occlusion from AO.
float hm_specular_occlusion_lagarde(float NdotV, float ao, float roughness) {
    precise float e = exp2(-16.0 * roughness - 1.0);
    precise float so = pow(NdotV + ao, e) - 1.0 + ao;
    return clamp(so, 0.0, 1.0);
}

// GTSO-style specular occlusion (Jimenez 2016): overlap of the visibility cone (around the
// bent normal, aperture from AO) with the specular cone (around R, aperture from roughness),
// as the fraction of the smaller cone covered, from the angles between them.
float hm_cone_overlap(float vis, float spec, float d) {
    precise float small = max(min(vis, spec), 1e-4);
    precise float t = (vis + spec - d) / (2.0 * small);
    return smoothstep(0.0, 1.0, clamp(t, 0.0, 1.0));
}

// Two corrections (issue 14, defect 6: grazing reflections on mirror-smooth surfaces were
// black): the overlap is relative to the unoccluded hemisphere (AO 1, a 90-degree cone),
// because the horizon's own cut-off is already in the BRDF's split-sum terms, so AO 1 gives 1;
// and a lobe outside the visibility cone still sees the open fraction AO measures, as if the
// occluders were spread evenly (the cone is a model, exact only for one occluder ring), so the
// result lies in [ao, 1] and never reaches 0 unless AO does.
float hm_specular_occlusion_gtso(vec3 bent, vec3 R, float ao, float roughness) {
    precise float vis = hm_acos(sqrt(clamp(1.0 - ao, 0.0, 1.0)));   // visibility cone half-angle
    float a = hm_alpha(roughness);
    precise float spec = hm_acos(exp2(-3.32193 * a * a));             // specular cone half-angle
    precise float d = hm_acos(clamp(hm_dot(bent, R), -1.0, 1.0));
    float open = hm_cone_overlap(HM_PI * 0.5, spec, d);
    float ratio = open > 1e-4 ? clamp(hm_cone_overlap(vis, spec, d) / open, 0.0, 1.0) : 1.0;
    return hm_mixf(clamp(ao, 0.0, 1.0), 1.0, ratio);
}

#endif
