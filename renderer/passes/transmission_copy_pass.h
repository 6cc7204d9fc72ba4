// The opaque scene behind transmissive surfaces (KHR_materials_transmission: "what is behind a
// transmissive surface is the opaque scene"): after the opaque forward pass and the sky, and
// before the transparent pass draws the transmissive and blended surfaces, the HDR colour is
// copied into "transmission_copy" (RGBA16F, the frame's size, a full mip chain that the
// transmissive shader reads at a roughness-dependent LOD to blur what it sees).
//   "transmission_resolve" under MSAA: a render pass that draws nothing and resolves the
//                          multisampled HDR target into "transmission_source" (single-sample);
//   "transmission_copy"    a compute pass writing every mip as a box average of the source
//                          (shaders/transmission_copy.comp), each level from the source.
// Both are added only when a drawn material uses transmission (GpuScene::has_transmission), the
// resolve only under MSAA; otherwise nothing is allocated and the report's rows say why
// (need, resolve_need; pass_table.h).
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct TransmissionCopyOutputs {
    FgTexture hdr;   // the newest version of the HDR target (the resolve loads and stores it)
    FgTexture copy;  // "transmission_copy"; invalid when the scene has no transmission
};

class TransmissionCopyPass {
public:
    explicit TransmissionCopyPass(PassServices s);
    static PassNeed need(const FrameInputs& in);
    // "transmission_resolve": only under MSAA, when the copy is needed.
    static PassNeed resolve_need(const FrameInputs& in);
    // hdr: the newest version after the sky (multisampled "hdr_msaa" under MSAA).
    TransmissionCopyOutputs add(FrameGraph& graph, const FrameInputs& in, FgTexture hdr);
    void rebuild_pipelines() { pipeline_.reset(); }
    // Mips of the copy for a frame of this size (a full chain down to 1 x 1).
    static uint32_t mip_count(uint32_t width, uint32_t height);

private:
    struct CopyData {
        FgTexture source, copy;
    };
    PassServices s_;
    std::unique_ptr<rhi::BindGroupLayout> layout_;
    std::unique_ptr<rhi::Sampler> nearest_;
    std::unique_ptr<rhi::Pipeline> pipeline_;
    std::vector<CachedBindGroup> groups_;  // one per mip
};

}  // namespace hm::renderer
