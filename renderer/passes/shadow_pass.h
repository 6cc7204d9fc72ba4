// Cascaded shadow maps: one depth layer per cascade of the shadow-casting light. Opaque
// casters use a depth-only pipeline (no fragment shader); masked casters alpha-test.
// A second node ("punctual_shadow") renders the punctual shadow map with the same casters:
// one layer per spot light, six per point light (cube faces), for the lights
// FrameContext::frame_inputs gave layers this frame (PunctualShadowSettings: budget, resolution).
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct ShadowData {
    FgTexture map;  // "shadow_map": one D32F layer per cascade
};

class ShadowPass {
public:
    explicit ShadowPass(PassServices s) : s_(s) {}
    static PassNeed need(const FrameInputs& in);
    // Declares the pass; its data holds the shadow map it writes.
    FgPass<ShadowData> add(FrameGraph& graph, const FrameInputs& in);
    static PassNeed need_punctual(const FrameInputs& in);
    // "punctual_shadow_map": D32F, in.punctual_shadow_layers layers of the settings' resolution.
    FgPass<ShadowData> add_punctual(FrameGraph& graph, const FrameInputs& in);
    void rebuild_pipelines();

private:
    void draw_casters(rhi::CommandList& cmd, const FrameInputs& in, const ViewDraws& view, const ShadowPush& push);
    // Both caster pipelines: depth only, double-sided, reverse-Z with the settings' bias.
    // gpu: shadow_gpu_cull.vert, which reads the instance-cull pass's visible list.
    rhi::GraphicsPipelineDesc caster_desc(const char* name, bool gpu) const;
    const rhi::Pipeline& opaque(bool gpu);
    const rhi::Pipeline& masked(bool gpu);
    PassServices s_;
    std::unique_ptr<rhi::Pipeline> opaque_[2], masked_[2];  // [gpu]
    ShadowSettings built_for_;
};

}  // namespace hm::renderer
