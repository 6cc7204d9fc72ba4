// Skybox: the environment cube behind everything (fullscreen triangle at the reverse-Z far
// plane, GREATER_OR_EQUAL, no depth write). Runs only with an environment and no debug mode.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct SkyboxData {
    FgTexture hdr;          // the version the sky wrote
    FgTexture environment;  // invalid without an environment
};

class SkyboxPass {
public:
    explicit SkyboxPass(PassServices s);
    static PassNeed need(const FrameInputs& in);
    FgPass<SkyboxData> add(FrameGraph& graph, const FrameInputs& in, FgTexture depth, FgTexture hdr);
    void rebuild_pipelines() { pipeline_.reset(); }

private:
    PassServices s_;
    std::unique_ptr<rhi::Pipeline> pipeline_;
    std::unique_ptr<rhi::Sampler> sampler_;
    CachedBindGroup group_;
};

}  // namespace hm::renderer
