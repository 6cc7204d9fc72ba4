// Screen-space contact shadows toward the primary (shadow-casting) light: one compute pass
// (shaders/contact_shadow.comp) that ray-marches the prepass depth. Output "contact_shadow":
// R8, full resolution, 1 = lit, 0 = shadowed. Knobs (ContactShadowSettings: steps, length,
// thickness) are push constants.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct ContactShadowData {
    FgTexture depth;  // the prepass depth it marches
    FgTexture out;    // "contact_shadow"
};

class ContactShadowPass {
public:
    explicit ContactShadowPass(PassServices s);
    // Runs when contact shadows are on, a directional light casts shadows, there is geometry
    // in the prepass, and the debug mode shows lighting.
    static PassNeed need(const FrameInputs& in);
    FgPass<ContactShadowData> add(FrameGraph& graph, const FrameInputs& in, FgTexture depth);
    void rebuild_pipelines();

private:
    const rhi::Pipeline& pipeline();
    PassServices s_;
    std::unique_ptr<rhi::BindGroupLayout> layout_;  // set 3
    std::unique_ptr<rhi::Sampler> nearest_;
    std::unique_ptr<rhi::Pipeline> pipeline_;
    CachedBindGroup group_;
};

}  // namespace hm::renderer
