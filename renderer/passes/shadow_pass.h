// Cascaded shadow maps: one depth layer per cascade of the shadow-casting light. Opaque
// casters use a depth-only pipeline (no fragment shader); masked casters alpha-test.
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
    void rebuild_pipelines();

private:
    // Both caster pipelines: depth only, double-sided, reverse-Z with the settings' bias.
    rhi::GraphicsPipelineDesc caster_desc(const char* name) const;
    const rhi::Pipeline& opaque();
    const rhi::Pipeline& masked();
    PassServices s_;
    std::unique_ptr<rhi::Pipeline> opaque_, masked_;
    ShadowSettings built_for_;
};

}  // namespace hm::renderer
