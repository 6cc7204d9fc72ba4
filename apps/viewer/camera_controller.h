// Orbit and fly camera for the viewer. Until the user moves it, the camera is exactly the one
// hm_render would use (frontend::pick_camera), so a screenshot matches the headless render.
#pragma once

#include <functional>

#include <glm/glm.hpp>

#include "hm/renderer/camera.h"
#include "hm/scene/scene.h"

namespace hm::viewer {

enum class CameraMode { Orbit, Fly };

class CameraController {
public:
    // A view as a function of the viewport's aspect ratio (it is re-evaluated on resize).
    using ViewFn = std::function<renderer::CameraView(float aspect)>;
    // The view to start from (and to return to with reset()); bounds give speeds and planes.
    void set_initial(ViewFn initial, glm::vec3 bmin, glm::vec3 bmax);
    // Adopts `view` (a glTF camera, the framing) as the current, still unmoved, view.
    void set_view(ViewFn view);
    void reset() { set_view(initial_); }

    CameraMode mode() const { return mode_; }
    void set_mode(CameraMode m);

    // Orbit: degrees around the target; pan in fractions of the distance; zoom factor > 0.
    void orbit(float dyaw_deg, float dpitch_deg);
    void pan(float dx, float dy);
    void zoom(float factor);
    // Fly: look in degrees, move in world units along (right, up, forward).
    void look(float dyaw_deg, float dpitch_deg);
    void move(glm::vec3 right_up_forward);
    float move_speed() const { return radius_ * 0.8f; }  // units per second

    // The camera for a viewport of this aspect ratio.
    renderer::CameraView view(float aspect);
    bool moved() const { return moved_; }

private:
    void adopt_free_camera(float aspect);
    glm::vec3 forward() const;

    ViewFn initial_;
    ViewFn fixed_;         // the unmoved view
    float aspect_ = 1.0f;  // of the last view() call
    bool moved_ = false;
    CameraMode mode_ = CameraMode::Orbit;
    glm::vec3 center_{0.0f};
    float radius_ = 1.0f;
    // Free camera: eye, yaw/pitch (radians; yaw 0 looks down -Z), orbit distance to the target.
    glm::vec3 eye_{0.0f};
    float yaw_ = 0.0f, pitch_ = 0.0f, distance_ = 1.0f, yfov_ = 0.8f;
};

}  // namespace hm::viewer
