// Depth prepass: opaque geometry first (no discard: early-Z guaranteed), then alpha-masked
// geometry in its own pipeline. Writes reverse-Z depth (GREATER) and, when a later pass
// needs them, the world-space shading normal (RGB10A2) and roughness (R8).
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct PrepassOutputs {
    FgTexture depth, normal, roughness;  // normal/roughness invalid when not requested
};

class DepthPrepass {
public:
    explicit DepthPrepass(PassServices s) : s_(s) {}
    // The pass's data is its outputs.
    FgPass<PrepassOutputs> add(FrameGraph& graph, const FrameInputs& in, bool with_normals);
    void rebuild_pipelines();

private:
    std::unique_ptr<rhi::Pipeline> build(const DrawBatch& batch, bool masked, bool with_normals);
    PassServices s_;
    PipelineVariants opaque_[2], masked_[2];  // [with_normals]
};

}  // namespace hm::renderer
