// Forward PBR: every opaque and masked surface shaded once (depth EQUAL against the prepass,
// no depth write) into the HDR target; then blended surfaces over it (GREATER_OR_EQUAL, no
// depth write, in batch order). Samples the shadow map when the shadow pass ran.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

class ForwardPass {
public:
    explicit ForwardPass(PassServices s);
    FgTexture add(FrameGraph& graph, const FrameInputs& in, FgTexture depth, FgTexture shadow_map);
    void rebuild_pipelines();

private:
    std::unique_ptr<rhi::Pipeline> build(const DrawBatch& batch, bool blended);
    const rhi::BindGroup& inputs_group(const rhi::Texture* shadow_map);
    PassServices s_;
    PipelineVariants opaque_, blended_;
    std::unique_ptr<rhi::Sampler> shadow_sampler_;
    // Stand-in when the shadow pass is culled: 1x1, one layer, never sampled (the shader's
    // FEATURE_SHADOWS flag is off) but the binding must hold a texture of the right type.
    std::unique_ptr<rhi::Texture> no_shadow_;
    std::unique_ptr<rhi::BindGroup> group_;
};

}  // namespace hm::renderer
