// Image-based lighting bake: an environment (equirectangular HDR) becomes
//   - a cube map with a mip chain (CPU: exact resampling, identical on every backend),
//   - 9 SH irradiance coefficients (CPU projection, cosine lobe folded in),
//   - a GGX-prefiltered cube, one roughness per mip (compute: ibl_prefilter.comp),
// and, independent of the environment, the split-sum BRDF LUT (compute: ibl_brdf_lut.comp).
// Bakes are cached on disk keyed by the content hash of the input and the settings.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include <glm/glm.hpp>

#include "hm/renderer/settings.h"
#include "hm/renderer/shader_library.h"
#include "hm/rhi/device.h"
#include "hm/scene/scene.h"

namespace hm::renderer {

struct IblEnvironment {
    std::unique_ptr<rhi::Texture> cube;         // RGBA32F, mips
    std::unique_ptr<rhi::Texture> prefiltered;  // RGBA16F, mips = roughness 0..1
    std::array<glm::vec4, 9> sh{};
    uint32_t prefiltered_mips = 0;
    double bake_ms = 0.0;
    bool from_cache = false;
};

using ProgressFn = std::function<void(const std::string&)>;

// `cache_dir` empty: no disk cache.
IblEnvironment bake_environment(rhi::Device& device, ShaderLibrary& shaders, const scene::Environment& env, const IblSettings& settings,
                                const std::filesystem::path& cache_dir, const ProgressFn& progress = {});

// The BRDF LUT (RG16F, size x size; x = NdotV, y = roughness at texel centres).
std::unique_ptr<rhi::Texture> bake_brdf_lut(rhi::Device& device, ShaderLibrary& shaders, const IblSettings& settings);

// Direction (not normalised) through (s, t) in [-1, 1] of cube face f, in the Vulkan/GL face
// order (+X -X +Y -Y +Z -Z) and orientation (t runs down the rows). V: glm::vec3 or dvec3.
template <class V>
V cube_face_direction(uint32_t f, typename V::value_type s, typename V::value_type t) {
    switch (f) {
        case 0: return {1, -t, -s};
        case 1: return {-1, -t, s};
        case 2: return {s, 1, t};
        case 3: return {s, -1, -t};
        case 4: return {s, -t, 1};
        default: return {-s, -t, -1};
    }
}

// Equirectangular HDR -> cube faces (+X -X +Y -Y +Z -Z), bilinear, on the CPU so every
// backend gets identical texels. face_size texels per side, RGBA32F.
std::vector<std::vector<float>> equirect_to_cube(const scene::Image& equirect, uint32_t face_size);

// CPU helpers (also used by tests).
std::array<glm::vec4, 9> project_sh_irradiance(const std::vector<std::vector<float>>& faces, uint32_t face_size);
// The nine real L2 SH basis functions at the unit direction d, in hm_sh_irradiance's order
// (shaders/common/ibl.glsl), and the clamped cosine's convolution with 1/pi folded in per band
// (A_l / pi: 1, 2/3, 1/4; Ramamoorthi & Hanrahan), which both projections apply.
std::array<double, 9> sh9_basis(const glm::dvec3& d);
inline constexpr double kShIrradianceBand[9] = {1.0, 2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 0.25, 0.25, 0.25, 0.25, 0.25};
std::vector<std::vector<float>> downsample_cube(const std::vector<std::vector<float>>& faces, uint32_t face_size);

}  // namespace hm::renderer
