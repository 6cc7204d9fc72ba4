// Scene residency: the scenes one renderer holds on its device (ResidentScene: buffers,
// textures, bind groups, environment bake), which of them is current, the environment bake's
// cache, and new poses of the current scene. Over the renderer's FrameContext (its device,
// shaders, material layout and pool).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>

#include "hm/renderer/renderer.h"

namespace hm::renderer {

class FrameContext;

class SceneResidency {
public:
    explicit SceneResidency(FrameContext& frame) : frame_(frame) {}

    // Uploads a scene without making it current (Renderer::upload_scene).
    std::shared_ptr<ResidentScene> upload(scene::Scene&& scene, const SceneOptions& options,
                                          std::shared_ptr<const IblEnvironment> environment);
    // Makes a scene of this residency current (waits for the device first); false when it
    // already was.
    bool use(std::shared_ptr<ResidentScene> scene);
    void update_pose(const scene::Scene& posed);

    ResidentScene* current() const { return current_.get(); }
    // The current scene; throws rhi::Error "`who`: no scene; call set_scene first" without one.
    ResidentScene& require(const char* who) const;
    const IblEnvironment* environment() const { return current_ && current_->ibl ? current_->ibl.get() : nullptr; }
    // Renewed by every use() (TexturePool::new_generation), so passes may keep bind groups on
    // the environment textures.
    uint64_t environment_generation() const { return ibl_generation_; }
    // Counts the changes of the current scene (a new scene, a new pose).
    uint64_t scene_generation() const { return scene_generation_; }

    void set_ibl_cache(std::filesystem::path dir, ProgressFn progress) {
        ibl_cache_dir_ = std::move(dir);
        ibl_progress_ = std::move(progress);
    }

private:
    FrameContext& frame_;
    std::shared_ptr<ResidentScene> current_;
    std::filesystem::path ibl_cache_dir_;
    ProgressFn ibl_progress_;
    uint64_t scene_generation_ = 0;
    uint64_t uploads_ = 0;  // ResidentScene::upload_serial of the last upload
    uint64_t ibl_generation_ = 0;
};

}  // namespace hm::renderer
