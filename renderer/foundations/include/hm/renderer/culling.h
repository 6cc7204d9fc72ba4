// Per-view culling of the scene's instances on the CPU (issue 31): the camera, each shadow
// cascade and each punctual shadow layer draw only the instances whose world bounds meet their
// volume. Culling only drops instances that cannot produce a fragment of the view, and keeps the
// remaining instances in the same order, so a culled image equals the unculled one pixel for
// pixel and the EQUAL prepass and the forward pass (which share the camera's list) see the same
// geometry.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace hm::renderer {

struct DrawCall;
class GpuCuller;

// An axis-aligned box in world space.
struct Bounds {
    glm::vec3 lo{0.0f}, hi{0.0f};
};

// Where a view can see: up to six planes (world space; inside where dot(xyz, p) + w >= 0) and
// an optional sphere (a punctual light's range).
struct CullVolume {
    std::array<glm::vec4, 6> planes{};
    uint32_t plane_count = 0;
    glm::vec4 sphere{0.0f, 0.0f, 0.0f, -1.0f};  // w < 0: no sphere
    // Single-sample views: the view-projection and the viewport's size in pixels. A box whose
    // projection (entirely in front of the eye) contains no pixel centre covers no sample, so
    // no triangle inside it can produce a fragment: sub-pixel instances are dropped. Off
    // (viewport 0) for multisampled views, whose samples are not at the centres, and never
    // applied to points and lines (a one-pixel point or line covers the centres within half a
    // pixel of it).
    glm::mat4 view_projection{1.0f};
    glm::vec2 viewport{0.0f};
    // Pixels the projection is widened by for the rasterizer's vertex snapping: snap_margin of
    // the device's DeviceInfo::subpixel_bits (twice the largest move). The default is that of
    // the 4 bits every API allows.
    float snap = 1.0f / 16.0f;
    // Whether the near plane is one of the planes (a camera's volume, not a caster volume).
    // GpuCuller derives the planes from view_projection and this, as the two functions below do.
    bool near_plane = true;
    // Whether the box is surely outside (conservative: false when unsure).
    bool outside(const Bounds& b) const;
    // Whether the box is surely inside every plane and the sphere.
    bool inside(const Bounds& b) const;
    // Whether the box's projection surely contains no pixel centre (false without a viewport):
    // the projected corners, each widened by a bound of the float error of its clip position
    // here and in the vertex shader, and the whole by `snap`.
    bool covers_no_sample(const Bounds& b) const;
};

// CullVolume::snap for a rasterizer of `subpixel_bits` (DeviceInfo::subpixel_bits): 2^-bits
// pixels, twice the half step a vertex may move when it is snapped to the sub-pixel grid.
float snap_margin(uint32_t subpixel_bits);

// The camera's volume: the six planes of its view-projection (reverse-Z clip space, 0 <= z <= w;
// an infinite far plane is left out).
CullVolume camera_volume(const glm::mat4& view_projection, glm::vec2 viewport = glm::vec2(0.0f));
// A shadow layer's caster volume: the side planes and the far plane of its view-projection but
// not the near plane (casters drawn with depth clamp cast from between the light and the near
// plane), and, when range > 0, the light's range sphere: a caster outside it cannot occlude a
// receiver the light reaches.
CullVolume caster_volume(const glm::mat4& view_projection, glm::vec2 viewport, glm::vec3 light = glm::vec3(0.0f), float range = 0.0f);

// One view's draws: for each of the scene's batches (GpuScene::batches(), same indices) the
// draws of its instances that meet the view, split into runs of consecutive instances. Or,
// culled on the GPU (gpu set, batches empty): view gpu_view's indirect records of the culler.
struct ViewDraws {
    std::vector<std::vector<DrawCall>> batches;
    uint64_t instances = 0;  // instances drawn (those in view and the gaps drawn with them)
    uint64_t draws = 0;      // draw calls recorded (GPU: indirect records)
    const GpuCuller* gpu = nullptr;
    uint32_t gpu_view = 0;
};

// Instances per cluster of the two-level test: a cluster's box is tested first, its instances
// only when the box straddles the volume.
inline constexpr uint32_t kCullClusterSize = 64;
// Culled instances between two visible ones that are drawn anyway rather than starting a new
// draw: a draw costs a software rasteriser more than a few culled instances' vertices.
inline constexpr uint32_t kCullMaxGap = 16;

}  // namespace hm::renderer
