// Forward PBR: every opaque and masked surface shaded once (depth EQUAL against the prepass,
// no depth write) into the HDR target (pass "forward"); blended surfaces are a second graph
// node ("transparent", GREATER_OR_EQUAL, no depth write, in batch order) that the renderer
// adds after the skybox, so the sky never overwrites them (issue 14, defect 2). Samples the shadow map, the IBL textures, GTAO and contact
// shadows when those ran; stand-ins (never read: their feature flag is off) otherwise.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

class ForwardPass {
public:
    explicit ForwardPass(PassServices s);
    // ao / contact: outputs of the GTAO and contact-shadow passes, or invalid.
    FgTexture add(FrameGraph& graph, const FrameInputs& in, FgTexture depth, FgTexture shadow_map, FgTexture ao, FgTexture contact);
    // Blended surfaces over `hdr` (after the sky); runs only when the scene has BLEND materials.
    void add_transparent(FrameGraph& graph, const FrameInputs& in, FgTexture depth, FgTexture hdr, FgTexture shadow_map, FgTexture ao,
                         FgTexture contact);
    void rebuild_pipelines();

private:
    std::unique_ptr<rhi::Pipeline> build(const DrawBatch& batch, bool blended);
    struct Inputs {
        const rhi::Texture *shadow_map, *prefiltered, *lut, *ao, *contact;
    };
    // One group per graph node: the opaque node's group must outlive the transparent node's.
    const rhi::BindGroup& inputs_group(const Inputs& inputs, std::unique_ptr<rhi::BindGroup>& slot);
    void declare_inputs(PassBuilder& b, FgTexture shadow_map, FgTexture stand_in, FgTexture prefiltered, FgTexture lut, FgTexture ao,
                        FgTexture contact);
    void draw(rhi::CommandList& cmd, const FrameInputs& in, const rhi::BindGroup& inputs, bool blended);
    PassServices s_;
    PipelineVariants opaque_, blended_;
    std::unique_ptr<rhi::Sampler> shadow_sampler_;
    // Stand-in when the shadow pass is culled: 1x1, one layer, never sampled (the shader's
    // FEATURE_SHADOWS flag is off) but the binding must hold a texture of the right type.
    std::unique_ptr<rhi::Texture> no_shadow_, no_env_, no_lut_, no_ao_, no_contact_;
    std::unique_ptr<rhi::Sampler> linear_clamp_, nearest_clamp_;
    std::unique_ptr<rhi::BindGroup> group_, transparent_group_;
    FgTexture stand_in_, prefiltered_, lut_;  // this frame's imports (add, then add_transparent)
};

}  // namespace hm::renderer
