// The raster frame: the graph of one rasterised frame of the current scene, pass by pass in
// the order a frame records them (pass_table.h lists the same order for the report), the
// skinning pass's decision, and the frame's report rows for passes that did not run.
#pragma once

#include <chrono>

#include "hm/renderer/renderer.h"

namespace hm::renderer {

class FrameContext;
class SceneResidency;

class RasterFrame {
public:
    RasterFrame(FrameContext& frame, SceneResidency& scenes) : frame_(frame), scenes_(scenes) {}

    // Renderer::render; cpu_start is when the frame began.
    FrameResult render(std::chrono::steady_clock::time_point cpu_start, const CameraView& camera, const RenderSettings& settings,
                       const rhi::Texture& output, bool read_output);

private:
    // Whether the skinning pass runs this frame; poses on the CPU instead under Skinning::Cpu.
    PassNeed skinning_need(ResidentScene& scene, const RenderSettings& settings);

    FrameContext& frame_;
    SceneResidency& scenes_;
};

}  // namespace hm::renderer
