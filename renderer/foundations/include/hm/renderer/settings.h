// Every knob the passes have, with named quality presets (low / medium / high / reference).
#pragma once

#include <array>
#include <string>

#include <glm/glm.hpp>

#include "hm/renderer/gpu_data.h"

namespace hm::renderer {

struct ShadowSettings {
    bool enabled = true;         // false: no shadow pass (hm_render --no-shadows)
    uint32_t resolution = 2048;  // per cascade, square
    uint32_t cascades = 4;       // 1..kMaxCascades
    int pcf_radius = 1;          // (2r+1)^2 taps
    float split_lambda = 0.75f;  // practical split scheme: 0 uniform .. 1 logarithmic
    float max_distance = 0.0f;   // shadowed view distance; 0 = the scene's extent
    // Receiver offset along its normal, in texels of the cascade, on top of what the PCF
    // footprint needs (shaders/common/shadow.glsl: hm_shadow_normal_offset).
    float normal_offset = 1.0f;
    // Rasterizer bias that pushes casters away from the light, as magnitudes: the shadow pass
    // applies them with the sign reverse-Z needs (to smaller depth). Constant in units of the
    // depth format's resolution, slope in units of the caster's depth slope per shadow texel.
    float depth_bias_constant = 0.0f;
    float depth_bias_slope = 1.0f;
};

// Shadows of KHR_lights_punctual lights. The extension has no shadow flag: every point and spot
// light may cast, and each frame the budget goes to the most important lights whose range
// sphere meets both the view frustum and the scene bounds (a receiver the camera can see):
// intensity x brightest colour channel over (1 + squared distance from the camera to the
// range sphere). A spot light takes one layer (a perspective map over its outer cone), a
// point light six (cube faces); a light that does not fit is unshadowed (PassReport says how many).
struct PunctualShadowSettings {
    bool enabled = true;         // false: no punctual shadow pass (hm_render --no-shadows turns it off too)
    uint32_t resolution = 512;   // per layer, square
    uint32_t budget = 12;        // layers per frame, 0..kMaxPunctualShadowLayers
    int pcf_radius = 1;          // (2r+1)^2 taps
    float normal_offset = 1.5f;  // receiver offset in texels at its distance (as ShadowSettings::normal_offset)
    float znear = 0.05f;         // near plane of every layer's projection (world units)
};

// None: linear radiance times exposure, clamped to [0, 1] (the sRGB target encodes), for
// comparing with other renderers and references.
enum class Tonemap : uint32_t { AcesNarkowicz = 0, AcesHill = 1, None = 2 };

enum class SpecularOcclusion : uint32_t { Lagarde = 0, Gtso = 1 };

// GTAO (horizon-based AO with bent normals) from the prepass depth and normals.
struct AoSettings {
    bool enabled = true;
    uint32_t directions = 4;  // slices per pixel
    uint32_t steps = 6;       // horizon search steps per side of a slice
    float radius = 0.75f;     // world units
    bool filter = true;       // edge-aware spatial filter after the raw AO
    SpecularOcclusion specular_occlusion = SpecularOcclusion::Gtso;
    bool multi_bounce = true;  // Jimenez's albedo-dependent compensation
};

// Screen-space contact shadows toward the primary (shadow) light.
struct ContactShadowSettings {
    bool enabled = true;
    uint32_t steps = 16;
    float length = 0.3f;      // world units along the light direction
    float thickness = 0.05f;  // assumed depth of occluders, world units
};

// Irradiance probes (docs/accuracy.md, "Irradiance probes"): the diffuse ambient from a grid of
// probes over the scene's bounds, each the path tracer's estimate of the light arriving there
// from every direction (the environment as the scene hides it, and the light the scene's
// surfaces reflect: interreflection), as L2 SH of the irradiance, in place of the distant
// environment's SH; the environment's reflection is scaled by the probes' irradiance over its
// own about the lobe's direction (Lazarov's normalisation). Baked on the first frame that asks (the path tracer runs once, waits, and
// frees its BVH), again when the scene, its environment or what lights it changes; a new pose
// (animation) keeps the grid of the pose it was baked with. Off: no bake, nothing allocated
// beyond the forward pass's stand-in header.
struct ProbeSettings {
    bool enabled = false;
    uint32_t resolution = 8;  // probes along the bounds' longest axis; the others in proportion (at least 1)
    uint32_t samples = 32;    // path-traced samples per direction cell (256 cells per probe)
    uint32_t max_bounces = 8;
};

// Image-based lighting from the scene's environment.
struct IblSettings {
    uint32_t prefilter_samples = 256;  // GGX importance samples per prefiltered texel
    uint32_t prefilter_size = 128;     // face size of the prefiltered cube's mip 0
    uint32_t lut_size = 64;            // split-sum BRDF LUT resolution
    uint32_t lut_samples = 512;
};

// Where skinned and morphed instances are posed (docs/animation.md). Gpu: the skinning compute
// pass writes the posed vertices into the vertex buffer the geometry passes read (joint
// matrices and morph weights are the only per-pose upload). Cpu: scene::deformed_vertices on
// the CPU, and the posed vertices uploaded. Both follow the same equations; a scene without
// skins or morph targets does neither.
enum class Skinning : uint32_t { Gpu = 0, Cpu = 1 };
const char* to_string(Skinning s);
bool parse_skinning(const std::string& name, Skinning& out);

// Where the views' instances are culled and their draws built (issue 31, gpu_cull.h). Auto: on
// the GPU for a cullable scene of at least kGpuCullThreshold instances on a device that reads
// first_instance from indirect records, else on the CPU. Gpu: always on the GPU (an error on a
// device that cannot). Cpu: always on the CPU. The image is the same, pixel for pixel.
enum class GpuCulling : uint32_t { Auto = 0, Gpu = 1, Cpu = 2 };

// How material textures are bound (issue 31, docs/binding-model.md), fixed when a Renderer is
// made. Groups: one bind group of five textures per material (set 1), bound per batch; every
// device. Bindless: every scene texture in one texture array (set 1, bound once per pass) that
// GPUMaterialData's indices select; needs DeviceInfo::bindless. Auto: bindless where the
// device has it. The image is the same.
enum class BindingPath : uint32_t { Auto = 0, Groups = 1, Bindless = 2 };
// The bindless array's size: the device's limit, at most this many (distinct image and sampler
// pairs). Its descriptors are allocated whole: 16384 cost SwiftShader about 0.4 s per renderer.
inline constexpr uint32_t kBindlessTextureCapacity = 2048;

struct RenderSettings {
    DebugMode debug_mode = DebugMode::None;
    float exposure = 1.0f;
    Tonemap tonemap = Tonemap::AcesNarkowicz;
    ShadowSettings shadow;
    PunctualShadowSettings punctual_shadow;
    AoSettings ao;
    ContactShadowSettings contact;
    IblSettings ibl;
    ProbeSettings probes;
    // GGX multiple-scattering energy compensation (Fdez-Aguera): on image light, and with
    // multiscatter_direct on punctual and directional light too (Filament's choice, the default).
    // multiscatter_direct = false is the Khronos Sample Viewer's choice (image light only).
    bool multiscatter = true;
    bool multiscatter_direct = true;
    // Two more of the Khronos Sample Viewer's choices, off by default (issue 33's fidelity report,
    // bench/results/fidelity/): ibl_rough_fresnel puts Fdez-Aguera's roughness-dependent Schlick
    // term f0 + (max(1 - roughness, f0) - f0) (1 - N.V)^5 in place of f0 in the image light's split
    // sum (the exact split sum f0 A + B already holds the Fresnel rise, so this brightens grazing
    // angles); iridescence_view_angle evaluates a thin film once per pixel at N.V for every light
    // instead of per light at the microfacet angle V.H.
    bool ibl_rough_fresnel = false;
    bool iridescence_view_angle = false;
    // The multiple-scattering term where multiscatter is on: Filament's energy compensation
    // 1 + f0 (1 / E - 1) (default), or Fdez-Aguera's 1 + E_ms F_avg / (1 - F_avg E_ms) with
    // E_ms = 1 - E and F_avg = f0 + (1 - f0) / 21 (the Khronos Sample Viewer's choice; darker for
    // a coloured rough metal: 12/255 on the fidelity grid's roughest one). Both multiply the
    // single-scattering split sum and agree at f0 = 1 (1 / E). Under image light this choice also
    // compensates the dielectric and metal lobes apart before the metallic mix, as the viewer does.
    // Raster only: the path tracer keeps Filament's.
    bool multiscatter_fdez_aguera = false;
    // Constant ambient radiance where the scene has no environment: none unless asked for, so
    // an image compares honestly with other renderers (hm_render --ambient).
    glm::vec3 ambient{0.0f};
    glm::vec4 background{0.05f, 0.06f, 0.08f, 1.0f};  // HDR clear where no sky is drawn (hm_render --background)
    float env_rotation = 0.0f;
    float env_intensity = 1.0f;
    // Keep the prepass normal/roughness targets even with no pass that reads them (tests and
    // debugging). Off by default: nothing is allocated for them.
    bool prepass_normals = false;
    // Anti-aliasing. msaa: samples per pixel of the depth prepass, forward, sky and transparent
    // targets (1, 2, 4 or 8; 1 = none and no multisampled target exists). A count the device
    // lacks (rhi::DeviceInfo::color_sample_counts / depth_sample_counts) is an error naming the
    // counts it has, never a silent clamp. The HDR colour is resolved (averaged) before
    // tonemapping; GTAO and contact shadows read the resolved depth (sample 0 of each pixel) and
    // normals (averaged), docs/anti-aliasing.md. fxaa: FXAA on the tonemapped image (hm_render --fxaa).
    uint32_t msaa = 1;
    bool fxaa = false;
    // Point and spot lights through the light-cull pass's per-tile lists (true), or every light
    // at every pixel (false: the reference the culled path must equal; hm_render --no-light-culling).
    bool light_culling = true;
    // Each BLEND or transmissive instance first writes its own depth, then shades only its
    // nearest surface (depth EQUAL), so a closed mesh never shows its far side through its near
    // side and an alpha-1 BLEND mesh looks like its opaque twin (issue 33; Filament's
    // TWO_PASSES_ONE_SIDE, three.js's depthWrite on transparent materials). Instances still
    // composite over each other back to front. False: every face of the instance blends, in
    // index order (the inner faces of a closed glass shape show; so does the far ear of a bunny).
    bool transparent_depth = true;
    // Each view (the camera, each shadow cascade, each punctual shadow layer) draws only the
    // instances that can reach its pixels (culling.h); the image is the same, pixel for pixel,
    // as with false (every instance in every view; hm_render --no-culling).
    bool cull_views = true;
    GpuCulling culling = GpuCulling::Auto;  // hm_render --culling auto|gpu|cpu
    Skinning skinning = Skinning::Gpu;      // hm_render --skinning
    // Frames the CPU may record ahead of the GPU (1, 2 or 3; hm_render --frames-in-flight).
    // 1: render() waits for its frame, as before, and returns its timers. More: render()
    // returns once the frame is submitted; Renderer::complete(frame) waits for it and delivers
    // its timers and readback. The image is the same, pixel for pixel, at any count.
    uint32_t frames_in_flight = 2;
};

enum class Quality { Low, Medium, High, Reference };
const char* to_string(Quality q);
bool parse_quality(const std::string& name, Quality& out);
void apply_quality(RenderSettings& s, Quality q);
// True when the two settings bake the same environment (prefilter samples and size; the LUT
// settings are applied per frame).
bool same_environment_bake(const IblSettings& a, const IblSettings& b);

}  // namespace hm::renderer
