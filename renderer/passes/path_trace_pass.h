// The path-traced reference as a compute pass ("path_trace", shaders/path_trace.comp): a
// progressive Monte Carlo estimate of the same scene, materials and lights the raster passes
// render, accumulated in RGBA32F, written as the mean into "hdr" for the tonemap pass.
// Scene data for it (SAH BVH, world-space triangles, every material texel for software
// filtering, the environment's sampling CDF) is built on first use and exists only while the
// reference is used (release()).
#pragma once

#include "hm/renderer/bvh.h"
#include "hm/renderer/reference.h"
#include "pass_common.h"

namespace hm::renderer {

class PathTracePass {
public:
    explicit PathTracePass(PassServices s);
    ~PathTracePass();

    // Builds the tracer's scene data if the scene changed (or was never built).
    void prepare(const scene::Scene& scene, const rhi::Texture* environment_cube, uint64_t scene_generation);
    // Adds `ref.samples` samples per pixel to the accumulation (restarting it when `restart`)
    // and returns "hdr", the mean so far.
    FgTexture add(FrameGraph& graph, const FrameInputs& in, const ReferenceSettings& ref, bool restart);
    void rebuild_pipelines() { pipeline_.reset(); }
    // Frees everything the reference allocated (scene data and accumulation).
    void release();
    void restart() { samples_ = 0; }

    bool prepared() const { return scene_ != nullptr; }
    uint32_t samples() const { return samples_; }
    ReferenceInfo info() const;
    ReferenceNoise noise();
    // Rays (camera, bounce and shadow) the last add() traced; reads back (waits).
    uint64_t last_rays();

private:
    struct SceneData;
    PassServices s_;
    std::unique_ptr<rhi::BindGroupLayout> layout_;  // set 3
    std::unique_ptr<rhi::Pipeline> pipeline_;
    std::unique_ptr<rhi::Sampler> linear_, cube_sampler_;
    std::unique_ptr<SceneData> scene_;
    uint64_t scene_generation_ = 0;
    std::unique_ptr<rhi::Texture> accum_, accum_sq_;
    std::unique_ptr<rhi::BindGroup> group_;
    std::unique_ptr<rhi::Buffer> stats_;
    uint32_t samples_ = 0;
    FgTexture hdr_;
};

}  // namespace hm::renderer
