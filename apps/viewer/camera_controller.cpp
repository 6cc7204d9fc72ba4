#include "camera_controller.h"

#include <algorithm>
#include <cmath>

namespace hm::viewer {

void CameraController::set_initial(ViewFn initial, glm::vec3 bmin, glm::vec3 bmax) {
    initial_ = initial;
    center_ = (bmin + bmax) * 0.5f;
    radius_ = std::max(glm::length(bmax - bmin) * 0.5f, 1e-3f);
    set_view(initial);
}

void CameraController::set_view(ViewFn v) {
    fixed_ = std::move(v);
    moved_ = false;
}

void CameraController::set_mode(CameraMode m) {
    adopt_free_camera(aspect_);
    mode_ = m;
}

glm::vec3 CameraController::forward() const {
    return glm::vec3(std::cos(pitch_) * std::sin(yaw_), std::sin(pitch_), -std::cos(pitch_) * std::cos(yaw_));
}

// Derives eye / yaw / pitch / orbit distance from the fixed view the first time it moves.
void CameraController::adopt_free_camera(float aspect) {
    if (moved_) return;
    const renderer::CameraView fixed = fixed_(aspect);
    const glm::mat4 inv = glm::inverse(fixed.view);
    eye_ = glm::vec3(inv[3]);
    const glm::vec3 f = glm::normalize(-glm::vec3(inv[2]));
    pitch_ = std::asin(std::clamp(f.y, -1.0f, 1.0f));
    yaw_ = std::atan2(f.x, -f.z);
    distance_ = glm::dot(center_ - eye_, f);
    if (distance_ < radius_ * 0.1f) distance_ = radius_;
    yfov_ = fixed.perspective ? fixed.yfov : 0.8f;
    moved_ = true;
}

void CameraController::orbit(float dyaw, float dpitch) {
    adopt_free_camera(aspect_);
    const glm::vec3 target = eye_ + forward() * distance_;
    yaw_ += glm::radians(dyaw);
    pitch_ = std::clamp(pitch_ - glm::radians(dpitch), -1.55f, 1.55f);
    eye_ = target - forward() * distance_;
}

void CameraController::pan(float dx, float dy) {
    adopt_free_camera(aspect_);
    const glm::vec3 f = forward();
    const glm::vec3 right = glm::normalize(glm::cross(f, glm::vec3(0, 1, 0)));
    const glm::vec3 up = glm::cross(right, f);
    eye_ += (-right * dx + up * dy) * distance_;
}

void CameraController::zoom(float factor) {
    adopt_free_camera(aspect_);
    const glm::vec3 target = eye_ + forward() * distance_;
    distance_ = std::clamp(distance_ * factor, radius_ * 0.01f, radius_ * 100.0f);
    eye_ = target - forward() * distance_;
}

void CameraController::look(float dyaw, float dpitch) {
    adopt_free_camera(aspect_);
    yaw_ += glm::radians(dyaw);
    pitch_ = std::clamp(pitch_ - glm::radians(dpitch), -1.55f, 1.55f);
}

void CameraController::move(glm::vec3 ruf) {
    adopt_free_camera(aspect_);
    const glm::vec3 f = forward();
    const glm::vec3 right = glm::normalize(glm::cross(f, glm::vec3(0, 1, 0)));
    eye_ += right * ruf.x + glm::vec3(0, 1, 0) * ruf.y + f * ruf.z;
}

renderer::CameraView CameraController::view(float aspect) {
    aspect_ = aspect;
    if (!moved_) return fixed_(aspect);
    // Reverse-Z with an infinite far plane: the near plane can be small and stay precise.
    const float znear = std::max(radius_ * 1e-3f, 1e-4f);
    return renderer::look_at(eye_, eye_ + forward(), yfov_, aspect, znear, 0.0f);
}

}  // namespace hm::viewer
