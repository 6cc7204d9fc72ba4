// Camera math in the RHI's clip convention: the Y flip lives in the projection (clip y = -1 is
// the top row on every backend), depth is reverse-Z in [0, 1] (near = 1, far or infinity = 0).
#pragma once

#include <glm/glm.hpp>

#include "hm/scene/scene.h"

namespace hm::renderer {

struct CameraView {
    glm::mat4 view{1.0f};
    glm::mat4 projection{1.0f};
    glm::vec3 position{0.0f};
    float znear = 0.1f;
    float zfar = 0.0f;  // 0 = infinite
    float yfov = 0.8f;
    float aspect = 1.0f;
    bool perspective = true;
};

// Reverse-Z perspective with Y flip; zfar = 0 gives an infinite far plane.
glm::mat4 perspective_reverse_z(float yfov, float aspect, float znear, float zfar);
// Reverse-Z orthographic over [l,r] x [b,t] x [-znear, -zfar] in view space (no Y flip: used
// for shadow maps, which are sampled with the same convention they are rendered with).
glm::mat4 ortho_reverse_z(float l, float r, float b, float t, float znear, float zfar);
// Same, with the Y flip, for orthographic scene cameras.
glm::mat4 ortho_reverse_z_flipped(float l, float r, float b, float t, float znear, float zfar);

CameraView look_at(glm::vec3 eye, glm::vec3 target, float yfov, float aspect, float znear, float zfar);
// Frames the bounds from a three-quarter view above, the whole box in view.
CameraView frame_bounds(glm::vec3 bmin, glm::vec3 bmax, float aspect);
CameraView from_scene_camera(const scene::Camera& cam, float viewport_aspect, glm::vec3 bmin, glm::vec3 bmax);

}  // namespace hm::renderer
