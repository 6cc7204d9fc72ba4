// Skybox: the environment cube behind everything (fullscreen triangle at the reverse-Z far
// plane, GREATER_OR_EQUAL, no depth write). Runs only with an environment and no debug mode.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

class SkyboxPass {
public:
    explicit SkyboxPass(PassServices s);
    static PassNeed need(const FrameInputs& in);
    void add(FrameGraph& graph, const FrameInputs& in, FgTexture depth, FgTexture hdr, bool forced);
    void rebuild_pipelines() { pipeline_.reset(); }

private:
    PassServices s_;
    std::unique_ptr<rhi::Pipeline> pipeline_;
    std::unique_ptr<rhi::Sampler> sampler_;
    std::unique_ptr<rhi::BindGroup> group_;
};

}  // namespace hm::renderer
