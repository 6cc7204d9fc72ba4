// SceneResidency (scene_residency.h): uploads, the current scene and its poses.
#include "scene_residency.h"

#include "frame_context.h"

namespace hm::renderer {

ResidentScene& SceneResidency::require(const char* who) const {
    if (!current_) throw rhi::Error(std::string(who) + ": no scene; call set_scene first");
    return *current_;
}

std::shared_ptr<ResidentScene> SceneResidency::upload(scene::Scene&& s, const SceneOptions& options,
                                                      std::shared_ptr<const IblEnvironment> environment) {
    auto r = std::make_shared<ResidentScene>();
    r->owner = this;
    r->upload_serial = ++uploads_;
    SceneOptions scene_options = options;
    scene_options.bindless = frame_.bindless;
    r->gpu = std::make_unique<GpuScene>(frame_.device, s, *frame_.layouts.material, scene_options);
    // Scenes without an environment skip every IBL resource.
    if (s.environment && s.environment->equirect.width > 0)
        r->ibl = environment ? std::move(environment)
                             : std::make_shared<const IblEnvironment>(bake_environment(frame_.device, frame_.shaders, *s.environment,
                                                                                       options.ibl, ibl_cache_dir_, ibl_progress_));
    r->cpu = std::make_unique<scene::Scene>(std::move(s));
    if (const GpuDeformation* d = r->gpu->deformation()) {
        // Cascades and light selection see the posed extent (posed_bounds), not the rest one.
        r->cpu->bounds_min = d->layout().bounds_min;
        r->cpu->bounds_max = d->layout().bounds_max;
    }
    return r;
}

bool SceneResidency::use(std::shared_ptr<ResidentScene> s) {
    if (!s || s->owner != this) throw rhi::Error("Renderer::use_scene: the scene was not uploaded by this renderer");
    if (s == current_) return false;
    frame_.device.wait_idle();
    current_ = std::move(s);
    ibl_generation_ = frame_.pool.new_generation();
    ++scene_generation_;
    return true;
}

void SceneResidency::update_pose(const scene::Scene& posed) {
    if (!current_) throw rhi::Error("Renderer::update_pose: no scene; call set_scene first");
    frame_.device.wait_idle();  // frames in flight read the vertex and instance buffers
    current_->gpu->update_pose(frame_.device, posed);
    // Boxes and batches moved: the next GPU-culled frame makes a culler for the new pose.
    current_->culler.reset();
    // Only what a pose changes is copied (images stay as set_scene copied them): geometry,
    // nodes, skins, the cameras and lights that nodes place, and material factors.
    scene::Scene& cpu = *current_->cpu;
    // Animation pointers change material factors, lights and cameras, with or without skins.
    cpu.materials = posed.materials;
    cpu.cameras = posed.cameras;
    cpu.directional_lights = posed.directional_lights;
    cpu.punctual_lights = posed.punctual_lights;
    if (const GpuDeformation* d = current_->gpu->deformation()) {
        // Posed in the next frame (skinning_need): the rest meshes stay as uploaded.
        cpu.instances = posed.instances;
        cpu.nodes = posed.nodes;
        cpu.skins = posed.skins;
        cpu.bounds_min = d->layout().bounds_min;
        cpu.bounds_max = d->layout().bounds_max;
        ++scene_generation_;
        return;
    }
    cpu.meshes = posed.meshes;
    cpu.instances = posed.instances;
    cpu.nodes = posed.nodes;
    cpu.skins = posed.skins;
    cpu.bounds_min = posed.bounds_min;
    cpu.bounds_max = posed.bounds_max;
    ++scene_generation_;
}

}  // namespace hm::renderer
