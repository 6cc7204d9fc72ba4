// The path-traced reference of the current scene (reference.h, PathTracePass): its
// accumulation, which restarts whenever anything the estimate depends on changed, its BVH's
// scene (posed on the CPU where the raster passes pose on the GPU), and the report of what it
// traced. Built on first use and released by the next raster frame, so a raster frame never
// carries it.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "hm/renderer/renderer.h"

namespace hm::renderer {

class FrameContext;
class SceneResidency;

class ReferenceRenderer {
public:
    ReferenceRenderer(FrameContext& frame, SceneResidency& scenes) : frame_(frame), scenes_(scenes) {}

    FrameResult render(const CameraView& camera, const RenderSettings& settings, const ReferenceSettings& ref, const rhi::Texture& output);
    uint32_t samples() const;
    ReferenceNoise noise();
    // The accumulation's sums (PathTracePass::read_sums; waits).
    std::vector<std::vector<float>> sums();
    ReferenceInfo info() const;
    uint64_t rays();
    uint32_t dispatch_limit() const;
    bool allocated() const;
    // Waits for the device, then frees the BVH, the accumulation and the posed copy.
    void release();
    // Starts the accumulation over at the next render (keeps the BVH).
    void reset();
    // Another scene became current: the pass's BVH and accumulation go (the device is idle).
    void scene_changed();

private:
    // What the path tracer builds its BVH from: the current scene, posed on the CPU when the
    // raster passes pose it on the GPU.
    const scene::Scene& traced_scene(ResidentScene& scene);

    struct Key {
        glm::mat4 view, projection;
        glm::vec3 position;
        glm::uvec2 size;
        glm::uvec4 mode;
        glm::vec4 params, ambient, background;
        glm::uvec2 lut;
        glm::uvec4 probe_dims;  // ReferenceSettings::probes
        glm::vec4 probe_origin, probe_step;
    };
    FrameContext& frame_;
    SceneResidency& scenes_;
    Key key_{};
    std::unique_ptr<scene::Scene> traced_;  // traced_scene()'s posed copy, while the reference is the view
    uint64_t traced_generation_ = 0;
};

}  // namespace hm::renderer
