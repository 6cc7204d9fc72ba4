// The KHR_materials_* factors KHR_animation_pointer animates (docs/gltf-extensions.md): one
// row per `/materials/i/extensions/<extension>/<key>` property, its component count, the range
// of its schema, the MaterialExtensions bit it turns on (a factor of 0 disables some layers at
// load, which an animated one must not) and where its value lives. Shared by the loader
// (gltf_animation.cpp: resolve, rest value, range of the keys) and evaluate() (animation.cpp).
#pragma once

#include <array>
#include <limits>

#include "hm/scene/scene.h"

namespace hm::scene::detail {

struct MaterialExtField {
    const char* extension;
    const char* key;
    int components;
    float lo, hi;
    uint32_t bit;    // MaterialExtensions::Bit the field belongs to (set at load when animated)
    uint32_t needs;  // bits that must already be set for `bit` to mean anything (a volume: transmission)
    float* (*value)(MaterialExtensions&);
};

inline constexpr float kFieldInf = std::numeric_limits<float>::infinity();
using X = MaterialExtensions;
inline const std::array<MaterialExtField, 22> kMaterialExtFields = {{
    {"KHR_materials_ior", "ior", 1, 1.0f, kFieldInf, X::kIor, 0, [](X& e) { return &e.ior; }},
    {"KHR_materials_specular", "specularFactor", 1, 0.0f, 1.0f, X::kSpecular, 0, [](X& e) { return &e.specular; }},
    {"KHR_materials_specular", "specularColorFactor", 3, 0.0f, kFieldInf, X::kSpecular, 0, [](X& e) { return &e.specular_color.x; }},
    {"KHR_materials_clearcoat", "clearcoatFactor", 1, 0.0f, 1.0f, X::kClearcoat, 0, [](X& e) { return &e.clearcoat; }},
    {"KHR_materials_clearcoat", "clearcoatRoughnessFactor", 1, 0.0f, 1.0f, X::kClearcoat, 0, [](X& e) { return &e.clearcoat_roughness; }},
    {"KHR_materials_sheen", "sheenColorFactor", 3, 0.0f, 1.0f, X::kSheen, 0, [](X& e) { return &e.sheen_color.x; }},
    {"KHR_materials_sheen", "sheenRoughnessFactor", 1, 0.0f, 1.0f, X::kSheen, 0, [](X& e) { return &e.sheen_roughness; }},
    {"KHR_materials_transmission", "transmissionFactor", 1, 0.0f, 1.0f, X::kTransmission, 0, [](X& e) { return &e.transmission; }},
    {"KHR_materials_volume", "thicknessFactor", 1, 0.0f, kFieldInf, X::kVolume, X::kTransmission, [](X& e) { return &e.thickness; }},
    {"KHR_materials_volume", "attenuationDistance", 1, std::numeric_limits<float>::min(), kFieldInf, X::kVolume, X::kTransmission,
     [](X& e) { return &e.attenuation_distance; }},
    {"KHR_materials_volume", "attenuationColor", 3, 0.0f, 1.0f, X::kVolume, X::kTransmission, [](X& e) { return &e.attenuation_color.x; }},
    {"KHR_materials_dispersion", "dispersion", 1, 0.0f, kFieldInf, X::kDispersion, X::kVolume, [](X& e) { return &e.dispersion; }},
    {"KHR_materials_iridescence", "iridescenceFactor", 1, 0.0f, 1.0f, X::kIridescence, 0, [](X& e) { return &e.iridescence; }},
    {"KHR_materials_iridescence", "iridescenceIor", 1, 1.0f, kFieldInf, X::kIridescence, 0, [](X& e) { return &e.iridescence_ior; }},
    {"KHR_materials_iridescence", "iridescenceThicknessMinimum", 1, 0.0f, kFieldInf, X::kIridescence, 0,
     [](X& e) { return &e.iridescence_thickness_min; }},
    {"KHR_materials_iridescence", "iridescenceThicknessMaximum", 1, 0.0f, kFieldInf, X::kIridescence, 0,
     [](X& e) { return &e.iridescence_thickness_max; }},
    {"KHR_materials_anisotropy", "anisotropyStrength", 1, 0.0f, 1.0f, X::kAnisotropy, 0, [](X& e) { return &e.anisotropy; }},
    {"KHR_materials_anisotropy", "anisotropyRotation", 1, -kFieldInf, kFieldInf, X::kAnisotropy, 0,
     [](X& e) { return &e.anisotropy_rotation; }},
    {"KHR_materials_diffuse_transmission", "diffuseTransmissionFactor", 1, 0.0f, 1.0f, X::kDiffuseTransmission, 0,
     [](X& e) { return &e.diffuse_transmission; }},
    {"KHR_materials_diffuse_transmission", "diffuseTransmissionColorFactor", 3, 0.0f, 1.0f, X::kDiffuseTransmission, 0,
     [](X& e) { return &e.diffuse_transmission_color.x; }},
    {"KHR_materials_volume_scatter", "multiscatterColorFactor", 3, 0.0f, 1.0f, X::kVolumeScatter, X::kVolume,
     [](X& e) { return &e.multiscatter_color.x; }},
    {"KHR_materials_volume_scatter", "scatterAnisotropy", 1, -1.0f, 1.0f, X::kVolumeScatter, X::kVolume,
     [](X& e) { return &e.scatter_anisotropy; }},
}};

// The textures whose KHR_texture_transform KHR_animation_pointer animates:
// `/materials/i/<path>/extensions/KHR_texture_transform/offset|rotation|scale`, one row per
// textureInfo the loader reads (the core five, then the KHR_materials_* ones). A pointer's field
// is row * 3 + key (kTransformOffset, kTransformRotation, kTransformScale).
struct MaterialTextureField {
    const char* path;  // the textureInfo's tokens after /materials/i, joined by '/'
    TextureRef* (*ref)(Material&);
};
inline constexpr int kTransformOffset = 0, kTransformRotation = 1, kTransformScale = 2;
using M = Material;
inline const std::array<MaterialTextureField, 21> kMaterialTextureFields = {{
    {"pbrMetallicRoughness/baseColorTexture", [](M& m) { return &m.base_color; }},
    {"pbrMetallicRoughness/metallicRoughnessTexture", [](M& m) { return &m.metallic_roughness; }},
    {"normalTexture", [](M& m) { return &m.normal; }},
    {"occlusionTexture", [](M& m) { return &m.occlusion; }},
    {"emissiveTexture", [](M& m) { return &m.emissive_tex; }},
    {"extensions/KHR_materials_specular/specularTexture", [](M& m) { return &m.ext.specular_tex; }},
    {"extensions/KHR_materials_specular/specularColorTexture", [](M& m) { return &m.ext.specular_color_tex; }},
    {"extensions/KHR_materials_clearcoat/clearcoatTexture", [](M& m) { return &m.ext.clearcoat_tex; }},
    {"extensions/KHR_materials_clearcoat/clearcoatRoughnessTexture", [](M& m) { return &m.ext.clearcoat_roughness_tex; }},
    {"extensions/KHR_materials_clearcoat/clearcoatNormalTexture", [](M& m) { return &m.ext.clearcoat_normal_tex; }},
    {"extensions/KHR_materials_sheen/sheenColorTexture", [](M& m) { return &m.ext.sheen_color_tex; }},
    {"extensions/KHR_materials_sheen/sheenRoughnessTexture", [](M& m) { return &m.ext.sheen_roughness_tex; }},
    {"extensions/KHR_materials_transmission/transmissionTexture", [](M& m) { return &m.ext.transmission_tex; }},
    {"extensions/KHR_materials_volume/thicknessTexture", [](M& m) { return &m.ext.thickness_tex; }},
    {"extensions/KHR_materials_iridescence/iridescenceTexture", [](M& m) { return &m.ext.iridescence_tex; }},
    {"extensions/KHR_materials_iridescence/iridescenceThicknessTexture", [](M& m) { return &m.ext.iridescence_thickness_tex; }},
    {"extensions/KHR_materials_anisotropy/anisotropyTexture", [](M& m) { return &m.ext.anisotropy_tex; }},
    {"extensions/KHR_materials_diffuse_transmission/diffuseTransmissionTexture", [](M& m) { return &m.ext.diffuse_transmission_tex; }},
    {"extensions/KHR_materials_diffuse_transmission/diffuseTransmissionColorTexture",
     [](M& m) { return &m.ext.diffuse_transmission_color_tex; }},
    {"extensions/KHR_materials_volume_scatter/multiscatterColorTexture", [](M& m) { return &m.ext.multiscatter_color_tex; }},
    // KHR_materials_pbrSpecularGlossiness's diffuse texture, converted at load into the base colour.
    {"extensions/KHR_materials_pbrSpecularGlossiness/diffuseTexture", [](M& m) { return &m.base_color; }},
}};

}  // namespace hm::scene::detail
