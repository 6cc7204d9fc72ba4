// C++ mirrors of the GPU structs in shaders/common/bindings.glsl. Each is declared once per
// side, with static_asserts here and a SPIR-V reflection test (tests/renderer) that checks the
// same offsets, so the two can never drift.
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

namespace hm::renderer {

inline constexpr uint32_t kMaxDirectionalLights = 4;
inline constexpr uint32_t kMaxCascades = 4;
// BLEND casters are alpha-tested at this coverage in the shadow map (a shadow is binary there;
// the path-traced reference lets 1 - alpha through instead).
inline constexpr float kBlendShadowCutoff = 0.5f;
// Layers of the punctual shadow map (a spot light takes one, a point light six cube faces).
inline constexpr uint32_t kMaxPunctualShadowLayers = 24;
// Light grid (shaders/common/bindings.glsl HM_LIGHT_TILE): tile side in pixels; each tile owns a
// kLightTile x kLightTile block of the grid texture (count + kLightTileCapacity indices).
inline constexpr uint32_t kLightTile = 16;
inline constexpr uint32_t kLightTileCapacity = kLightTile * kLightTile - 1;

enum class DebugMode : uint32_t {
    None = 0,
    Normals,
    BaseColor,
    Metallic,
    Roughness,
    AO,
    ShadowCascades,
    DiffuseOnly,
    SpecularOnly,
    Emissive,
    UV,
    BentNormals,
    SpecularOcclusion,
    ContactShadows,
    ShadowVisibility,  // the shadow light's visibility (shadow map x contact shadows), 0 facing away: ReferenceView::ShadowVisibility's raster counterpart
    ImageLight,  // the image-based (or constant ambient) light alone, unoccluded: ReferenceView::IblOneBounce's counterpart
};
const char* to_string(DebugMode m);
bool parse_debug_mode(const char* name, DebugMode& out);
// Modes that show material inputs only: they need no light, so no shadow pass.
bool debug_mode_skips_lighting(DebugMode m);

enum FeatureFlags : uint32_t {
    kFeatureShadows = 1u << 0,
    kFeatureIbl = 1u << 1,
    kFeatureAo = 1u << 2,
    kFeatureContactShadows = 1u << 3,
    kFeatureMultiscatter = 1u << 4,  // GGX energy compensation (RenderSettings::multiscatter)
    kFeaturePunctualShadows = 1u << 5,
    kFeatureMultiscatterDirect = 1u << 6,  // the compensation on direct light too (RenderSettings::multiscatter_direct)
    kFeatureIblRoughFresnel = 1u << 7,     // RenderSettings::ibl_rough_fresnel
    kFeatureIridescenceView = 1u << 8,     // RenderSettings::iridescence_view_angle
    kFeatureMsFdezAguera = 1u << 9,        // RenderSettings::multiscatter_fdez_aguera
    kFeatureProbes = 1u << 10,             // RenderSettings::probes: the diffuse ambient and the reflection scale from the probe grid
};

enum MaterialFlags : uint32_t {
    kMaterialDoubleSided = 1u << 0,
    kMaterialAlphaMask = 1u << 1,
    kMaterialHasNormalMap = 1u << 2,
    kMaterialNormalBc5 = 1u << 3,
    // BLEND: not in the depth prepass, so the screen-space AO and contact shadows (which
    // belong to the surface in the depth buffer, behind it) do not apply to it.
    kMaterialAlphaBlend = 1u << 4,
};

// Material texture slots, in the order of set 1's bindings and GPUTextureTransforms rows.
enum MaterialTexture : uint32_t {
    kTexBaseColor = 0,
    kTexNormal,
    kTexMetallicRoughness,
    kTexOcclusion,
    kTexEmissive,
    kMaterialTextureCount
};

struct GPUDirectionalLight {
    glm::vec4 direction_intensity;  // xyz: travel direction (world), w: lux
    glm::vec4 color_shadow;         // rgb: linear colour, w: 1 casts shadows
};
static_assert(sizeof(GPUDirectionalLight) == 32);

struct GPUPunctualLight {
    glm::vec4 position_range;   // xyz: world position, w: range (0 = infinite)
    glm::vec4 direction_type;   // xyz: spot direction (unit, where it points), w: 0 point, 1 spot
    glm::vec4 color_intensity;  // rgb: linear colour, w: candela
    glm::vec4 cone;  // x: angle scale, y: angle offset, z: first shadow layer this frame (-1 none), w: tan(half angle) of its layers
};
static_assert(sizeof(GPUPunctualLight) == 64);
static_assert(offsetof(GPUPunctualLight, cone) == 48);

// std430 mat3 = three vec4 columns.
struct GPUMat3 {
    glm::vec4 cols[3];
};

struct GPUInstanceData {
    glm::mat4 model;
    GPUMat3 normal_matrix;
    uint32_t material_index;
    float det_sign;
    uint32_t flags;  // kInstance* bits
    uint32_t _pad;
};
// A point or line primitive without NORMAL: base colour + emissive, no lighting (glTF 2.0,
// "Point and Line Materials"; scene::Primitive::unlit).
inline constexpr uint32_t kInstanceUnlit = 1u << 0;
static_assert(sizeof(GPUInstanceData) == 128);
static_assert(offsetof(GPUInstanceData, normal_matrix) == 64);
static_assert(offsetof(GPUInstanceData, material_index) == 112);
static_assert(offsetof(GPUInstanceData, det_sign) == 116);

struct GPUMaterialData {
    glm::vec4 base_color_factor;
    glm::vec4 emissive_factor;
    float metallic_factor;
    float roughness_factor;
    float normal_scale;
    float occlusion_strength;
    float alpha_cutoff;
    uint32_t flags;
    uint32_t _pad0, _pad1;
    int32_t base_color_tex, normal_tex, metallic_roughness_tex, occlusion_emissive_tex;
};
static_assert(sizeof(GPUMaterialData) == 80);
static_assert(offsetof(GPUMaterialData, metallic_factor) == 32);
static_assert(offsetof(GPUMaterialData, alpha_cutoff) == 48);
static_assert(offsetof(GPUMaterialData, base_color_tex) == 64);

// KHR_materials_* parameters of one material (shaders/common/material_ext.glsl): a storage
// buffer of its own, indexed by material, created only when a material uses an extension, so
// GPUMaterialData and scenes without extensions are unchanged. Flags: kMatExt* below.
struct GPUMaterialExt {
    glm::vec4 specular_color;  // rgb: specularColorFactor, a: specularFactor
    glm::vec4 sheen;           // rgb: sheenColorFactor, a: sheenRoughnessFactor
    float ior;
    float clearcoat;
    float clearcoat_roughness;
    uint32_t flags;
    glm::vec4 attenuation;  // rgb: attenuationColor, a: attenuationDistance (0: infinite, no attenuation)
    float transmission;     // transmissionFactor
    float thickness;        // thicknessFactor (object space)
    float dispersion;       // 20 / Abbe number
    float iridescence;      // iridescenceFactor
    float iridescence_ior;
    float iridescence_thickness_min;  // nanometres
    float iridescence_thickness_max;
    float anisotropy;                // anisotropyStrength
    glm::vec2 anisotropy_direction;  // (cos, sin) of anisotropyRotation, in the tangent frame
    uint32_t textures;               // which extension textures the material samples: 1 << kExtTex*
    uint32_t _pad0;
    glm::vec4 diffuse_transmission;  // rgb: diffuseTransmissionColorFactor, a: diffuseTransmissionFactor
    glm::vec4 scatter;               // rgb: multiscatterColorFactor (KHR_materials_volume_scatter), a: scatterAnisotropy
    // The bindless path: extension texture slot t's element of the scene's texture array, in the
    // 16-bit half t % 2 of word t / 2 (the words in order over both vectors); 0 on the group path.
    glm::uvec4 texture_slots[2];
};
static_assert(sizeof(GPUMaterialExt) == 176);
static_assert(offsetof(GPUMaterialExt, texture_slots) == 144);
static_assert(offsetof(GPUMaterialExt, sheen) == 16);
static_assert(offsetof(GPUMaterialExt, ior) == 32);
static_assert(offsetof(GPUMaterialExt, flags) == 44);
static_assert(offsetof(GPUMaterialExt, attenuation) == 48);
static_assert(offsetof(GPUMaterialExt, transmission) == 64);
static_assert(offsetof(GPUMaterialExt, iridescence) == 76);
static_assert(offsetof(GPUMaterialExt, anisotropy_direction) == 96);
static_assert(offsetof(GPUMaterialExt, textures) == 104);
static_assert(offsetof(GPUMaterialExt, diffuse_transmission) == 112);
static_assert(offsetof(GPUMaterialExt, scatter) == 128);
// The buffer (MaterialExtBuffer) starts with the 16 x 16 sheen albedo table, then the records.
constexpr size_t kMaterialExtTableBytes = 256 * sizeof(float);
// MATEXT_* of material_ext.glsl; the same bits as scene::MaterialExtensions::Bit.
constexpr uint32_t kMatExtIor = 1u << 0, kMatExtSpecular = 1u << 1, kMatExtUnlit = 1u << 2, kMatExtClearcoat = 1u << 3,
                   kMatExtSheen = 1u << 4, kMatExtTransmission = 1u << 5, kMatExtVolume = 1u << 6, kMatExtDispersion = 1u << 7,
                   kMatExtIridescence = 1u << 8, kMatExtAnisotropy = 1u << 9, kMatExtDiffuseTransmission = 1u << 10,
                   kMatExtVolumeScatter = 1u << 11;

// KHR_texture_transform + texCoord of each material texture: for texture t,
// rows[2t] = (m00, m01, m02, texcoord), rows[2t+1] = (m10, m11, m12, 0).
struct GPUTextureTransforms {
    glm::vec4 rows[2 * kMaterialTextureCount];
};
static_assert(sizeof(GPUTextureTransforms) == 160);

// The KHR_materials_* extensions' textures (shaders/common/material_ext_textures.glsl EXTTEX_*):
// set 3 bindings of forward_ext_tex.frag, GPUMaterialExt::textures bits (1 << slot) and
// GPUExtTextureTransforms rows.
enum MaterialExtTexture : uint32_t {
    kExtTexSpecular = 0,              // A
    kExtTexSpecularColor,             // sRGB RGB
    kExtTexClearcoat,                 // R
    kExtTexClearcoatRoughness,        // G
    kExtTexClearcoatNormal,           // tangent-space normal
    kExtTexSheenColor,                // sRGB RGB
    kExtTexSheenRoughness,            // A
    kExtTexTransmission,              // R
    kExtTexThickness,                 // G
    kExtTexIridescence,               // R
    kExtTexIridescenceThickness,      // G
    kExtTexAnisotropy,                // RG direction, B strength
    kExtTexDiffuseTransmission,       // A
    kExtTexDiffuseTransmissionColor,  // sRGB RGB
    kExtTexMultiscatterColor,         // sRGB RGB (KHR_materials_volume_scatter)
    kMaterialExtTextureCount
};
// Set 3 binding of the transform buffer (after the fifteen textures).
constexpr uint32_t kExtTextureTransformBinding = kMaterialExtTextureCount;

// KHR_texture_transform + texCoord of each extension texture, as GPUTextureTransforms; the
// w of row 2t+1 is 0 except for the clearcoat normal, whose scale it holds.
struct GPUExtTextureTransforms {
    glm::vec4 rows[2 * kMaterialExtTextureCount];
};
static_assert(sizeof(GPUExtTextureTransforms) == 480);

struct GlobalUBO {
    glm::mat4 view;
    glm::mat4 projection;
    glm::mat4 view_projection;
    glm::mat4 inv_view_projection;
    glm::vec4 camera_position;
    glm::vec4 screen_size;
    GPUDirectionalLight lights[kMaxDirectionalLights];
    glm::mat4 cascade_view_projection[kMaxCascades];
    glm::vec4 cascade_splits;
    glm::vec4 cascade_texel_world;
    glm::vec4 shadow_params;  // x: normal offset (texels), y: pcf radius, z: texel size (uv), w: cascade count
    glm::vec4 ambient;
    float exposure;
    uint32_t light_count;
    uint32_t debug_mode;
    uint32_t feature_flags;
    float ibl_rotation;
    float ibl_intensity;
    uint32_t shadow_light;
    uint32_t tonemap_operator;
    glm::vec4 ibl_sh[9];       // irradiance SH (L2), rgb; premultiplied by the cosine lobe
    glm::vec4 ao_params;       // x: specular occlusion (0 Lagarde, 1 GTSO), y: multi-bounce, z: prefiltered max lod
    glm::vec4 contact_params;  // x: steps, y: length, z: thickness
    glm::uvec4 punctual;       // x: punctual light count, y: 1 = light grid valid, z: tiles in x
    glm::vec4
        punctual_shadow_params;  // x: normal offset (texels), y: pcf radius, z: texel size (uv), w: PCF widening of a layer's tan(half angle)
    glm::mat4 punctual_shadow_vp[kMaxPunctualShadowLayers];
};
static_assert(offsetof(GlobalUBO, lights) == 288);
static_assert(offsetof(GlobalUBO, cascade_view_projection) == 416);
static_assert(offsetof(GlobalUBO, cascade_splits) == 672);
static_assert(offsetof(GlobalUBO, exposure) == 736);
static_assert(offsetof(GlobalUBO, tonemap_operator) == 764);
static_assert(offsetof(GlobalUBO, ibl_sh) == 768);
static_assert(offsetof(GlobalUBO, ao_params) == 912);
static_assert(offsetof(GlobalUBO, punctual) == 944);
static_assert(offsetof(GlobalUBO, punctual_shadow_params) == 960);
static_assert(offsetof(GlobalUBO, punctual_shadow_vp) == 976);
static_assert(sizeof(GlobalUBO) == 976 + 64 * kMaxPunctualShadowLayers);

struct ShadowPush {
    uint32_t cascade[4];  // x: cascade (or punctual shadow layer), y: 1 = a punctual shadow layer
};

// Push constants of shaders/path_trace.comp (PtPush there, std140), checked by the layout test.
struct PathTracePush {
    glm::vec4 camera;      // x: pixel spread angle (rad), y: orthographic pixel size (world), z: near distance, w: 1 perspective
    glm::vec4 background;  // rgb: camera rays that leave the scene without a seen environment; a: 0 none, 1 seen, 2 lights only
    uint32_t
        counts[4];  // x: samples every pixel should hold after this dispatch, y: at most this many per invocation, z: view, w: max bounces
    uint32_t env[4];         // x: environment face size, y: environment texels (6 n^2), z: seed, w: 1 = restart accumulation
    glm::vec4 params;        // x: AO radius (ReferenceView::AmbientOcclusion), y: the sentinel loop's trip count (2)
    uint32_t bases[4];       // where the second table of each merged scene buffer starts: triangles, env CDF, texels, images
    glm::vec4 probe_origin;  // the probe atlas (camera.w 2): xyz the first probe, w probes along y
    glm::vec4 probe_step;    // xyz: the grid's spacing
};
static_assert(sizeof(PathTracePush) == 128);

// The forward pass's irradiance probe grid (forward.frag's ProbeBuffer, set 2 binding 11):
// this header, then nine vec4 of L2 SH per probe (x fastest, then y, then z).
struct GPUProbeGridHeader {
    glm::vec4 origin;  // xyz: the first probe, w: probes along x
    glm::vec4 step;    // xyz: spacing, w: probes along y
    glm::vec4 dims;    // w: probes along z
};
static_assert(sizeof(GPUProbeGridHeader) == 48);

}  // namespace hm::renderer
