// The ratified KHR_materials_* lobes both the forward pass (its HM_MATERIAL_EXT variant) and the
// tests evaluate: IOR and specular (dielectric f0 / f90), clearcoat (a GGX layer over the base,
// Fresnel-weighted by the view angle to its normal), sheen (Charlie distribution and visibility
// with the albedo scaling of the base), diffuse transmission (a Lambertian BTDF mixed into the
// dielectric's diffuse) and unlit. Pure functions of dot products and factors;
// the material record GPUMaterialExt (C++: renderer/foundations/include/hm/renderer/gpu_data.h, checked by
// tests/renderer/layout_test.cpp) and its buffer are declared only when HM_MATERIAL_EXT is set.
// Equations: the extensions' README texts (KhronosGroup/glTF, extensions/2.0/Khronos); the
// choices they leave open are in docs/material-extensions.md.
#ifndef HM_MATERIAL_EXT_GLSL
#define HM_MATERIAL_EXT_GLSL

#include "brdf.glsl"

// GPUMaterialExt.flags: which lobes a material turns on.
#define MATEXT_IOR (1u << 0)
#define MATEXT_SPECULAR (1u << 1)
#define MATEXT_UNLIT (1u << 2)
#define MATEXT_CLEARCOAT (1u << 3)
#define MATEXT_SHEEN (1u << 4)
#define MATEXT_TRANSMISSION (1u << 5)
#define MATEXT_VOLUME (1u << 6)
#define MATEXT_DISPERSION (1u << 7)
#define MATEXT_IRIDESCENCE (1u << 8)
#define MATEXT_ANISOTROPY (1u << 9)
#define MATEXT_DIFFUSE_TRANSMISSION (1u << 10)
#define MATEXT_VOLUME_SCATTER (1u << 11)

// A lobe test: the material record's flags (or a subset of its bits, `bits`) against the lobes the
// shader may evaluate, HM_EXT_LOBES. The forward pass's extension variants make it a
// specialisation constant that a pipeline sets to its batch's material flags (forward.frag,
// ForwardPass::build), so a lobe the material does not use is constant-false and its code never
// reaches the driver's register allocator (issue 34: unlit cost 1.34x the core pass on an H200,
// clearcoat 1.44x, before the lobes were specialised). Everything else (the path tracer, tests)
// takes every lobe. Exact while the record's flags are a subset of HM_EXT_LOBES.
#ifndef HM_EXT_LOBES
#define HM_EXT_LOBES 0xFFFFFFFFu
#endif
#define HM_EXT_HAS(flags, bits) ((HM_EXT_LOBES & (bits)) != 0u && ((flags) & (bits)) != 0u)

// Sheen roughness is clamped like the base roughness: the Charlie distribution's exponent
// 1 / alpha_g grows without bound at 0 (docs/material-extensions.md).
#define HM_MIN_SHEEN_ROUGHNESS 0.07
#define HM_CLEARCOAT_F0 0.04  // the layer's fixed IOR 1.5

struct GPUMaterialExt {           // 176 bytes, std430
    vec4 specular_color;          // rgb: specularColorFactor, a: specularFactor
    vec4 sheen;                   // rgb: sheenColorFactor, a: sheenRoughnessFactor
    float ior;
    float clearcoat;
    float clearcoat_roughness;
    uint flags;                   // MATEXT_*
    vec4 attenuation;             // rgb: attenuationColor, a: attenuationDistance (0: infinite)
    float transmission;           // transmissionFactor
    float thickness;              // thicknessFactor (object space)
    float dispersion;             // 20 / Abbe number
    float iridescence;            // iridescenceFactor
    float iridescence_ior;
    float iridescence_thickness_min;  // nanometres
    float iridescence_thickness_max;
    float anisotropy;             // anisotropyStrength
    vec2 anisotropy_direction;    // (cos, sin) of anisotropyRotation in the tangent frame
    uint textures;                // which extension textures the material samples
    uint _pad0;
    vec4 diffuse_transmission;    // rgb: diffuseTransmissionColorFactor, a: diffuseTransmissionFactor
    vec4 scatter;                 // rgb: multiscatterColorFactor (KHR_materials_volume_scatter), a: scatterAnisotropy
    uvec4 texture_slots[2];       // the bindless path: texture slot t's array element, 16-bit half t % 2 of word t / 2 (0 on groups)
};

// KHR_materials_ior: f0 of a dielectric of this IOR in air; ior 0 reads as f0 = 1.
float hm_ior_f0(float ior) {
    precise float r = (ior - 1.0) / (ior + 1.0);
    return ior == 0.0 ? 1.0 : r * r;
}

// KHR_materials_specular: the dielectric's Fresnel at normal (f0, rgb) and grazing (f90)
// incidence; the product of colour and IOR reflectance is clamped to 1 before the factor.
vec3 hm_dielectric_f0(float ior, vec3 specular_color, float specular) {
    return min(vec3(hm_ior_f0(ior)) * specular_color, vec3(1.0)) * specular;
}

vec3 hm_fresnel_f90(vec3 f0, float f90, float VdotH) {
    float w = pow(clamp(1.0 - VdotH, 0.0, 1.0), 5.0);
    precise vec3 r = fma(vec3(f90) - f0, vec3(w), f0);
    return r;
}

float hm_max3(vec3 v) { return max(v.x, max(v.y, v.z)); }

// KHR_materials_clearcoat: the layer's weight clearcoat * Fresnel(NcdotV) at IOR 1.5.
float hm_clearcoat_weight(float clearcoat, float NcdotV) {
    float w = pow(clamp(1.0 - abs(NcdotV), 0.0, 1.0), 5.0);
    return clearcoat * fma(1.0 - HM_CLEARCOAT_F0, w, HM_CLEARCOAT_F0);
}

// The layer's lobe D * V (no Fresnel: it is in the layer weight); the caller multiplies by NcdotL.
float hm_clearcoat_brdf(float NcdotV, float NcdotL, float NcdotH, float clearcoat_roughness) {
    float a = hm_alpha(clearcoat_roughness);
    return D_GGX(NcdotH, a) * V_SmithGGXCorrelated(NcdotV, NcdotL, a);
}

// KHR_materials_sheen: alpha_g = roughness^2 (clamped as above).
float hm_sheen_alpha(float sheen_roughness) {
    float r = clamp(sheen_roughness, HM_MIN_SHEEN_ROUGHNESS, 1.0);
    return r * r;
}

float D_Charlie(float NdotH, float alpha_g) {
    float inv_r = 1.0 / alpha_g;
    float sin2h = max(1.0 - NdotH * NdotH, 0.0);
    return (2.0 + inv_r) * pow(sin2h, 0.5 * inv_r) / (2.0 * HM_PI);
}

// The Conty-Kulla fit of the visibility's lambda, interpolated by (1 - alpha_g)^2.
float hm_sheen_l(float x, float alpha_g) {
    float t = (1.0 - alpha_g) * (1.0 - alpha_g);
    float a = mix(21.5473, 25.3245, t);
    float b = mix(3.82987, 3.32435, t);
    float c = mix(0.19823, 0.16801, t);
    float d = mix(-1.97760, -1.27393, t);
    float e = mix(-4.32054, -4.85967, t);
    return a / (1.0 + b * pow(x, c)) + d * x + e;
}

float hm_sheen_lambda(float cos_theta, float alpha_g) {
    return abs(cos_theta) < 0.5 ? exp(hm_sheen_l(cos_theta, alpha_g))
                                : exp(2.0 * hm_sheen_l(0.5, alpha_g) - hm_sheen_l(1.0 - cos_theta, alpha_g));
}

float V_Charlie(float NdotV, float NdotL, float alpha_g) {
    return 1.0 / ((1.0 + hm_sheen_lambda(NdotV, alpha_g) + hm_sheen_lambda(NdotL, alpha_g)) * (4.0 * NdotV * NdotL));
}

// Sheen lobe D * V for colour 1; the caller multiplies by the sheen colour and NdotL.
float hm_sheen_brdf(float NdotV, float NdotL, float NdotH, float sheen_roughness) {
    float ag = hm_sheen_alpha(sheen_roughness);
    return D_Charlie(NdotH, ag) * V_Charlie(NdotV, NdotL, ag);
}

// KHR_materials_iridescence: the thin-film Fresnel of Belcour & Barla (2017) in the form the
// extension text gives (Schlick at both interfaces, phase shifts 0 or pi, the first two orders
// of the Airy series with the spectral sensitivity as Gaussians in XYZ), at the angle
// cos_theta1 to the microfacet. Thickness in nanometres; the result is linear Rec. 709 (the
// renderer's linear sRGB primaries), so the text's XYZ -> Rec. 709 matrix is the whole fold.
// The base's IOR is inferred from its f0 (clamped to [0, 0.9999]: 1 has no finite IOR).
#define HM_IRIDESCENCE_MAX_F0 0.9999
const mat3 HM_XYZ_TO_REC709 = mat3(3.2404542, -0.9692660, 0.0556434, -1.5371385, 1.8760108, -0.2040259, -0.4985314, 0.0415560, 1.0572252);

float hm_ior_to_f0(float transmitted_ior, float incident_ior) {
    float r = (transmitted_ior - incident_ior) / (transmitted_ior + incident_ior);
    return r * r;
}

vec3 hm_ior_to_f0(vec3 transmitted_ior, float incident_ior) {
    vec3 r = (transmitted_ior - vec3(incident_ior)) / (transmitted_ior + vec3(incident_ior));
    return r * r;
}

vec3 hm_f0_to_ior(vec3 f0) {
    vec3 s = sqrt(clamp(f0, vec3(0.0), vec3(HM_IRIDESCENCE_MAX_F0)));
    return (vec3(1.0) + s) / (vec3(1.0) - s);
}

// cos(2 pi cycles + shift), its argument reduced to [0, pi / 2] and the cosine a Taylor
// polynomial to x^12 (error < 1e-8 there): the film's phases reach ~30 rad, and the GPU's cos
// is specified only to 2^-11 within [-pi, pi] (SwiftShader's was 1.8e-4 off at 0.13 rad),
// which the sensitivity's matrix would multiply by up to 5.
vec3 hm_cos_cycles(vec3 cycles, vec3 shift) {
    vec3 c = cycles + shift * (0.5 / HM_PI);
    vec3 h = abs(c - round(c));  // [0, 0.5]: the same cosine
    bvec3 far = greaterThan(h, vec3(0.25));
    vec3 x = (2.0 * HM_PI) * mix(h, vec3(0.5) - h, far);
    vec3 x2 = x * x;
    vec3 p = fma(x2, vec3(1.0 / 479001600.0), vec3(-1.0 / 3628800.0));
    p = fma(p, x2, vec3(1.0 / 40320.0));
    p = fma(p, x2, vec3(-1.0 / 720.0));
    p = fma(p, x2, vec3(1.0 / 24.0));
    p = fma(p, x2, vec3(-0.5));
    p = fma(p, x2, vec3(1.0));
    return mix(p, -p, far);
}

// The sensitivity of the XYZ matching functions to an optical path difference `opd_nm` with
// a phase `shift`, in linear Rec. 709. The Gaussians' centres (1/m) are applied to the phase
// 2 pi OPD as cycles, so the cosine sees a reduced argument.
vec3 hm_iridescence_sensitivity(float opd_nm, vec3 shift) {
    float phase = (2.0 * HM_PI * 1.0e-9) * opd_nm;
    const vec3 val = vec3(5.4856e-13, 4.4201e-13, 5.2481e-13);
    const vec3 pos = vec3(1.6810e+06, 1.7953e+06, 2.2084e+06);
    const vec3 var = vec3(4.3278e+09, 9.3046e+09, 6.6121e+09);
    vec3 cycles = pos * (opd_nm * 1.0e-9);  // pos * phase / (2 pi)
    vec3 xyz = val * sqrt(2.0 * HM_PI * var) * hm_cos_cycles(cycles, shift) * exp(-(phase * phase) * var);
    float x2 = 9.7470e-14 * sqrt(2.0 * HM_PI * 4.5282e+09) * exp(-4.5282e+09 * (phase * phase));
    xyz.x += x2 * hm_cos_cycles(vec3(2.2399e+06 * opd_nm * 1.0e-9), vec3(shift.x)).x;
    return HM_XYZ_TO_REC709 * (xyz / 1.0685e-7);
}

vec3 hm_iridescent_fresnel(float outside_ior, float film_ior, vec3 base_f0, float thickness_nm, float cos_theta1) {
    float c1 = clamp(cos_theta1, 0.0, 1.0);
    float r = outside_ior / film_ior;
    float cos2_sq = 1.0 - r * r * (1.0 - c1 * c1);
    if (cos2_sq < 0.0) return vec3(1.0);  // total internal reflection in the film
    float c2 = sqrt(cos2_sq);
    // Outside -> film.
    float R12 = hm_fresnel_f90(vec3(hm_ior_to_f0(film_ior, outside_ior)), 1.0, c1).x;
    float T121 = 1.0 - R12;
    float phi21 = HM_PI - (film_ior < outside_ior ? HM_PI : 0.0);
    // Film -> base.
    vec3 base_ior = hm_f0_to_ior(base_f0);
    vec3 R23 = hm_fresnel_f90(hm_ior_to_f0(base_ior, film_ior), 1.0, c2);
    vec3 phi23 = mix(vec3(0.0), vec3(HM_PI), lessThan(base_ior, vec3(film_ior)));
    float opd = 2.0 * film_ior * thickness_nm * c2;
    vec3 phi = vec3(phi21) + phi23;
    // The series: the DC term and two pairs of Diracs.
    vec3 R123 = clamp(R12 * R23, vec3(1e-5), vec3(0.9999));
    vec3 r123 = sqrt(R123);
    vec3 Rs = (T121 * T121) * R23 / (vec3(1.0) - R123);
    vec3 I = vec3(R12) + Rs;
    vec3 Cm = Rs - vec3(T121);
    for (int m = 1; m <= 2; ++m) {
        Cm *= r123;
        I += Cm * (2.0 * hm_iridescence_sensitivity(float(m) * opd, float(m) * phi));
    }
    return max(I, vec3(0.0));
}

// The film's thickness from the material and the thickness texture's G (1 without a texture).
float hm_iridescence_thickness(GPUMaterialExt e, float thickness_texel) {
    return mix(e.iridescence_thickness_min, e.iridescence_thickness_max, thickness_texel);
}

// The film's weight: iridescenceFactor x the texture's R; a film of thickness 0 is no film
// (the approximation above does not reduce to the base's Fresnel as the thickness goes to 0).
float hm_iridescence_weight(float factor_x_texel, float thickness_nm) { return thickness_nm > 0.0 ? factor_x_texel : 0.0; }

// Schlick's F0 that reproduces the Fresnel value f at this angle (for the split sum).
vec3 hm_schlick_to_f0(vec3 f, float f90, float cos_theta) {
    float x = clamp(1.0 - cos_theta, 0.0, 1.0);
    float x5 = min(x * x * x * x * x, 0.9999);
    return max((f - vec3(f90 * x5)) / (1.0 - x5), vec3(0.0));
}

// KHR_materials_anisotropy: GGX with alpha_t along the anisotropy direction t, alpha_b along b
// (Burley's distribution), and its height-correlated Smith visibility (Heitz 2014) divided by
// 4 NdotL NdotV. With alpha_t = alpha_b both are the isotropic D_GGX and V_SmithGGXCorrelated.
float hm_anisotropy_alpha_t(float a, float strength) { return mix(a, 1.0, strength * strength); }

float D_GGX_anisotropic(float NdotH, float TdotH, float BdotH, float at, float ab) {
    float a2 = at * ab;
    vec3 f = vec3(ab * TdotH, at * BdotH, a2 * NdotH);
    float w2 = a2 / hm_dot(f, f);
    return a2 * w2 * w2 / HM_PI;
}

float V_GGX_anisotropic(float NdotV, float NdotL, float TdotV, float BdotV, float TdotL, float BdotL, float at, float ab) {
    float ggxv = NdotL * length(vec3(at * TdotV, ab * BdotV, NdotV));
    float ggxl = NdotV * length(vec3(at * TdotL, ab * BdotL, NdotL));
    float denom = ggxv + ggxl;
    return denom > 0.0 ? 0.5 / denom : 0.0;
}

// The anisotropy direction in tangent space from the texture's RG (in [0, 1]; (1, 0.5)
// without a texture: +X), rotated by anisotropyRotation given as (cos, sin).
vec2 hm_anisotropy_direction(vec2 rotation_cs, vec2 texel_rg) {
    vec2 d = fma(texel_rg, vec2(2.0), vec2(-1.0));
    float len2 = dot(d, d);
    d = len2 > 0.0 ? d * inversesqrt(len2) : vec2(1.0, 0.0);
    return vec2(rotation_cs.x * d.x - rotation_cs.y * d.y, rotation_cs.y * d.x + rotation_cs.x * d.y);
}

// ---- KHR_materials_transmission, _volume, _dispersion (pure functions) --------------------------
// Thin-walled transmission: the specular BTDF of the transmission text's implementation notes,
// specular_btdf = Vis_T * D_T, the GGX lobe "sampled along the line of sight through the
// surface": L (behind the surface, N.L < 0) mirrored through the tangent plane gives the
// transmission half vector H_T = normalize(V - 2 (N.L) N + L).
vec3 hm_transmission_half(vec3 N, vec3 V, vec3 L) {
    precise vec3 m = V + L - N * (2.0 * hm_dot(N, L));
    return hm_normalize(m);
}

// Vis_T: the separable Smith masking-shadowing over 4 |N.L| |N.V| (with the step functions of
// the text: zero where H_T lies on the other side of L or V than N does).
float hm_transmission_vis(float NdotV, float NdotL, float HdotV, float HdotL, float a) {
    if (HdotL * NdotL <= 0.0 || HdotV * NdotV <= 0.0) return 0.0;
    precise float a2 = a * a;
    precise float l = abs(NdotL) + sqrt(fma(1.0 - a2, NdotL * NdotL, a2));
    precise float v = abs(NdotV) + sqrt(fma(1.0 - a2, NdotV * NdotV, a2));
    return 1.0 / (l * v);
}

// specular_btdf(alpha) = Vis_T * D_T (colour 1; the caller applies transmission, base colour,
// 1 - F and |N.L|).
float hm_transmission_btdf(float NdotV, float NdotL, float NdotH, float HdotV, float HdotL, float a) {
    if (NdotH <= 0.0) return 0.0;
    return D_GGX(NdotH, a) * hm_transmission_vis(NdotV, NdotL, HdotV, HdotL, a);
}

// KHR_materials_volume: Beer-Lambert transmittance over a distance d through the medium,
// attenuationColor^(d / attenuationDistance); distance 0 stands for the text's +infinity.
vec3 hm_volume_attenuation(vec3 color, float distance, float d) {
    if (distance <= 0.0) return vec3(1.0);
    return pow(max(color, vec3(0.0)), vec3(d / distance));
}

// KHR_materials_volume_scatter: the single-scatter albedo rho_ss = sigma_s / sigma_t from the
// multi-scatter albedo rho_ms by the text's mapping (Kulla and Conty 2017):
// 1 - (4.09712 + 4.20863 rho_ms - sqrt(9.59217 + 41.6808 rho_ms + 17.7126 rho_ms^2))^2.
vec3 hm_single_scatter_albedo(vec3 ms) {
    vec3 m = clamp(ms, vec3(0.0), vec3(1.0));
    precise vec3 r = vec3(4.09712) + vec3(4.20863) * m - sqrt(vec3(9.59217) + vec3(41.6808) * m + vec3(17.7126) * m * m);
    return clamp(vec3(1.0) - r * r, vec3(0.0), vec3(1.0));
}

// KHR_materials_dispersion: n(lambda) = max(n_d + (n_d - 1) / V_d (523655 / lambda^2 - 1.5168), 1)
// with 1 / V_d = dispersion / 20, at the Fraunhofer C, d and F lines for red, green and blue
// (656.27, 587.56, 486.13 nm; docs/material-extensions.md).
vec3 hm_dispersion_iors(float ior, float dispersion) {
    vec3 lambda = vec3(656.27, 587.56, 486.13);
    vec3 n = vec3(ior) + vec3((ior - 1.0) * dispersion / 20.0) * (vec3(523655.0) / (lambda * lambda) - vec3(1.5168));
    return max(n, vec3(1.0));
}

// The blur of the opaque scene behind a rough transmissive surface: the mip of the copy the
// reference viewers pick (log2 of its size x roughness scaled by the IOR's strength,
// clamp(2 ior - 2, 0, 1), so an IOR-1 surface does not blur); a viewer heuristic, not the text's.
float hm_transmission_lod(float size, float roughness, float ior) {
    return log2(size) * roughness * clamp(ior * 2.0 - 2.0, 0.0, 1.0);
}

#ifdef HM_MATERIAL_EXT
// Indexed by the material index; bound only by the extension variants: the forward pass's
// (set 2, binding 9) and the path tracer's (HM_MATERIAL_EXT_SET / _BINDING before the include).
#ifndef HM_MATERIAL_EXT_SET
#define HM_MATERIAL_EXT_SET 2
#define HM_MATERIAL_EXT_BINDING 9
#endif
layout(set = HM_MATERIAL_EXT_SET, binding = HM_MATERIAL_EXT_BINDING, std430) readonly buffer MaterialExtBuffer {
    float sheen_albedo_table[256];  // HM_SHEEN_ALBEDO
    GPUMaterialExt material_ext[];
};
#define HM_SHEEN_ALBEDO(k) sheen_albedo_table[(k)]
#endif

// The table (16 x 16, row j: sheenRoughness = j / 15, column i: NdotV = i / 15) is data, not
// code: a constant array of 256 entries indexed at run time made lavapipe's shader compile run
// for minutes. The includer defines HM_SHEEN_ALBEDO(k) to read entry k from a buffer
// (kSheenAlbedoTable, renderer/foundations/src/sheen_albedo_table.h, generated by scripts/gen_sheen_albedo.py).

// The functions below need the table: the extension variants and the tests define HM_SHEEN_ALBEDO.
#ifdef HM_SHEEN_ALBEDO
// Directional albedo E(NdotV, sheenRoughness) of the sheen lobe (colour 1), bilinear in the table.
float hm_sheen_albedo(float NdotV, float sheen_roughness) {
    vec2 p = clamp(vec2(NdotV, sheen_roughness), 0.0, 1.0) * 15.0;
    ivec2 i = min(ivec2(p), ivec2(14));
    vec2 f = p - vec2(i);
    int k = i.y * 16 + i.x;
    float lo = mix(HM_SHEEN_ALBEDO(k), HM_SHEEN_ALBEDO(k + 1), f.x);
    float hi = mix(HM_SHEEN_ALBEDO(k + 16), HM_SHEEN_ALBEDO(k + 17), f.x);
    return mix(lo, hi, f.y);
}

// The albedo scaling of the base under the sheen, per light (the spec's full form, with both
// the view and the light direction).
float hm_sheen_scaling(vec3 sheen_color, float NdotV, float NdotL, float sheen_roughness) {
    float m = hm_max3(sheen_color);
    return min(1.0 - m * hm_sheen_albedo(NdotV, sheen_roughness), 1.0 - m * hm_sheen_albedo(NdotL, sheen_roughness));
}

// What one shading point's extension lobes need beside the dot products, set once per point.
struct HmExtSurface {
    GPUMaterialExt ext;
    vec3 base_color;       // linear base colour (metal f0)
    float metallic;
    vec3 dielectric_f0;    // hm_dielectric_f0, or 0.04 without IOR / specular
    float dielectric_f90;  // specularFactor, or 1
    vec3 Nc;               // clearcoat normal
    float cc_weight;       // hm_clearcoat_weight(clearcoat, Nc.V): the coat's share, view-only
    float iridescence;     // the film's weight (hm_iridescence_weight), 0 without a film
    float iridescence_thickness;  // nanometres
    float film_cos_view;          // > 0: the film's angle for every light (N.V, FEATURE_IRIDESCENCE_VIEW), else each light's V.H
    vec3 aniso_t, aniso_b;  // anisotropy frame around the shading normal (t: the stretch direction)
    float anisotropy;       // strength; 0 until hm_ext_anisotropy_frame finds a usable tangent
};

// The film from iridescenceTexture's R and iridescenceThicknessTexture's G (1, 1 without them).
void hm_ext_iridescence(inout HmExtSurface s, float iridescence_texel, float thickness_texel) {
    s.iridescence_thickness = hm_iridescence_thickness(s.ext, thickness_texel);
    s.iridescence = HM_EXT_HAS(s.ext.flags, MATEXT_IRIDESCENCE) ? hm_iridescence_weight(s.ext.iridescence * iridescence_texel, s.iridescence_thickness) : 0.0;
}

HmExtSurface hm_ext_surface(GPUMaterialExt ext, vec3 base_color, float metallic, vec3 Nc, vec3 V) {
    HmExtSurface s;
    s.ext = ext;
    s.base_color = base_color;
    s.metallic = metallic;
    bool spec = HM_EXT_HAS(ext.flags, MATEXT_IOR | MATEXT_SPECULAR);
    s.dielectric_f0 = spec ? hm_dielectric_f0(ext.ior, ext.specular_color.rgb, ext.specular_color.a) : vec3(HM_DIELECTRIC_F0);
    s.dielectric_f90 = spec ? ext.specular_color.a : 1.0;
    s.Nc = Nc;
    s.cc_weight = HM_EXT_HAS(ext.flags, MATEXT_CLEARCOAT) ? hm_clearcoat_weight(ext.clearcoat, max(hm_dot(Nc, V), HM_MIN_NDOTV)) : 0.0;
    hm_ext_iridescence(s, 1.0, 1.0);  // the factors alone (textures: call again with the texels)
    s.film_cos_view = 0.0;
    s.aniso_t = vec3(0.0);
    s.aniso_b = vec3(0.0);
    s.anisotropy = 0.0;
    return s;
}

// The anisotropy frame at a shading point: the vertex tangent (xyz, w = handedness) made
// perpendicular to the shading normal N, the direction (hm_anisotropy_direction of the
// anisotropyTexture's RGB, (1, 0.5, 1) without it) in its (t, b) plane, strength x texel B.
// A degenerate tangent (a mesh without usable tangents) leaves the lobe isotropic.
void hm_ext_anisotropy_frame(inout HmExtSurface s, vec3 N, vec4 tangent, vec3 texel) {
    if (!HM_EXT_HAS(s.ext.flags, MATEXT_ANISOTROPY)) return;
    vec3 t = tangent.xyz - N * hm_dot(N, tangent.xyz);
    float t_len2 = hm_dot(t, t);
    if (t_len2 < 1e-12 || abs(tangent.w) < 0.5) return;
    vec3 T = t * inversesqrt(t_len2);
    vec3 B = hm_cross(N, T) * sign(tangent.w);
    vec2 d = hm_anisotropy_direction(s.ext.anisotropy_direction, texel.rg);
    s.aniso_t = hm_normalize(T * d.x + B * d.y);
    s.aniso_b = hm_cross(N, s.aniso_t);
    s.anisotropy = s.ext.anisotropy * texel.b;
}

// The base's Fresnel with the film mixed in by its weight (dielectric: from its f0; metal:
// from the base colour), at the microfacet angle VdotH (KHR_materials_iridescence: the film
// replaces the base's Fresnel term). Each side is evaluated only where it has weight.
void hm_ext_iridescent_fresnel(HmExtSurface s, float VdotH, inout vec3 F_dielectric, inout vec3 F_metal) {
    if (s.iridescence <= 0.0) return;
    float film_ior = s.ext.iridescence_ior;
    if (s.metallic < 1.0)
        F_dielectric = mix(F_dielectric, hm_iridescent_fresnel(1.0, film_ior, s.dielectric_f0, s.iridescence_thickness, VdotH), s.iridescence);
    if (s.metallic > 0.0) F_metal = mix(F_metal, hm_iridescent_fresnel(1.0, film_ior, s.base_color, s.iridescence_thickness, VdotH), s.iridescence);
}

// The split sum's f0 under image light (docs/material-extensions.md): the film's Fresnel at
// the view angle turned back into a Schlick f0 (as the reference viewers do), mixed in by
// its weight, for the dielectric (f90: its specular weight) and the metal (f90 = 1).
void hm_ext_image_f0(HmExtSurface s, float NdotV, inout vec3 f0_dielectric, inout vec3 f0_metal) {
    if (s.iridescence <= 0.0) return;
    float film_ior = s.ext.iridescence_ior;
    if (s.metallic < 1.0) {
        vec3 F = hm_iridescent_fresnel(1.0, film_ior, s.dielectric_f0, s.iridescence_thickness, NdotV);
        f0_dielectric = mix(f0_dielectric, hm_schlick_to_f0(F, s.dielectric_f90, NdotV), s.iridescence);
    }
    if (s.metallic > 0.0) {
        vec3 F = hm_iridescent_fresnel(1.0, film_ior, s.base_color, s.iridescence_thickness, NdotV);
        f0_metal = mix(f0_metal, hm_schlick_to_f0(F, 1.0, NdotV), s.iridescence);
    }
}

// The base's specular D x V: anisotropic GGX in the (aniso_t, aniso_b, N) frame where the
// material has anisotropy and a frame, else the isotropic lobe.
float hm_ext_specular_dv(HmExtSurface s, vec3 V, vec3 L, vec3 H, float NdotV, float NdotL, float NdotH, float a) {
    if (s.anisotropy <= 0.0) return D_GGX(NdotH, a) * V_SmithGGXCorrelated(NdotV, NdotL, a);
    float at = hm_anisotropy_alpha_t(a, s.anisotropy);
    return D_GGX_anisotropic(NdotH, hm_dot(s.aniso_t, H), hm_dot(s.aniso_b, H), at, a) *
           V_GGX_anisotropic(NdotV, NdotL, hm_dot(s.aniso_t, V), hm_dot(s.aniso_b, V), hm_dot(s.aniso_t, L), hm_dot(s.aniso_b, L), at, a);
}

// The direction the prefiltered environment is read along for the base's specular: the
// anisotropy text's bent normal (the lobe's centre leans toward the stretch direction) where
// the material has anisotropy, else the mirror direction R.
vec3 hm_ext_reflection(HmExtSurface s, vec3 N, vec3 V, vec3 R, float roughness) {
    if (s.anisotropy <= 0.0) return R;
    vec3 bent = hm_normalize(hm_cross(hm_cross(s.aniso_b, V), s.aniso_b));
    float k = 1.0 - s.anisotropy * (1.0 - roughness);
    k *= k;
    bent = hm_normalize(mix(bent, N, k * k));
    vec3 r = bent * (2.0 * hm_dot(bent, V)) - V;
    return hm_normalize(mix(r, bent, roughness * roughness));
}

// ---- Transmission with the material record (the forward pass's transmission variant) -----------
// Share of the dielectric's base that transmission leaves to the diffuse: mix(diffuse_bsdf,
// specular_btdf * baseColor, transmission) of the transmission text's dielectric_brdf.
float hm_ext_transmission_weight(HmExtSurface s) { return HM_EXT_HAS(s.ext.flags, MATEXT_TRANSMISSION) ? 1.0 - s.ext.transmission : 1.0; }

// KHR_materials_diffuse_transmission: the share of that diffuse base the Lambertian BTDF takes,
// diffuse_bsdf = mix(diffuse_brdf(baseColor), diffuse_btdf(diffuseTransmissionColor), diffuseTransmission).
float hm_ext_diffuse_transmission(HmExtSurface s) {
    return HM_EXT_HAS(s.ext.flags, MATEXT_DIFFUSE_TRANSMISSION) ? s.ext.diffuse_transmission.a : 0.0;
}

// Share of the base's diffuse reflection that remains: (1 - transmission) (1 - diffuseTransmission).
float hm_ext_diffuse_weight(HmExtSurface s) { return hm_ext_transmission_weight(s) * (1.0 - hm_ext_diffuse_transmission(s)); }

// Light from behind the surface (N.L < 0) through the diffuse BTDF (the text's diffuse_btdf,
// colour / pi on the opposite hemisphere): (1 - transmission) x diffuseTransmission x
// (1 - metallic) x diffuseTransmissionColor / pi x (1 - max F(V.H_T)) x |N.L| x light, under the
// layers as the base (the sheen's albedo scaling at |N.L|, 1 - the clearcoat weight). The
// dielectric's Fresnel is the text's fresnel_mix over the base, evaluated at the mirrored light's
// half vector H_T, as for the specular BTDF. Zero without the extension or from the front.
vec3 hm_ext_diffuse_transmission_light(HmExtSurface s, vec3 N, vec3 V, vec3 L, float NdotV, vec3 light) {
    float dt = hm_ext_diffuse_transmission(s);
    if (dt <= 0.0 || HM_EXT_HAS(s.ext.flags, MATEXT_UNLIT)) return vec3(0.0);
    float NdotL = hm_dot(N, L);
    if (NdotL >= 0.0) return vec3(0.0);
    vec3 H = hm_transmission_half(N, V, L);
    vec3 F = hm_fresnel_f90(s.dielectric_f0, s.dielectric_f90, clamp(hm_dot(H, V), 0.0, 1.0));
    float w = hm_ext_transmission_weight(s) * dt * (1.0 - s.metallic) * (1.0 - hm_max3(F)) * (1.0 - s.cc_weight);
    if (HM_EXT_HAS(s.ext.flags, MATEXT_SHEEN)) w *= hm_sheen_scaling(s.ext.sheen.rgb, NdotV, max(-NdotL, HM_MIN_NDOTV), s.ext.sheen.a);
    return s.ext.diffuse_transmission.rgb * (w * Fd_Lambert() * -NdotL) * light;
}

// Light from behind the surface (N.L < 0) through the thin wall: transmission x (1 - metallic) x
// baseColor x (1 - max F(V.H_T)) x specular_btdf x |N.L| x light. Zero without transmission.
vec3 hm_ext_transmission_light(HmExtSurface s, vec3 N, vec3 V, vec3 L, float NdotV, float a, vec3 light) {
    if (!HM_EXT_HAS(s.ext.flags, MATEXT_TRANSMISSION) || HM_EXT_HAS(s.ext.flags, MATEXT_UNLIT)) return vec3(0.0);
    float NdotL = hm_dot(N, L);
    if (NdotL >= 0.0) return vec3(0.0);
    vec3 H = hm_transmission_half(N, V, L);
    float NdotH = hm_dot(N, H), HdotV = hm_dot(H, V), HdotL = hm_dot(H, L);
    vec3 F = hm_fresnel_f90(s.dielectric_f0, s.dielectric_f90, clamp(HdotV, 0.0, 1.0));
    float btdf = hm_transmission_btdf(NdotV, NdotL, NdotH, HdotV, HdotL, a);
    return (s.ext.transmission * (1.0 - s.metallic) * (1.0 - hm_max3(F)) * btdf * abs(NdotL)) * s.base_color * light;
}

// The layered BRDF for one light direction (glTF Appendix B base with the IOR / specular
// Fresnel, scaled under the sheen, the whole under the clearcoat), times `light` and the
// cosine, added to `diffuse` and `specular` (the layers count as specular). `a`: the base's
// GGX alpha; `diffuse_color`: base colour x (1 - metallic); `compensation`: multiple-scattering
// factor of the base's specular (1 for the specification's single-scattering BRDF).
void hm_ext_light(HmExtSurface s, vec3 N, vec3 V, vec3 L, float NdotV, float NdotL, float a, vec3 diffuse_color, vec3 compensation, vec3 light,
                  inout vec3 diffuse, inout vec3 specular) {
    if (HM_EXT_HAS(s.ext.flags, MATEXT_UNLIT)) return;
    vec3 H = hm_normalize(V + L);
    float NdotH = clamp(hm_dot(N, H), 0.0, 1.0);
    float VdotH = clamp(hm_dot(V, H), 0.0, 1.0);
    vec3 radiance = light * NdotL;
    // The dielectric's Fresnel runs from f0 to f90 and weights its diffuse by 1 - max(F); the
    // metal's is Schlick from the base colour to 1.
    vec3 F_d = hm_fresnel_f90(s.dielectric_f0, s.dielectric_f90, VdotH);
    vec3 F_m = F_Schlick(s.base_color, VdotH);
    hm_ext_iridescent_fresnel(s, s.film_cos_view > 0.0 ? s.film_cos_view : VdotH, F_d, F_m);
    vec3 F = mix(F_d, F_m, s.metallic);
    vec3 base_diffuse = diffuse_color * ((1.0 - hm_max3(F_d)) * Fd_Lambert()) * radiance;
    base_diffuse *= hm_ext_diffuse_weight(s);  // KHR_materials_transmission, _diffuse_transmission
    vec3 base_specular = hm_ext_specular_dv(s, V, L, H, NdotV, NdotL, NdotH, a) * F * compensation * radiance;
    vec3 layers = vec3(0.0);
    if (HM_EXT_HAS(s.ext.flags, MATEXT_SHEEN)) {
        float scale = hm_sheen_scaling(s.ext.sheen.rgb, NdotV, NdotL, s.ext.sheen.a);
        base_diffuse *= scale;
        base_specular *= scale;
        layers += s.ext.sheen.rgb * hm_sheen_brdf(NdotV, NdotL, NdotH, s.ext.sheen.a) * radiance;
    }
    float base_weight = 1.0 - s.cc_weight;  // the coat lies over base and sheen
    layers *= base_weight;
    if (HM_EXT_HAS(s.ext.flags, MATEXT_CLEARCOAT)) {
        float NcdotL = hm_dot(s.Nc, L);
        if (NcdotL > 0.0) {
            float NcdotV = max(hm_dot(s.Nc, V), HM_MIN_NDOTV);
            float NcdotH = clamp(hm_dot(s.Nc, H), 0.0, 1.0);
            layers += s.cc_weight * hm_clearcoat_brdf(NcdotV, NcdotL, NcdotH, s.ext.clearcoat_roughness) * light * NcdotL;
        }
    }
    diffuse += base_diffuse * base_weight;
    specular += base_specular * base_weight + layers;
}


#endif  // HM_SHEEN_ALBEDO

#endif
