// The request side of scene loading and camera choice (render_request.h).
#include "hm/frontend/render_request.h"

#include <charconv>
#include <filesystem>
#include <stdexcept>

#include "hm/frontend/cli_parse.h"
#include "hm/scene/animation.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/gltf.h"
#include "hm/scene/image.h"

namespace hm::frontend {

scene::Scene load_scene(const SceneRequest& req) {
    scene::Scene s = load_rest_scene(req);
    pose_scene(s, req.animation, req.animation_time);
    return s;
}

void pose_scene(scene::Scene& s, int animation, double time) {
    if (animation >= int(s.animations.size()))
        throw std::runtime_error("--animation " + std::to_string(animation) + ": the scene has " + std::to_string(s.animations.size()) +
                                 " animation(s)");
    if (animation >= 0) scene::evaluate(s, animation, float(time));
    // The renderer poses skinned / morphed vertices (GPU or CPU, RenderSettings::skinning); the
    // bounds cover the pose without posing a vertex, and only the instances it shows
    // (KHR_node_visibility). A static scene at rest is left as it is.
    if (scene::has_deformations(s) || animation >= 0) scene::compute_deformed_bounds(s);
}

scene::Scene load_rest_scene(const SceneRequest& req) {
    scene::Scene s;
    bool from_file = false;
    if (req.source == "demo")
        s = scene::make_demo_scene();
    else if (req.source == "demo-lights")
        s = scene::make_punctual_demo_scene();
    else if (is_stress_scene(req.source)) {
        uint32_t instances = 1000, tris = 1000;
        const auto p1 = req.source.find(':');
        if (p1 != std::string::npos) {
            const auto p2 = req.source.find(':', p1 + 1);
            instances = parse_integer<uint32_t>(req.source.substr(p1 + 1, p2 == std::string::npos ? std::string::npos : p2 - p1 - 1),
                                                "stress instances", 1, 1000000);
            if (p2 != std::string::npos) tris = parse_integer<uint32_t>(req.source.substr(p2 + 1), "stress triangles", 1, 10000000);
        }
        s = scene::make_stress_scene(instances, tris);
    } else if (req.source == "skinned" || req.source.rfind("skinned:", 0) == 0) {
        const uint32_t instances =
            req.source == "skinned" ? 16 : parse_integer<uint32_t>(req.source.substr(8), "skinned instances", 1, 100000);
        s = scene::make_skinned_scene(instances);
    } else {
        // Built-in names match exactly; anything else is a file. A name that is neither is an
        // error naming both possibilities ('stressful' is not the stress scene).
        std::error_code ec;
        if (!std::filesystem::exists(req.source, ec))
            throw std::runtime_error(req.source +
                                     ": file not found, and not the name of a built-in scene (demo, demo-lights, "
                                     "stress[:INSTANCES[:TRIANGLES]], skinned[:INSTANCES])");
        s = scene::load_gltf(req.source, scene::LoadOptions{.memory_budget = req.memory_budget, .variant = req.variant});
        from_file = true;
    }
    if (!req.variant.empty() && !from_file)
        throw std::runtime_error("--variant " + req.variant + ": the built-in scene '" + req.source + "' has no material variants");
    if (!req.environment.empty() && req.environment != "none") s.environment = scene::load_environment(req.environment);
    if (req.no_sky && s.environment) s.environment->visible = false;
    scene::add_light_grid(s, req.lights);
    if (req.environment.empty()) add_default_environment(s);
    return s;
}

bool add_default_environment(scene::Scene& s) {
    if (s.environment || !s.directional_lights.empty() || !s.punctual_lights.empty()) return false;
    s.environment = scene::make_neutral_environment();
    s.warnings.push_back(kDefaultEnvironmentNote);
    return true;
}

renderer::CameraView pick_camera(const RenderRequest& r, const scene::Scene& s) {
    const float aspect = float(r.view.width) / float(r.view.height);
    if (r.view.camera.empty()) {
        // Built-in scenes and files without cameras: frame the bounds; the first glTF camera
        // is used only when asked for, so one command frames any file the same way.
        if (s.cameras.empty() || r.scene.source == "demo" || r.scene.source == "demo-lights" || is_stress_scene(r.scene.source)) {
            if (!s.cameras.empty()) return renderer::from_scene_camera(s.cameras[0], aspect, s.bounds_min, s.bounds_max);
            return renderer::frame_bounds(s.bounds_min, s.bounds_max, aspect);
        }
        return renderer::frame_bounds(s.bounds_min, s.bounds_max, aspect);
    }
    long idx = 0;
    const auto [end, ec] = std::from_chars(r.view.camera.data(), r.view.camera.data() + r.view.camera.size(), idx);
    if (ec == std::errc() && end == r.view.camera.data() + r.view.camera.size()) {
        if (idx < 0 || size_t(idx) >= s.cameras.size())
            throw std::runtime_error("--camera " + r.view.camera + ": the scene has " + std::to_string(s.cameras.size()) + " camera(s)");
        return renderer::from_scene_camera(s.cameras[idx], aspect, s.bounds_min, s.bounds_max);
    }
    for (const auto& c : s.cameras)
        if (c.name == r.view.camera) return renderer::from_scene_camera(c, aspect, s.bounds_min, s.bounds_max);
    throw std::runtime_error("--camera '" + r.view.camera + "': no camera of that name in the scene");
}

}  // namespace hm::frontend
