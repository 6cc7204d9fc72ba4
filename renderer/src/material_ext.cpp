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
              kMatExtIridescence == scene::MaterialExtensions::kIridescence && kMatExtAnisotropy == scene::MaterialExtensions::kAnisotropy);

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
                       .textures = 0,
                       ._pad0 = 0});
    }
    return out;
}

std::vector<std::byte> material_ext_buffer_data(const std::vector<scene::Material>& mats) {
    const std::vector<GPUMaterialExt> records = gpu_material_exts(mats);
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
                                                                  {kMatExtAnisotropy, "anisotropy"}};
    std::string out;
    for (const auto& [bit, name] : kNames)
        if (bits & bit) out += (out.empty() ? "" : ", ") + std::string(name);
    return out;
}

}  // namespace hm::renderer
