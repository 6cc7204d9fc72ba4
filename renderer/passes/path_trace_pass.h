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

struct PathTraceData {
    FgTexture lut;  // the BRDF LUT (energy compensation)
    FgTexture hdr;  // "hdr": the mean so far
};

class PathTracePass {
public:
    explicit PathTracePass(PassServices s);
    ~PathTracePass();

    // Builds the tracer's scene data if the scene changed (or was never built).
    void prepare(const scene::Scene& scene, const rhi::Texture* environment_cube, uint64_t scene_generation);
    // Starts adding `ref.samples` samples per pixel (restarting the accumulation when `restart`).
    void begin(const ReferenceSettings& ref, bool restart);
    // One dispatch toward begin()'s target (at most chunk() samples per pixel); its data holds
    // "hdr", the mean so far.
    FgPass<PathTraceData> add(FrameGraph& graph, const FrameInputs& in, const ReferenceSettings& ref);
    // After add()'s graph ran: true once every pixel holds the target. Reads back the dispatch's
    // counters (waits). When Mesa's loop limiter cut some invocations, their pixels kept their
    // sums and the next dispatch runs fewer samples per pixel; throws when even one sample per
    // dispatch is cut.
    bool advance();
    void rebuild_pipelines() { pipeline_.reset(); }
    // Frees everything the reference allocated (scene data and accumulation).
    void release();
    void restart() { samples_ = 0; }
    // Samples per pixel one dispatch may add at most, learned for this scene: halved each time
    // the limiter cuts a dispatch (no limit until then).
    uint32_t chunk() const { return chunk_; }

    bool prepared() const { return scene_ != nullptr; }
    uint32_t samples() const { return samples_; }
    ReferenceInfo info() const;
    ReferenceNoise noise();
    // The running sums read back (waits), one vector per r32f layer of path_trace.comp's pt_accum
    // (0-3: the sum of r, g, b, luminance; 4: of luminance^2; 5: samples; 6: probe rays whose
    // first hit was a back face; 7: rejected samples), pixels row by row. Empty before any sample.
    std::vector<std::vector<float>> read_sums();
    // Rays (camera, bounce and shadow) traced since the last begin().
    uint64_t last_rays() const { return rays_; }

private:
    struct SceneData;
    PassServices s_;
    std::unique_ptr<rhi::BindGroupLayout> layout_;      // set 3
    std::unique_ptr<rhi::BindGroupLayout> ext_layout_;  // set 3 with the material-extension buffer (binding 15)
    std::unique_ptr<rhi::Pipeline> pipeline_;
    bool pipeline_ext_ = false;  // pipeline_ is the material-extension variant
    std::unique_ptr<rhi::Sampler> linear_, cube_sampler_;
    std::unique_ptr<SceneData> scene_;
    uint64_t scene_generation_ = 0;
    // The running sums: an r32f 2D array of eight layers (path_trace.comp's pt_accum).
    std::unique_ptr<rhi::Texture> accum_;
    CachedBindGroup group_;
    std::unique_ptr<rhi::Buffer> stats_;
    uint32_t samples_ = 0;  // every pixel holds this many samples
    // The batch begin() started: its target, the fewest samples any pixel may hold so far,
    // whether its first dispatch restarts, and what the last dispatch asked of each pixel.
    uint32_t target_ = 0, lowest_ = 0, dispatched_ = 0;
    bool restart_ = false;
    uint32_t chunk_ = kNoDispatchLimit;
    uint64_t rays_ = 0;
};

}  // namespace hm::renderer
