// What one image asks for, in scene and renderer types: hm_render's options (options.h) become a
// RenderRequest once, at the edge (render_request(), options.cpp), and the warm renderer, the
// batch and the reference loop (batch.h) read only this. Nothing here knows the command line.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "hm/renderer/camera.h"
#include "hm/renderer/gpu_scene.h"
#include "hm/renderer/reference.h"
#include "hm/renderer/settings.h"
#include "hm/scene/scene.h"

namespace hm::frontend {

// What to load, and how the renderer uploads it.
struct SceneRequest {
    // "demo", "demo-lights", "stress[:INSTANCES[:TRIANGLES]]", "skinned[:INSTANCES]", or a .gltf/.glb path.
    std::string source = "demo";
    // An .hdr / .exr file; "none": no environment; empty: the built-in neutral one when the scene
    // has no light (add_default_environment).
    std::string environment;
    bool no_sky = false;  // the environment lights the scene but is not seen
    uint64_t memory_budget = scene::kDefaultMemoryBudget;
    std::string variant;  // KHR_materials_variants variant (empty: none)
    uint32_t lights = 0;  // point/spot lights added on a grid over the scene
    int animation = -1;   // glTF animation to pose (-1: the rest pose)
    double animation_time = 0.0;
    renderer::SceneOptions options;
};

// Which view of the scene, at what size.
struct ViewRequest {
    std::string camera;  // empty: framed (load_scene's rules), else a glTF camera index or name
    uint32_t width = 1280, height = 720;
};

// The path-traced reference instead of the raster passes.
struct ReferenceRequest {
    uint32_t spp = 64;
    double time_limit_s = 0.0;  // stop earlier after this many seconds of tracing (0: none)
    renderer::ReferenceSettings settings;
    bool report_rate = false;  // count the rays and print the rate (hm_render --timings)
};

struct RenderRequest {
    SceneRequest scene;
    ViewRequest view;
    renderer::RenderSettings settings;
    uint32_t frames = 1;
    std::optional<ReferenceRequest> reference;
    std::string output;      // PNG
    std::string exr_output;  // the linear HDR buffer as EXR (empty: none)
};

// The scene as the request names it, with its environment and lights, posed for its animation
// (load_rest_scene, then pose_scene in options.h).
scene::Scene load_scene(const SceneRequest& request);
scene::Scene load_rest_scene(const SceneRequest& request);
// The request's camera in `s`: a glTF camera by index or name, or (none named) the bounds framed
// (built-in scenes with a camera: their first camera). Throws naming --camera when there is no such camera.
renderer::CameraView pick_camera(const RenderRequest& request, const scene::Scene& s);

// A scene with no light and no environment, when the request names none, is lit by the built-in
// neutral environment (scene::make_neutral_environment, issue 32), and says so in its warnings
// (kDefaultEnvironmentNote). Returns whether it was added. Environment "none" keeps such a scene unlit.
bool add_default_environment(scene::Scene& s);
inline constexpr const char* kDefaultEnvironmentNote =
    "the scene has no lights and --env names no environment: it is lit by the built-in neutral environment "
    "(--env none: no light at all)";
// The built-in stress scene's names: exactly "stress" or "stress:INSTANCES[:TRIANGLES]" (never a
// prefix: "stressful" is a file name).
inline bool is_stress_scene(const std::string& name) { return name == "stress" || name.rfind("stress:", 0) == 0; }
// Poses `s` (its rest pose when animation is -1): node, instance and joint matrices and morph
// weights (scene::evaluate), bounds over the posed extent (scene::compute_deformed_bounds). The
// renderer poses the skinned / morphed vertices themselves (RenderSettings::skinning). Throws
// naming --animation when it is out of range.
void pose_scene(scene::Scene& s, int animation, double time);

}  // namespace hm::frontend
