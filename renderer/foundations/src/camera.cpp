#include "hm/renderer/camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace hm::renderer {

glm::mat4 perspective_reverse_z(float yfov, float aspect, float n, float f) {
    const float g = 1.0f / std::tan(yfov * 0.5f);
    glm::mat4 p(0.0f);
    p[0][0] = g / aspect;
    p[1][1] = -g;  // Y flip: +Y up in view space lands on the top rows
    p[2][3] = -1.0f;
    if (f <= 0.0f) {  // infinite: depth = n / -z
        p[2][2] = 0.0f;
        p[3][2] = n;
    } else {  // depth(-n) = 1, depth(-f) = 0
        p[2][2] = n / (f - n);
        p[3][2] = n * f / (f - n);
    }
    return p;
}

glm::mat4 ortho_reverse_z(float l, float r, float b, float t, float n, float f) {
    glm::mat4 p(1.0f);
    p[0][0] = 2.0f / (r - l);
    p[1][1] = 2.0f / (t - b);
    p[3][0] = -(r + l) / (r - l);
    p[3][1] = -(t + b) / (t - b);
    // depth(-n) = 1, depth(-f) = 0: depth = (z + f) / (f - n)
    p[2][2] = 1.0f / (f - n);
    p[3][2] = f / (f - n);
    return p;
}

glm::mat4 ortho_reverse_z_flipped(float l, float r, float b, float t, float n, float f) {
    glm::mat4 p = ortho_reverse_z(l, r, b, t, n, f);
    p[1][1] = -p[1][1];
    p[3][1] = -p[3][1];
    return p;
}

CameraView look_at(glm::vec3 eye, glm::vec3 target, float yfov, float aspect, float znear, float zfar) {
    CameraView v;
    glm::vec3 up(0, 1, 0);
    if (std::abs(glm::dot(glm::normalize(target - eye), up)) > 0.999f) up = glm::vec3(0, 0, 1);
    v.view = glm::lookAt(eye, target, up);
    v.projection = perspective_reverse_z(yfov, aspect, znear, zfar);
    v.position = eye;
    v.znear = znear;
    v.zfar = zfar;
    v.yfov = yfov;
    v.aspect = aspect;
    return v;
}

CameraView frame_bounds(glm::vec3 bmin, glm::vec3 bmax, float aspect) {
    const glm::vec3 center = (bmin + bmax) * 0.5f;
    const float radius = std::max(glm::length(bmax - bmin) * 0.5f, 1e-3f);
    const float yfov = 0.8f;
    const float fov = std::min(yfov, 2.0f * std::atan(std::tan(yfov * 0.5f) * aspect));
    const float dist = radius / std::sin(fov * 0.5f);
    const glm::vec3 dir = glm::normalize(glm::vec3(0.55f, 0.45f, 1.0f));
    const float znear = std::max(dist - radius * 1.5f, dist * 1e-3f);
    return look_at(center + dir * dist, center, yfov, aspect, znear, dist + radius * 2.0f);
}

CameraView from_scene_camera(const scene::Camera& cam, float viewport_aspect, glm::vec3 bmin, glm::vec3 bmax) {
    CameraView v;
    v.view = glm::inverse(cam.world);
    v.position = glm::vec3(cam.world[3]);
    v.aspect = cam.aspect > 0.0f ? cam.aspect : viewport_aspect;
    v.znear = cam.znear;
    v.perspective = cam.perspective;
    if (cam.perspective) {
        v.yfov = cam.yfov;
        v.zfar = cam.zfar;
        v.projection = perspective_reverse_z(cam.yfov, v.aspect, cam.znear, cam.zfar);
    } else {
        const float zfar = cam.zfar > 0.0f ? cam.zfar : cam.znear + 2.0f * glm::length(bmax - bmin) + 1.0f;
        v.zfar = zfar;
        v.projection = ortho_reverse_z_flipped(-cam.xmag, cam.xmag, -cam.ymag, cam.ymag, cam.znear, zfar);
    }
    return v;
}

}  // namespace hm::renderer
