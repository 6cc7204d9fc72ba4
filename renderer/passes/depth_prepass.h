// Depth prepass: opaque geometry first (no discard: early-Z guaranteed), then alpha-masked
// geometry in its own pipeline. Writes reverse-Z depth (GREATER) and, when a later pass
// needs them, the world-space shading normal (RGB10A2) and roughness (R8). Under MSAA
// (RenderSettings::msaa > 1) it renders multisampled targets ("depth_msaa", ...) and resolves
// them at its end into the single-sample ones the screen-space passes sample: depth by the
// RHI's depth rule (one sample's depth, never a blend of two surfaces, so GTAO and contact
// shadows see a real surface at every pixel), normal and roughness averaged.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct PrepassOutputs {
    FgTexture depth, normal, roughness;  // single-sample, sampled; normal/roughness invalid when not requested
    // The depth attachment the forward, sky and transparent passes test against: `depth` itself
    // without MSAA, else the multisampled target `depth` was resolved from.
    FgTexture target_depth;
};

class DepthPrepass {
public:
    explicit DepthPrepass(PassServices s) : s_(s) {}
    // The pass's data is its outputs. sampled_depth: a later pass samples `depth` (under MSAA
    // the resolve exists only then; without it `depth` is the multisampled target_depth).
    FgPass<PrepassOutputs> add(FrameGraph& graph, const FrameInputs& in, bool with_normals, bool sampled_depth);
    void rebuild_pipelines();

private:
    // gpu: the vertex shader reads the instance-cull pass's visible list (depth_prepass_gpu_cull.vert).
    std::unique_ptr<rhi::Pipeline> build(const DrawBatch& batch, bool masked, bool with_normals, bool gpu);
    PassServices s_;
    PipelineVariants opaque_[2][2], masked_[2][2];  // [gpu][with_normals]
    uint32_t samples_ = 1;                          // of the pipelines in opaque_ / masked_
};

}  // namespace hm::renderer
