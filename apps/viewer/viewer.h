// hm_viewer: the desktop viewer. One Viewer owns the window, the device, the renderer and the
// panel; frame() renders the scene into an offscreen RGBA8_SRGB target exactly as hm_render
// does (so a screenshot of it matches the headless render bit for bit), then composites that
// target and the ImGui panel into the swapchain image with renderer::ImguiPass (one RHI pass,
// identical on both backends).
#pragma once

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "camera_controller.h"
#include "hm/renderer/imgui_pass.h"
#include "hm/renderer/renderer.h"
#include "hm/frontend/options.h"
#include "window.h"

namespace hm::viewer {

struct ViewerOptions {
    frontend::Options common;          // the same scene / camera / size / env options as hm_render
    std::string script;                // run these steps, then exit with their status
    std::filesystem::path shader_dir;  // sources for hot reload
    bool watch_shaders = false;
    bool vsync = true;
    bool hide_panel = false;
};

class Viewer {
public:
    explicit Viewer(ViewerOptions opt);
    ~Viewer();

    // The interactive loop until the window closes (Esc).
    void run();

    // ---- steps (keys, panel buttons and the script all call these) ----
    // Renders and presents one frame; returns false if it was skipped (minimised).
    bool frame(double dt = 1.0 / 60.0);
    bool should_close() const;
    void request_close();
    // PNG of the scene image of the last frame (no panel): what hm_render writes.
    void screenshot(const std::filesystem::path& path);
    // PNG of the whole window: scene plus panel, composited offscreen.
    void screenshot_window(const std::filesystem::path& path);
    // Recompiles every shader from the shader dir; errors are shown in the window. Returns them.
    std::vector<std::string> reload_shaders();
    // Asks the window system for a new size and waits (bounded) for it to arrive.
    bool resize_window(uint32_t w, uint32_t h);
    // Minimise / restore. Without a window manager (Xvfb) iconify does nothing, so the
    // zero-sized framebuffer a minimised window has is simulated: same code path.
    void minimize();
    void restore();
    bool minimized() const;
    void select_camera(int index);  // -1: the initial (hm_render) camera, -2: frame the scene
    CameraController& camera() { return camera_; }
    renderer::RenderSettings& settings() { return settings_; }
    void set_quality(renderer::Quality q);
    const renderer::FrameResult& last_frame() const { return last_; }
    const std::vector<std::string>& shader_errors() const { return shader_errors_; }
    std::vector<std::string> take_messages();  // validation messages seen since the last call
    uint64_t message_count() const { return message_count_; }
    const std::filesystem::path& shader_dir() const { return opt_.shader_dir; }
    const std::string& script() const { return opt_.script; }
    void set_watch_shaders(bool on) { opt_.watch_shaders = on; }
    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }
    rhi::Device& device() { return *device_; }
    uint64_t live_objects() const { return device_->live_objects(); }
    const std::vector<uint8_t>& last_pixels();  // RGBA8 of the last scene image
    void on_key(int key, int mods);             // one-shot keys (GLFW key codes)
    // The timeline: pose the scene with glTF animation `index` (-1: rest pose) at `time`
    // seconds; the next frame draws it (vertices, instances and shadows from the new pose).
    void set_animation(int index, double time);
    // KHR_materials_variants: shows variant `name` (empty: none) by loading the file again with
    // it (the loaded scene keeps only the chosen materials), keeping the view and the pose.
    void select_variant(const std::string& name);
    void set_playing(bool on) { playing_ = on; }

private:
    void on_resize(uint32_t w, uint32_t h);
    void handle_input(double dt);
    void build_panel();
    void collect_ui(std::vector<renderer::UiDrawList>& out);
    void poll_shader_files();
    void pump_messages();
    std::filesystem::path next_screenshot_path(const char* what);

    void apply_pose();

    ViewerOptions opt_;
    scene::Scene scene_;
    scene::Scene rest_;  // the loaded scene before posing, without images (the timeline poses copies)
    int animation_ = -1;
    double anim_time_ = 0.0;
    bool playing_ = false, pose_dirty_ = false;
    std::unique_ptr<Window> window_;
    std::unique_ptr<rhi::Device> device_;
    std::unique_ptr<renderer::Renderer> renderer_;
    std::unique_ptr<renderer::ImguiPass> ui_pass_;
    std::unique_ptr<rhi::Swapchain> swapchain_;
    std::unique_ptr<rhi::Texture> scene_image_;  // RGBA8_SRGB, the window's size
    std::unique_ptr<rhi::Texture> font_;
    uint32_t width_ = 0, height_ = 0;
    bool simulated_minimize_ = false;
    bool imgui_ready_ = false;

    CameraController camera_;
    renderer::RenderSettings settings_;
    renderer::Quality quality_ = renderer::Quality::High;
    renderer::FrameResult last_;
    renderer::FrameResult pending_;  // submitted, results not yet taken
    double frame_ms_ = 0.0;
    std::vector<std::string> shader_errors_;
    std::string status_line_;
    std::vector<std::string> messages_;
    uint64_t message_count_ = 0;
    std::vector<uint8_t> pixels_;
    bool pixels_valid_ = false;
    uint32_t screenshot_counter_ = 0;
    bool want_screenshot_ = false, want_window_screenshot_ = false;
    std::map<std::string, std::filesystem::file_time_type> shader_times_;
    std::chrono::steady_clock::time_point last_watch_{};
    double last_cursor_x_ = 0, last_cursor_y_ = 0;
    bool show_panel_ = true;
    bool reference_view_ = false;  // T: the path-traced reference of the same camera
    int gltf_camera_ = -1;
};

// Runs a script of viewer steps (see apps/viewer/README in --help); returns the exit status.
int run_script(Viewer& v, const std::filesystem::path& script);

}  // namespace hm::viewer
