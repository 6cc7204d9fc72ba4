// What the programs share beyond the command line: hm_render's options (the viewer takes them too)
// and what follows from them (scene, device, camera, settings), HDR readback, triangle count.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hm/frontend/cli_parse.h"
#include "hm/frontend/device_options.h"
#include "hm/frontend/render_request.h"

#include "hm/renderer/renderer.h"
#include "hm/rhi/device.h"
#include "hm/scene/scene.h"

namespace hm::frontend {

// Where the GGX energy compensation applies (--multiscatter).
enum class Multiscatter { Both, ImageOnly, Off };

// The words of --culling and --binding, for every program that takes them (hm_render, hm_bench).
inline std::vector<std::pair<std::string, renderer::GpuCulling>> culling_choices() {
    return {{"auto", renderer::GpuCulling::Auto}, {"gpu", renderer::GpuCulling::Gpu}, {"cpu", renderer::GpuCulling::Cpu}};
}
inline std::vector<std::pair<std::string, renderer::BindingPath>> binding_choices() {
    return {
        {"auto", renderer::BindingPath::Auto}, {"groups", renderer::BindingPath::Groups}, {"bindless", renderer::BindingPath::Bindless}};
}

struct Options {
    bool help = false;
    std::string scene = "demo";  // "demo", "stress[:INSTANCES[:TRIANGLES]]", or a .gltf/.glb path
    rhi::Backend backend = rhi::Backend::Vulkan;
    rhi::GlContext gl_context = rhi::GlContext::Osmesa;
    bool gl_context_given = false;
    uint32_t width = 1280, height = 720;
    std::string camera;   // "" = auto framing, else glTF camera index or name
    std::string env;      // environment map (.hdr / .exr)
    bool no_sky = false;  // --no-sky: the environment lights the scene but is not seen (the background shows)
    float exposure = 1.0f;
    renderer::DebugMode debug_mode = renderer::DebugMode::None;
    std::string quality = "high";
    renderer::Tonemap tonemap = renderer::Tonemap::AcesNarkowicz;
    std::string output = "out/render.png";
    std::string exr_output;
    bool timings = false;
    bool explain_passes = false;
    bool validation = false;
    bool no_pipeline_cache = false;  // --no-pipeline-cache: neither read nor write the on-disk pipeline cache
    uint32_t frames = 1;
    uint32_t frames_in_flight = 2;
    std::string adapter;
    bool bc5_normals = false;
    bool no_ao = false;
    uint32_t probes = 0;  // --probes N: irradiance probes, N along the scene's longest axis (0: off)
    bool no_contact = false;
    bool no_shadows = false;
    uint32_t shadow_resolution = 0;                             // 0: the --quality preset's
    double shadow_bias_slope = -1.0;                            // < 0: RenderSettings' default
    double shadow_normal_offset = -1.0;                         // < 0: RenderSettings' default
    bool no_multiscatter = false;                               // --no-multiscatter: the same as --multiscatter off
    Multiscatter multiscatter = Multiscatter::Both;             // --multiscatter
    bool ibl_rough_fresnel = false;                             // --ibl-fresnel roughness
    bool iridescence_view_angle = false;                        // --iridescence-angle view
    bool multiscatter_fdez_aguera = false;                      // --multiscatter-model fdez-aguera
    uint32_t msaa = 1;                                          // --msaa: samples per pixel (1 = none)
    bool fxaa = false;                                          // --fxaa
    bool no_light_culling = false;                              // every point/spot light at every pixel (--no-light-culling)
    bool no_culling = false;                                    // every instance in every view (--no-culling)
    renderer::GpuCulling culling = renderer::GpuCulling::Auto;  // where views are culled (--culling)
    renderer::BindingPath binding =
        renderer::BindingPath::Auto;                        // how material textures are bound (--binding; batch and python: per process)
    renderer::Skinning skinning = renderer::Skinning::Gpu;  // where skinned / morphed instances are posed (--skinning)
    uint32_t lights = 0;                                    // point/spot lights added on a grid over the scene (--lights)
    bool background_given = false, ambient_given = false;
    glm::vec3 background{0.0f};  // HDR clear where no sky is drawn (--background; else the settings' default)
    glm::vec3 ambient{0.0f};     // constant ambient radiance without an environment (--ambient)
    float anisotropy = 8.0f;     // material samplers' anisotropic filtering (1 = off)
    // --reference path: the path-traced reference instead of the raster passes.
    bool reference = false;
    uint32_t spp = 64;                                     // samples per pixel (--spp)
    double time_limit_s = 0.0;                             // stop earlier after this many seconds of tracing (--time-limit; 0 = none)
    renderer::ReferenceSettings reference_settings;        // view, bounces, seed
    uint64_t memory_budget = scene::kDefaultMemoryBudget;  // what a loaded glTF may occupy (--memory-budget MiB)
    std::string variant;                                   // KHR_materials_variants variant to show (--variant; empty: none)
    int animation = -1;                                    // glTF animation to pose (--animation; -1 = rest pose)
    double animation_time = 0.0;                           // seconds into it (--time)
};

// hm_render's options as rows of `cl`, writing into `o` (which must outlive `cl`); the viewer
// adds its own rows after them.
void add_options(CommandLine& cl, Options& o);
// The edge: the options as what they ask of the scene loader and the renderer (render_request.h),
// made once per image; nothing past it reads Options.
RenderRequest render_request(const Options& opt);
SceneRequest scene_request(const Options& opt, const renderer::RenderSettings& settings);
// The same as render_request.h's, for programs that hold Options (hm_render, the viewer, hm_compare,
// the benchmarks): converted, then loaded or picked.
scene::Scene load_scene(const Options& opt);
scene::Scene load_rest_scene(const Options& opt);
rhi::DeviceDesc device_desc(const Options& opt);
renderer::CameraView pick_camera(const Options& opt, const scene::Scene& s);
renderer::RenderSettings render_settings(const Options& opt);
renderer::SceneOptions scene_options(const Options& opt, const renderer::RenderSettings& settings);
// The frame's linear HDR image (the raster's RGBA16F target or the path tracer's RGBA32F mean)
// as RGBA floats.
std::vector<float> read_hdr_rgba(rhi::Device& device, const renderer::Renderer& r);
// Triangles drawn per frame: every instance's primitives.
uint64_t triangle_count(const scene::Scene& s);
// Prints the scene's loader warnings (ignored extensions, attributes, lights that do
// not render) to stderr, each prefixed with `program`.
void print_scene_warnings(const scene::Scene& s, const char* program);

}  // namespace hm::frontend
