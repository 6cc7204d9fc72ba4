// FXAA: post-process anti-aliasing of the tonemapped image (Lottes, "FXAA", NVIDIA white paper,
// 2009/2011), written from the algorithm's description: find pixels on a luma edge, decide
// whether the edge runs horizontally or vertically, walk along it to both ends, and resample the
// pixel toward the neighbouring side by how far it sits from the nearer end (plus a sub-pixel
// blend for single-pixel features). Tonemapping then writes an intermediate "ldr" target and
// this pass writes the output. Added only when RenderSettings::fxaa is on (otherwise the report's
// row says why: need(), pass_table.h).
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct FxaaData {
    FgTexture input;   // sampled: the tonemapped image
    FgTexture output;  // the version it wrote
};

class FxaaPass {
public:
    explicit FxaaPass(PassServices s);
    static PassNeed need(const FrameInputs& in);
    // The intermediate target tonemapping writes when FXAA runs (the output's format, sampled).
    static rhi::TextureDesc input_desc(const FrameInputs& in, rhi::Format output_format);
    // Called only with RenderSettings::fxaa on.
    FgPass<FxaaData> add(FrameGraph& graph, const FrameInputs& in, FgTexture input, FgTexture output, rhi::Format output_format);
    void rebuild_pipelines() { pipeline_.reset(); }

private:
    PassServices s_;
    std::unique_ptr<rhi::Pipeline> pipeline_;
    rhi::Format pipeline_format_ = rhi::Format::Undefined;
    std::unique_ptr<rhi::Sampler> sampler_;
    CachedBindGroup group_;
};

}  // namespace hm::renderer
