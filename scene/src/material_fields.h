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

}  // namespace hm::scene::detail
