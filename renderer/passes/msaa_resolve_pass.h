// MSAA resolve: the multisampled HDR colour that the forward, sky and transparent passes drew
// ("hdr_msaa") averaged into the single-sample "hdr" that tonemapping samples. A render pass
// that draws nothing: loading the target and resolving it at the end is the whole of it
// (rhi::ColorAttachment::resolve). Exists only when RenderSettings::msaa > 1.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

class MsaaResolvePass {
public:
    explicit MsaaResolvePass(PassServices) {}
    static PassNeed need(const FrameInputs& in);
    // Returns what tonemapping samples: the resolve of `hdr`, or `hdr` itself without MSAA (the
    // pass is then not added: the report's row says why, and nothing is allocated).
    FgTexture add(FrameGraph& graph, const FrameInputs& in, FgTexture hdr);
    void rebuild_pipelines() {}  // none: the resolve is the render pass's own
};

}  // namespace hm::renderer
