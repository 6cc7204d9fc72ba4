// Tonemapping: HDR -> the sRGB output (exposure + ACES), fullscreen triangle.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct TonemapData {
    FgTexture hdr;     // sampled
    FgTexture output;  // the version it wrote
};

class TonemapPass {
public:
    explicit TonemapPass(PassServices s);
    // An invalid `output`: tonemapping creates the intermediate "ldr" target of output_format.
    FgPass<TonemapData> add(FrameGraph& graph, const FrameInputs& in, FgTexture hdr, FgTexture output, rhi::Format output_format);
    void rebuild_pipelines() { pipeline_.reset(); }

private:
    PassServices s_;
    std::unique_ptr<rhi::Pipeline> pipeline_;
    rhi::Format pipeline_format_ = rhi::Format::Undefined;
    std::unique_ptr<rhi::Sampler> sampler_;
    CachedBindGroup group_;
};

}  // namespace hm::renderer
