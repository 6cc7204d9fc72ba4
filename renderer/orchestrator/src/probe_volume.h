// ProbeVolume: the current scene's irradiance probe grid (RenderSettings::probes,
// docs/accuracy.md "Irradiance probes"). The path tracer traces the light arriving at each probe
// from 256 cells of equal solid angle (ReferenceSettings::probes, the probe atlas); the means
// are projected here into L2 SH of the irradiance and uploaded for the forward pass (set 2,
// binding 11). Baked when a frame asks for probes and the grid held was baked for another scene
// (upload), environment or lighting; a new pose of the same scene keeps it (static light: an
// animation is not traced every frame). Released when probes are off, so a frame without them
// holds nothing of them.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "hm/renderer/renderer.h"

namespace hm::renderer {

class FrameContext;
class SceneResidency;
class ReferenceRenderer;

// The L2 SH irradiance of one probe's atlas tile: `cells` holds the mean radiance (rgb) of each
// of its kProbeTile^2 cells, row-major (x: azimuth about +Y, y: cos(theta) from +1 to -1). The
// cosine lobe and 1/pi are folded in as for the environment's SH (ibl.cpp), so the forward pass
// evaluates both the same way.
std::array<glm::vec4, 9> project_probe_cells(const std::vector<glm::vec3>& cells);

class ProbeVolume {
public:
    ProbeVolume(FrameContext& frame, SceneResidency& scenes, ReferenceRenderer& reference)
        : frame_(frame), scenes_(scenes), reference_(reference) {}
    // The grid for this frame: baked now when needed (waits for the device), null when probes
    // are off (and then the grid held is freed).
    const rhi::Buffer* prepare(const CameraView& camera, const RenderSettings& settings);
    const ProbeInfo& info() const { return info_; }
    void release();

private:
    struct Key {
        uint64_t scene = 0, environment = 0;
        glm::vec4 env{0.0f};      // rotation, intensity, multiscatter, LUT size
        glm::vec4 ambient{0.0f};  // rgb
        glm::uvec4 probes{0u};    // resolution, samples, max bounces, LUT samples
        bool operator==(const Key&) const = default;
    };
    FrameContext& frame_;
    SceneResidency& scenes_;
    ReferenceRenderer& reference_;
    std::unique_ptr<rhi::Buffer> buffer_;
    Key key_{};
    ProbeInfo info_{};
};

}  // namespace hm::renderer
