// KHR_materials_* records for the GPU (GPUMaterialExt, shaders/common/material_ext.glsl).
#include <cmath>
#include <cstring>

#include "hm/renderer/gpu_scene.h"
#include "sheen_albedo_table.h"

namespace hm::renderer {

static_assert(sizeof(kSheenAlbedoTable) == kMaterialExtTableBytes);
static_assert(kMatExtIor == scene::MaterialExtensions::kIor && kMatExtSpecular == scene::MaterialExtensions::kSpecular &&
              kMatExtUnlit == scene::MaterialExtensions::kUnlit && kMatExtClearcoat == scene::MaterialExtensions::kClearcoat &&
              kMatExtSheen == scene::MaterialExtensions::kSheen && kMatExtTransmission == scene::MaterialExtensions::kTransmission &&
              kMatExtVolume == scene::MaterialExtensions::kVolume && kMatExtDispersion == scene::MaterialExtensions::kDispersion &&
              kMatExtIridescence == scene::MaterialExtensions::kIridescence &&
              kMatExtAnisotropy == scene::MaterialExtensions::kAnisotropy &&
              kMatExtDiffuseTransmission == scene::MaterialExtensions::kDiffuseTransmission &&
              kMatExtVolumeScatter == scene::MaterialExtensions::kVolumeScatter);

std::array<const scene::TextureRef*, kMaterialExtTextureCount> ext_texture_refs(const scene::MaterialExtensions& e) {
    return {&e.specular_tex,
            &e.specular_color_tex,
            &e.clearcoat_tex,
            &e.clearcoat_roughness_tex,
            &e.clearcoat_normal_tex,
            &e.sheen_color_tex,
            &e.sheen_roughness_tex,
            &e.transmission_tex,
            &e.thickness_tex,
            &e.iridescence_tex,
            &e.iridescence_thickness_tex,
            &e.anisotropy_tex,
            &e.diffuse_transmission_tex,
            &e.diffuse_transmission_color_tex,
            &e.multiscatter_color_tex};
}

uint32_t ext_texture_bits(const scene::MaterialExtensions& e) {
    // The extension each slot belongs to: a texture counts only where its extension is on (a
    // clearcoat of factor 0 or a black sheen is off, and so are their textures).
    static constexpr uint32_t kOwner[kMaterialExtTextureCount] = {kMatExtSpecular,
                                                                  kMatExtSpecular,
                                                                  kMatExtClearcoat,
                                                                  kMatExtClearcoat,
                                                                  kMatExtClearcoat,
                                                                  kMatExtSheen,
                                                                  kMatExtSheen,
                                                                  kMatExtTransmission,
                                                                  kMatExtVolume,
                                                                  kMatExtIridescence,
                                                                  kMatExtIridescence,
                                                                  kMatExtAnisotropy,
                                                                  kMatExtDiffuseTransmission,
                                                                  kMatExtDiffuseTransmission,
                                                                  kMatExtVolumeScatter};
    const auto refs = ext_texture_refs(e);
    uint32_t bits = 0;
    for (uint32_t i = 0; i < kMaterialExtTextureCount; ++i)
        if (refs[i]->valid() && (e.used & kOwner[i])) bits |= 1u << i;
    return bits;
}

std::vector<GPUExtTextureTransforms> ext_texture_transforms(const std::vector<scene::Material>& mats) {
    std::vector<GPUExtTextureTransforms> out;
    out.reserve(mats.size());
    for (const auto& m : mats) {
        GPUExtTextureTransforms t{};
        const auto refs = ext_texture_refs(m.ext);
        for (uint32_t i = 0; i < kMaterialExtTextureCount; ++i) {
            const glm::mat3 x = refs[i]->transform.matrix();
            t.rows[2 * i] = glm::vec4(x[0][0], x[1][0], x[2][0], refs[i]->texcoord == 1 ? 1.0f : 0.0f);
            t.rows[2 * i + 1] = glm::vec4(x[0][1], x[1][1], x[2][1], i == kExtTexClearcoatNormal ? m.ext.clearcoat_normal_scale : 0.0f);
        }
        out.push_back(t);
    }
    return out;
}

std::string material_ext_texture_names(uint32_t texture_bits) {
    static constexpr const char* kNames[kMaterialExtTextureCount] = {"specularTexture",
                                                                     "specularColorTexture",
                                                                     "clearcoatTexture",
                                                                     "clearcoatRoughnessTexture",
                                                                     "clearcoatNormalTexture",
                                                                     "sheenColorTexture",
                                                                     "sheenRoughnessTexture",
                                                                     "transmissionTexture",
                                                                     "thicknessTexture",
                                                                     "iridescenceTexture",
                                                                     "iridescenceThicknessTexture",
                                                                     "anisotropyTexture",
                                                                     "diffuseTransmissionTexture",
                                                                     "diffuseTransmissionColorTexture",
                                                                     "multiscatterColorTexture"};
    std::string out;
    for (uint32_t i = 0; i < kMaterialExtTextureCount; ++i)
        if (texture_bits & (1u << i)) out += (out.empty() ? "" : ", ") + std::string(kNames[i]);
    return out;
}

rhi::BindGroupLayoutDesc material_ext_texture_layout_desc(bool bindless) {
    rhi::BindGroupLayoutDesc d{.name = bindless ? "material extension texture transforms (set 3, bindless)"
                                                : "material extension textures (set 3)"};
    for (uint32_t i = 0; i < kMaterialExtTextureCount && !bindless; ++i)
        d.entries.push_back({.binding = i, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageFragment});
    d.entries.push_back({.binding = kExtTextureTransformBinding, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageFragment});
    return d;
}

std::vector<GPUMaterialExt> gpu_material_exts(const std::vector<scene::Material>& mats) {
    std::vector<GPUMaterialExt> out;
    out.reserve(mats.size());
    for (const auto& m : mats) {
        const scene::MaterialExtensions& e = m.ext;
        out.push_back({.specular_color = glm::vec4(e.specular_color, e.specular),
                       .sheen = glm::vec4(e.sheen_color, e.sheen_roughness),
                       .ior = e.ior,
                       .clearcoat = e.clearcoat,
                       .clearcoat_roughness = e.clearcoat_roughness,
                       .flags = e.used,
                       .attenuation = glm::vec4(e.attenuation_color, e.attenuation_distance),
                       .transmission = e.transmission,
                       .thickness = e.thickness,
                       .dispersion = e.dispersion,
                       .iridescence = e.iridescence,
                       .iridescence_ior = e.iridescence_ior,
                       .iridescence_thickness_min = e.iridescence_thickness_min,
                       .iridescence_thickness_max = e.iridescence_thickness_max,
                       .anisotropy = e.anisotropy,
                       .anisotropy_direction = glm::vec2(std::cos(e.anisotropy_rotation), std::sin(e.anisotropy_rotation)),
                       .textures = ext_texture_bits(e),
                       ._pad0 = 0,
                       .diffuse_transmission = glm::vec4(e.diffuse_transmission_color, e.diffuse_transmission),
                       .scatter = glm::vec4(e.multiscatter_color, e.scatter_anisotropy),
                       .texture_slots = {}});
    }
    return out;
}

std::vector<std::byte> material_ext_buffer_data(const std::vector<scene::Material>& mats, std::span<const GPUExtTextureSlots> slots) {
    std::vector<GPUMaterialExt> records = gpu_material_exts(mats);
    for (size_t i = 0; i < records.size() && i < slots.size(); ++i)
        std::memcpy(records[i].texture_slots, slots[i].data(), sizeof(slots[i]));
    std::vector<std::byte> out(kMaterialExtTableBytes + records.size() * sizeof(GPUMaterialExt));
    std::memcpy(out.data(), kSheenAlbedoTable, kMaterialExtTableBytes);
    std::memcpy(out.data() + kMaterialExtTableBytes, records.data(), records.size() * sizeof(GPUMaterialExt));
    return out;
}

std::string material_ext_names(uint32_t bits) {
    static constexpr std::pair<uint32_t, const char*> kNames[] = {{kMatExtIor, "ior"},
                                                                  {kMatExtSpecular, "specular"},
                                                                  {kMatExtUnlit, "unlit"},
                                                                  {kMatExtClearcoat, "clearcoat"},
                                                                  {kMatExtSheen, "sheen"},
                                                                  {kMatExtTransmission, "transmission"},
                                                                  {kMatExtVolume, "volume"},
                                                                  {kMatExtDispersion, "dispersion"},
                                                                  {kMatExtIridescence, "iridescence"},
                                                                  {kMatExtAnisotropy, "anisotropy"},
                                                                  {kMatExtDiffuseTransmission, "diffuse transmission"},
                                                                  {kMatExtVolumeScatter, "volume scatter"}};
    std::string out;
    for (const auto& [bit, name] : kNames)
        if (bits & bit) out += (out.empty() ? "" : ", ") + std::string(name);
    return out;
}

}  // namespace hm::renderer
