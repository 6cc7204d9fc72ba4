// GPU skinning and morph targets (issue 17): one compute pass, first in the frame, that writes
// the posed vertices of every skinned or morphed instance into the scene's vertex buffer, the
// buffer the shadow, depth prepass, forward and transparent passes then draw from (the RHI
// orders all memory between passes). Inputs made once per scene (GpuDeformation): the jobs,
// joint influences and morph deltas; per pose only the joint matrices and morph weights.
// The equations are the CPU reference's (scene::deformed_vertices; shaders/skinning.comp).
// It runs only when the scene has deformed instances, RenderSettings::skinning is Gpu and the
// buffer does not already hold the pose; a static scene allocates nothing of it.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct SkinningData {
    FgBuffer vertices;  // the posed vertex buffer, the version this pass wrote
};

class SkinningPass {
public:
    explicit SkinningPass(PassServices s);
    // `need`: Renderer decides it (scene, settings, and whether the buffer holds the pose).
    FgPass<SkinningData> add(FrameGraph& graph, const FrameInputs& in, PassNeed need);
    void rebuild_pipelines() { pipeline_.reset(); }
    const rhi::BindGroupLayout& layout() const { return *layout_; }

private:
    const rhi::Pipeline& pipeline();
    PassServices s_;
    std::unique_ptr<rhi::BindGroupLayout> layout_;
    std::unique_ptr<rhi::Pipeline> pipeline_;
};

}  // namespace hm::renderer
