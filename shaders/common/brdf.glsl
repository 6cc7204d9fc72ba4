// Cook-Torrance microfacet BRDF: GGX distribution, height-correlated Smith visibility,
// Schlick Fresnel. Pure functions: callers pass dot products and material parameters.
// Clamps (docs/numerics.md): roughness >= HM_MIN_ROUGHNESS so D stays finite at roughness 0
// (a textbook GGX divides 0 by 0 at NdotH = 1); NdotV >= HM_MIN_NDOTV so grazing views do not
// blow up the visibility term.
#ifndef HM_BRDF_GLSL
#define HM_BRDF_GLSL

#include "parity.glsl"

#define HM_PI 3.14159265358979
#define HM_MIN_ROUGHNESS 0.045
#define HM_MIN_NDOTV 1e-4

// Perceptual roughness -> alpha, clamped.
float hm_alpha(float perceptual_roughness) {
    float r = clamp(perceptual_roughness, HM_MIN_ROUGHNESS, 1.0);
    return r * r;
}

float D_GGX(float NdotH, float a) {
    precise float a2 = a * a;
    // d = 1 - NdotH^2 (1 - a^2), formed as (1 - NdotH)(1 + NdotH) + NdotH^2 a^2: the textbook
    // fma(NdotH^2, a^2 - 1, 1) cancels near NdotH = 1 (d -> a^2 ~ 4e-6 at the minimum roughness)
    // and was 0.6% off at the peak; this form is within a few ulp (docs/numerics.md).
    precise float one_minus = (1.0 - NdotH) * (1.0 + NdotH);
    precise float d = fma(NdotH * NdotH, a2, one_minus);
    return a2 / (HM_PI * d * d);
}

// Height-correlated Smith G2 divided by (4 NdotL NdotV) (Heitz 2014).
float V_SmithGGXCorrelated(float NdotV, float NdotL, float a) {
    precise float a2 = a * a;
    precise float ggxv = NdotL * sqrt(fma(NdotV * NdotV, 1.0 - a2, a2));
    precise float ggxl = NdotV * sqrt(fma(NdotL * NdotL, 1.0 - a2, a2));
    precise float denom = ggxv + ggxl;
    return denom > 0.0 ? 0.5 / denom : 0.0;
}

vec3 F_Schlick(vec3 f0, float VdotH) {
    float f = pow(clamp(1.0 - VdotH, 0.0, 1.0), 5.0);
    precise vec3 r = fma(vec3(1.0) - f0, vec3(f), f0);
    return r;
}

float Fd_Lambert() { return 1.0 / HM_PI; }

// glTF 2.0 (Appendix B): a dielectric's f0 for IOR 1.5, and its scalar Schlick Fresnel, which
// weights the diffuse lobe: dielectric_brdf = mix(diffuse, specular, F).
#define HM_DIELECTRIC_F0 0.04
float F_Schlick_dielectric(float VdotH) {
    float f = pow(clamp(1.0 - VdotH, 0.0, 1.0), 5.0);
    precise float r = fma(1.0 - HM_DIELECTRIC_F0, f, HM_DIELECTRIC_F0);
    return r;
}

// Multiple-scattering energy compensation (as in Filament): a single-scatter GGX lobe returns
// E(NdotV, alpha) = dfg.x + dfg.y of the energy (the split-sum LUT's scale and bias for f0 = 1);
// scaling the lobe by 1 + f0 (1 / E - 1) makes a white metal return all of it. The same factor
// multiplies direct and image-based specular light.
vec3 hm_energy_compensation(vec3 f0, vec2 dfg) {
    precise float e = max(dfg.x + dfg.y, 1e-3);
    precise vec3 r = fma(f0, vec3(1.0 / e - 1.0), vec3(1.0));
    return r;
}

// RenderSettings::multiscatter_fdez_aguera (the Khronos Sample Viewer's choice): Fdez-Aguera's
// (2019) multiple-scattering term as a factor of the single-scattering split sum,
// 1 + E_ms F_avg / (1 - F_avg E_ms), E_ms = 1 - E, F_avg = f0 + (1 - f0) / 21.
vec3 hm_energy_compensation_fdez_aguera(vec3 f0, vec2 dfg) {
    precise float ems = 1.0 - (dfg.x + dfg.y);
    precise vec3 favg = f0 + (vec3(1.0) - f0) * (1.0 / 21.0);
    precise vec3 r = vec3(1.0) + favg * ems / (vec3(1.0) - favg * ems);
    return r;
}

// Directional albedo of the (compensated) specular lobe for f0: the energy it reflects toward
// the viewer under uniform light; 1 minus the dielectric's value is what its diffuse lobe gets.
vec3 hm_specular_albedo(vec3 f0, vec2 dfg, vec3 compensation) {
    precise vec3 r = fma(f0, vec3(dfg.x), vec3(dfg.y)) * compensation;
    return r;
}

// Specular lobe D * V * F for one light; the caller multiplies by NdotL and radiance.
vec3 hm_specular_brdf(float NdotV, float NdotL, float NdotH, float VdotH, float a, vec3 f0) {
    return D_GGX(NdotH, a) * V_SmithGGXCorrelated(NdotV, NdotL, a) * F_Schlick(f0, VdotH);
}

#endif
