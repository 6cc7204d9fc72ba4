// Instance culling on the GPU (issue 31): first in the frame, one compute pass culls every
// view's instances (the camera, each shadow cascade, each punctual shadow layer) with the
// scene's GpuCuller and writes each view's visible list and indirect records, which the shadow,
// depth prepass and opaque forward passes then draw (draw_batches). The prepass and the forward
// pass draw the camera's one list, so the EQUAL test sees identical geometry. It runs only when
// the frame culls on the GPU (FrameDraws::gpu; RenderSettings::culling); its reason names the
// path either way.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct InstanceCullData {
    FgBuffer visible;  // the visible lists, the version this pass wrote
};

class InstanceCullPass {
public:
    explicit InstanceCullPass(PassServices s) : s_(s) {}
    FgPass<InstanceCullData> add(FrameGraph& graph, const FrameInputs& in);
    void rebuild_pipelines() {}

private:
    PassServices s_;
};

}  // namespace hm::renderer
