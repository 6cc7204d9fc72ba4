// Ground-truth ambient occlusion (GTAO, Jimenez et al. 2016) with bent normals: two compute
// passes over the prepass depth (D32F, reverse-Z) and world-space normals (RGB10A2).
//   "gtao"        horizon search + closed-form integration (shaders/gtao.comp)
//   "gtao_filter" 5x5 depth-aware spatial filter (shaders/gtao_filter.comp; AoSettings::filter)
// Output "ao_bent": RGBA8, full resolution, rgb = world-space bent normal (0.5 + 0.5 n),
// a = AO in [0, 1]. Knobs (directions, steps, radius) are push constants.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct GtaoOutputs {
    FgPassHandle gtao;  // the "gtao" node: whether AO ran (the filter runs exactly when it does)
    FgTexture ao;       // "ao_bent"
};

class GtaoPass {
public:
    explicit GtaoPass(PassServices s);
    // Runs when AO is on, the prepass has geometry, and the debug mode shows lighting or AO,
    // bent normals or specular occlusion.
    static PassNeed need(const FrameInputs& in);
    // Returns "ao_bent" (the filter's output when AoSettings::filter, else the raw AO).
    GtaoOutputs add(FrameGraph& graph, const FrameInputs& in, FgTexture depth, FgTexture normal);
    void rebuild_pipelines();

private:
    struct MainData {
        FgTexture depth, normal, raw;
    };
    struct FilterData {
        FgTexture depth, raw, out;
    };
    const rhi::Pipeline& main_pipeline();
    const rhi::Pipeline& filter_pipeline();
    PassServices s_;
    std::unique_ptr<rhi::BindGroupLayout> main_layout_, filter_layout_;  // set 3
    std::unique_ptr<rhi::Sampler> nearest_;
    std::unique_ptr<rhi::Pipeline> main_, filter_;
    CachedBindGroup main_group_, filter_group_;
};

}  // namespace hm::renderer
