// The KHR_materials_* extensions' textures, without bindings: the slots, their transform
// record, what each texture gives (HmExtTextureValues, the texts' channels) and how the
// values multiply the GPUMaterialExt record (hm_apply_ext_textures). Included by
// material_ext_textures.glsl (the forward pass's set 3), which says how a slot is sampled.
#ifndef HM_MATERIAL_EXT_TEXTURE_VALUES_GLSL
#define HM_MATERIAL_EXT_TEXTURE_VALUES_GLSL

#include "bindings.glsl"
#include "normal.glsl"
#include "material_ext.glsl"

// Slots: set 3 bindings, GPUMaterialExt.textures bits (1 << slot), GPUExtTextureTransforms rows.
#define EXTTEX_SPECULAR 0u                // A: specularFactor
#define EXTTEX_SPECULAR_COLOR 1u          // sRGB RGB: specularColorFactor
#define EXTTEX_CLEARCOAT 2u               // R: clearcoatFactor
#define EXTTEX_CLEARCOAT_ROUGHNESS 3u     // G: clearcoatRoughnessFactor
#define EXTTEX_CLEARCOAT_NORMAL 4u        // tangent-space normal of the coat (scale: rows[9].w)
#define EXTTEX_SHEEN_COLOR 5u             // sRGB RGB: sheenColorFactor
#define EXTTEX_SHEEN_ROUGHNESS 6u         // A: sheenRoughnessFactor
#define EXTTEX_TRANSMISSION 7u            // R: transmissionFactor
#define EXTTEX_THICKNESS 8u               // G: thicknessFactor
#define EXTTEX_IRIDESCENCE 9u             // R: iridescenceFactor
#define EXTTEX_IRIDESCENCE_THICKNESS 10u  // G: mix of the film's minimum and maximum thickness
#define EXTTEX_ANISOTROPY 11u             // RG: direction in [-1, 1] (tangent frame), B: strength
#define EXTTEX_DIFFUSE_TRANSMISSION 12u        // A: diffuseTransmissionFactor
#define EXTTEX_DIFFUSE_TRANSMISSION_COLOR 13u  // sRGB RGB: diffuseTransmissionColorFactor
#define EXTTEX_MULTISCATTER_COLOR 14u          // sRGB RGB: multiscatterColorFactor (KHR_materials_volume_scatter)
#define EXTTEX_COUNT 15u

// For texture t: rows[2t] = (m00, m01, m02, texcoord), rows[2t+1] = (m10, m11, m12, w) as in
// GPUTextureTransforms; w is 0 except for the clearcoat normal: its scale.
struct GPUExtTextureTransforms {  // 480 bytes
    vec4 rows[30];
};

// What the textures give at this point, as the texts define each product's texture factor
// (1 where the material has no such texture): the record's factors times these are the values
// (hm_apply_ext_textures does it for every one).
struct HmExtTextureValues {
    float specular;               // specularTexture.a
    vec3 specular_color;          // specularColorTexture.rgb (linear)
    float clearcoat;              // clearcoatTexture.r
    float clearcoat_roughness;    // clearcoatRoughnessTexture.g
    bool has_clearcoat_normal;    // clearcoatNormalTexture present
    vec3 clearcoat_normal;        // its tangent-space normal, scaled (hm_decode_normal_rgb)
    vec3 sheen_color;             // sheenColorTexture.rgb (linear)
    float sheen_roughness;        // sheenRoughnessTexture.a
    float transmission;           // transmissionTexture.r
    float thickness;              // thicknessTexture.g
    float iridescence;            // iridescenceTexture.r
    bool has_iridescence_thickness;
    float iridescence_thickness;  // iridescenceThicknessTexture.g (0 = minimum, 1 = maximum)
    vec3 anisotropy;              // anisotropyTexture.rgb: rg direction (0..1 encoded), b strength; (1, 0.5, 1) without
    float diffuse_transmission;        // diffuseTransmissionTexture.a
    vec3 diffuse_transmission_color;   // diffuseTransmissionColorTexture.rgb (linear)
    vec3 multiscatter_color;           // multiscatterColorTexture.rgb (linear)
};

// The record with every factor multiplied by its texture (the texts' products), so the lobes
// (hm_ext_light and those that read the record) need no change:
//   specular x A, specular colour x RGB, clearcoat x R, clearcoat roughness x G, sheen colour x
//   RGB, sheen roughness x A, transmission x R, thickness x G, iridescence x R; the film's
//   thickness mix(min, max, G) in iridescence_thickness_max (the value the text uses, which is
//   the maximum without the texture); anisotropy strength x B and the direction the texture's
//   RG (mapped to [-1, 1], normalized) turned by anisotropyRotation; diffuse transmission x A,
//   its colour x RGB; the multi-scatter colour x RGB.
void hm_apply_ext_textures(inout GPUMaterialExt e, HmExtTextureValues t) {
    e.specular_color = vec4(e.specular_color.rgb * t.specular_color, e.specular_color.a * t.specular);
    e.clearcoat *= t.clearcoat;
    e.clearcoat_roughness *= t.clearcoat_roughness;
    e.sheen = vec4(e.sheen.rgb * t.sheen_color, e.sheen.a * t.sheen_roughness);
    e.transmission *= t.transmission;
    e.thickness *= t.thickness;
    e.iridescence *= t.iridescence;
    if (t.has_iridescence_thickness) e.iridescence_thickness_max = mix(e.iridescence_thickness_min, e.iridescence_thickness_max, t.iridescence_thickness);
    vec2 d = fma(t.anisotropy.rg, vec2(2.0), vec2(-1.0));
    d = dot(d, d) > 0.0 ? normalize(d) : vec2(1.0, 0.0);
    vec2 r = e.anisotropy_direction;  // (cos, sin) of the rotation
    e.anisotropy_direction = vec2(r.x * d.x - r.y * d.y, r.y * d.x + r.x * d.y);
    e.anisotropy *= t.anisotropy.b;
    e.diffuse_transmission = vec4(e.diffuse_transmission.rgb * t.diffuse_transmission_color, e.diffuse_transmission.a * t.diffuse_transmission);
    e.scatter = vec4(e.scatter.rgb * t.multiscatter_color, e.scatter.a);  // the text: factor x texel, at the entry point
}

#endif  // HM_MATERIAL_EXT_TEXTURE_VALUES_GLSL

// The sampling of every slot: compiled where the includer has defined HM_EXT_TEXEL and
// HM_EXT_ROW (it includes this file again after its bindings; the part above is guarded).
#if defined(HM_EXT_TEXEL) && !defined(HM_MATERIAL_EXT_TEXTURE_SAMPLING_GLSL)
#define HM_MATERIAL_EXT_TEXTURE_SAMPLING_GLSL
// The includer defines HM_EXT_TEXEL(tex, slot, fallback): texture
// `slot` (the forward pass's sampler `tex`) of `material` at `uvs`, a vec4; and HM_EXT_ROW(slot,
// k): row k (0, 1) of its GPUExtTextureTransforms entry. The forward pass samples its set-3
// textures (material_ext_textures.glsl); the path tracer would read its texel buffers with
// pt_sample and ignore `tex` (docs/material-extensions.md).
#define HM_EXT_SAMPLE(tex, slot, fallback) ((bits & (1u << (slot))) != 0u ? HM_EXT_TEXEL(tex, slot, fallback) : (fallback))

HmExtTextureValues hm_ext_textures(uint material, uint bits, HmUvInputs uvs) {
    HmExtTextureValues t;
    t.specular = HM_EXT_SAMPLE(ext_specular_tex, EXTTEX_SPECULAR, vec4(1.0)).a;
    t.specular_color = HM_EXT_SAMPLE(ext_specular_color_tex, EXTTEX_SPECULAR_COLOR, vec4(1.0)).rgb;
    t.clearcoat = HM_EXT_SAMPLE(ext_clearcoat_tex, EXTTEX_CLEARCOAT, vec4(1.0)).r;
    t.clearcoat_roughness = HM_EXT_SAMPLE(ext_clearcoat_roughness_tex, EXTTEX_CLEARCOAT_ROUGHNESS, vec4(1.0)).g;
    t.has_clearcoat_normal = (bits & (1u << EXTTEX_CLEARCOAT_NORMAL)) != 0u;
    float cc_scale = HM_EXT_ROW(EXTTEX_CLEARCOAT_NORMAL, 1u).w;
    t.clearcoat_normal = hm_decode_normal_rgb(HM_EXT_SAMPLE(ext_clearcoat_normal_tex, EXTTEX_CLEARCOAT_NORMAL, vec4(0.5, 0.5, 1.0, 1.0)).rgb, cc_scale);
    t.sheen_color = HM_EXT_SAMPLE(ext_sheen_color_tex, EXTTEX_SHEEN_COLOR, vec4(1.0)).rgb;
    t.sheen_roughness = HM_EXT_SAMPLE(ext_sheen_roughness_tex, EXTTEX_SHEEN_ROUGHNESS, vec4(1.0)).a;
    t.transmission = HM_EXT_SAMPLE(ext_transmission_tex, EXTTEX_TRANSMISSION, vec4(1.0)).r;
    t.thickness = HM_EXT_SAMPLE(ext_thickness_tex, EXTTEX_THICKNESS, vec4(1.0)).g;
    t.iridescence = HM_EXT_SAMPLE(ext_iridescence_tex, EXTTEX_IRIDESCENCE, vec4(1.0)).r;
    t.has_iridescence_thickness = (bits & (1u << EXTTEX_IRIDESCENCE_THICKNESS)) != 0u;
    t.iridescence_thickness = HM_EXT_SAMPLE(ext_iridescence_thickness_tex, EXTTEX_IRIDESCENCE_THICKNESS, vec4(1.0)).g;
    t.anisotropy = HM_EXT_SAMPLE(ext_anisotropy_tex, EXTTEX_ANISOTROPY, vec4(1.0, 0.5, 1.0, 1.0)).rgb;
    t.diffuse_transmission = HM_EXT_SAMPLE(ext_diffuse_transmission_tex, EXTTEX_DIFFUSE_TRANSMISSION, vec4(1.0)).a;
    t.diffuse_transmission_color = HM_EXT_SAMPLE(ext_diffuse_transmission_color_tex, EXTTEX_DIFFUSE_TRANSMISSION_COLOR, vec4(1.0)).rgb;
    t.multiscatter_color = HM_EXT_SAMPLE(ext_multiscatter_color_tex, EXTTEX_MULTISCATTER_COLOR, vec4(1.0)).rgb;
    return t;
}

#undef HM_EXT_SAMPLE
#endif
