// The ratified KHR_materials_* lobes both the forward pass (its HM_MATERIAL_EXT variant) and the
// tests evaluate: IOR and specular (dielectric f0 / f90), clearcoat (a GGX layer over the base,
// Fresnel-weighted by the view angle to its normal), sheen (Charlie distribution and visibility
// with the albedo scaling of the base) and unlit. Pure functions of dot products and factors;
// the material record GPUMaterialExt (C++: renderer/include/hm/renderer/gpu_data.h, checked by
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

// Sheen roughness is clamped like the base roughness: the Charlie distribution's exponent
// 1 / alpha_g grows without bound at 0 (docs/material-extensions.md).
#define HM_MIN_SHEEN_ROUGHNESS 0.07
#define HM_CLEARCOAT_F0 0.04  // the layer's fixed IOR 1.5

struct GPUMaterialExt {           // 112 bytes, std430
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
// (kSheenAlbedoTable, renderer/src/sheen_albedo_table.h, generated by scripts/gen_sheen_albedo.py).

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
};

HmExtSurface hm_ext_surface(GPUMaterialExt ext, vec3 base_color, float metallic, vec3 Nc, vec3 V) {
    HmExtSurface s;
    s.ext = ext;
    s.base_color = base_color;
    s.metallic = metallic;
    bool spec = (ext.flags & (MATEXT_IOR | MATEXT_SPECULAR)) != 0u;
    s.dielectric_f0 = spec ? hm_dielectric_f0(ext.ior, ext.specular_color.rgb, ext.specular_color.a) : vec3(HM_DIELECTRIC_F0);
    s.dielectric_f90 = spec ? ext.specular_color.a : 1.0;
    s.Nc = Nc;
    s.cc_weight = (ext.flags & MATEXT_CLEARCOAT) != 0u ? hm_clearcoat_weight(ext.clearcoat, max(hm_dot(Nc, V), HM_MIN_NDOTV)) : 0.0;
    return s;
}

// The layered BRDF for one light direction (glTF Appendix B base with the IOR / specular
// Fresnel, scaled under the sheen, the whole under the clearcoat), times `light` and the
// cosine, added to `diffuse` and `specular` (the layers count as specular). `a`: the base's
// GGX alpha; `diffuse_color`: base colour x (1 - metallic); `compensation`: multiple-scattering
// factor of the base's specular (1 for the specification's single-scattering BRDF).
void hm_ext_light(HmExtSurface s, vec3 N, vec3 V, vec3 L, float NdotV, float NdotL, float a, vec3 diffuse_color, vec3 compensation, vec3 light,
                  inout vec3 diffuse, inout vec3 specular) {
    if ((s.ext.flags & MATEXT_UNLIT) != 0u) return;
    vec3 H = hm_normalize(V + L);
    float NdotH = clamp(hm_dot(N, H), 0.0, 1.0);
    float VdotH = clamp(hm_dot(V, H), 0.0, 1.0);
    vec3 radiance = light * NdotL;
    // The dielectric's Fresnel runs from f0 to f90 and weights its diffuse by 1 - max(F); the
    // metal's is Schlick from the base colour to 1.
    vec3 F_d = hm_fresnel_f90(s.dielectric_f0, s.dielectric_f90, VdotH);
    vec3 F = mix(F_d, F_Schlick(s.base_color, VdotH), s.metallic);
    // KHR_materials_transmission: base = mix(diffuse, btdf x baseColor, transmission); the
    // BTDF (the other side of the surface) is the path tracer's (path_trace.comp), this is the
    // diffuse's share.
    float diffuse_share = (s.ext.flags & MATEXT_TRANSMISSION) != 0u ? 1.0 - s.ext.transmission : 1.0;
    vec3 base_diffuse = diffuse_color * ((1.0 - hm_max3(F_d)) * diffuse_share * Fd_Lambert()) * radiance;
    vec3 base_specular = D_GGX(NdotH, a) * V_SmithGGXCorrelated(NdotV, NdotL, a) * F * compensation * radiance;
    vec3 layers = vec3(0.0);
    if ((s.ext.flags & MATEXT_SHEEN) != 0u) {
        float scale = hm_sheen_scaling(s.ext.sheen.rgb, NdotV, NdotL, s.ext.sheen.a);
        base_diffuse *= scale;
        base_specular *= scale;
        layers += s.ext.sheen.rgb * hm_sheen_brdf(NdotV, NdotL, NdotH, s.ext.sheen.a) * radiance;
    }
    float base_weight = 1.0 - s.cc_weight;  // the coat lies over base and sheen
    layers *= base_weight;
    if ((s.ext.flags & MATEXT_CLEARCOAT) != 0u) {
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
