#include "viewer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <stb/stb_image_write.h>

#include "hm/frontend/atomic_output.h"
#include "hm/scene/animation.h"

namespace hm::viewer {
namespace {

using clock = std::chrono::steady_clock;

void key_callback(GLFWwindow* w, int key, int scancode, int action, int mods);
void scroll_callback(GLFWwindow* w, double dx, double dy);

// Screenshots go through the same all-or-nothing writer as hm_render (hm/frontend/atomic_output.h).
void write_png(const std::filesystem::path& path, uint32_t w, uint32_t h, const void* rgba) {
    frontend::write_outputs({{path, frontend::encode_png(static_cast<const uint8_t*>(rgba), w, h)}});
}

bool is_shader_file(const std::filesystem::path& p) {
    const auto e = p.extension();
    return e == ".vert" || e == ".frag" || e == ".comp" || e == ".glsl";
}

}  // namespace

Viewer::Viewer(ViewerOptions opt) : opt_(std::move(opt)) {
    frontend::Options& o = opt_.common;
    rest_ = frontend::load_rest_scene(o);
    scene_ = rest_;
    frontend::pose_scene(scene_, o.animation, o.animation_time);
    animation_ = o.animation;
    anim_time_ = o.animation_time;
    rest_.images.clear();  // the renderer keeps the textures; poses need geometry only
    rest_.environment.reset();
    frontend::print_scene_warnings(scene_, "hm_viewer");
    window_ = std::make_unique<Window>(o.backend, o.width, o.height, "Himalaya - " + scene_.name + " (" + rhi::to_string(o.backend) + ")");
    window_->set_vsync(opt_.vsync);
    glfwSetWindowUserPointer(window_->handle(), this);

    rhi::DeviceDesc desc = frontend::device_desc(o);
    if (o.backend == rhi::Backend::GL) desc.gl_context = rhi::GlContext::External;  // the window's context
    desc.window = window_->window_system();
    device_ = rhi::create_device(desc);
    const auto& info = device_->info();
    std::printf("device: %s | %s | %s (%s)\n", rhi::to_string(info.backend), info.api_version.c_str(), info.device_name.c_str(),
                info.context.c_str());

    renderer_ = std::make_unique<renderer::Renderer>(*device_);
    settings_ = frontend::render_settings(o);
    renderer_->set_scene(scene_, frontend::scene_options(o, settings_));
    ui_pass_ = std::make_unique<renderer::ImguiPass>(*device_);
    renderer::parse_quality(o.quality, quality_);
    show_panel_ = !opt_.hide_panel;

    // The start view is exactly hm_render's for the same options, at whatever size the window has.
    auto initial = [this](float) {
        frontend::Options sized = opt_.common;
        sized.width = std::max(width_, 1u);
        sized.height = std::max(height_, 1u);
        return frontend::pick_camera(sized, scene_);
    };
    camera_.set_initial(initial, scene_.bounds_min, scene_.bounds_max);

    // Dear ImGui: the GLFW platform backend from libimgui-dev; drawing goes through ImguiPass.
    // Our callbacks are installed first: ImGui's chain to them.
    glfwSetKeyCallback(window_->handle(), key_callback);
    glfwSetScrollCallback(window_->handle(), scroll_callback);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // no imgui.ini: every start looks the same
    ImGui::StyleColorsDark();
    ImGui::GetStyle().Alpha = 0.95f;
    ImGui_ImplGlfw_InitForOther(window_->handle(), true);
    imgui_ready_ = true;
    unsigned char* px = nullptr;
    int fw = 0, fh = 0;
    io.Fonts->GetTexDataAsRGBA32(&px, &fw, &fh);
    font_ = device_->create_texture({.format = rhi::Format::RGBA8, .width = uint32_t(fw), .height = uint32_t(fh), .name = "imgui font"});
    device_->write_texture(*font_, 0, 0, std::as_bytes(std::span(px, size_t(fw) * fh * 4)));
    io.Fonts->SetTexID(const_cast<rhi::Texture*>(font_.get()));

    uint32_t w = 0, h = 0;
    window_->framebuffer_size(w, h);
    swapchain_ = device_->create_swapchain(std::max(w, 1u), std::max(h, 1u), opt_.vsync);
    on_resize(w, h);
    if (std::filesystem::is_directory(opt_.shader_dir))
        for (const auto& e : std::filesystem::recursive_directory_iterator(opt_.shader_dir))
            if (is_shader_file(e.path())) shader_times_[e.path().string()] = e.last_write_time();
    pump_messages();
}

Viewer::~Viewer() {
    if (device_) device_->wait_idle();
    if (imgui_ready_) {
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
    }
    // Device objects before the device, the device before the window (its surface / context).
    swapchain_.reset();
    scene_image_.reset();
    font_.reset();
    ui_pass_.reset();
    renderer_.reset();
    if (device_) {
        for (const auto& m : device_->take_messages()) std::fprintf(stderr, "validation: %s\n", m.text.c_str());
    }
    device_.reset();
    window_.reset();
}

void Viewer::on_resize(uint32_t w, uint32_t h) {
    device_->wait_idle();
    width_ = w;
    height_ = h;
    scene_image_.reset();
    pixels_valid_ = false;
    swapchain_->resize(w, h);
    if (w == 0 || h == 0) return;
    scene_image_ = device_->create_texture({.format = rhi::Format::RGBA8_SRGB,
                                            .width = w,
                                            .height = h,
                                            .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                            .name = "output"});
}

bool Viewer::should_close() const { return glfwWindowShouldClose(window_->handle()); }
void Viewer::request_close() { glfwSetWindowShouldClose(window_->handle(), GLFW_TRUE); }

bool Viewer::minimized() const { return simulated_minimize_ || glfwGetWindowAttrib(window_->handle(), GLFW_ICONIFIED); }

void Viewer::minimize() {
    glfwIconifyWindow(window_->handle());
    const auto until = clock::now() + std::chrono::milliseconds(500);
    while (!glfwGetWindowAttrib(window_->handle(), GLFW_ICONIFIED) && clock::now() < until) glfwWaitEventsTimeout(0.05);
    if (!glfwGetWindowAttrib(window_->handle(), GLFW_ICONIFIED)) simulated_minimize_ = true;  // no window manager
}

void Viewer::restore() {
    simulated_minimize_ = false;
    glfwRestoreWindow(window_->handle());
    const auto until = clock::now() + std::chrono::milliseconds(500);
    while (glfwGetWindowAttrib(window_->handle(), GLFW_ICONIFIED) && clock::now() < until) glfwWaitEventsTimeout(0.05);
}

bool Viewer::resize_window(uint32_t w, uint32_t h) {
    glfwSetWindowSize(window_->handle(), int(w), int(h));
    const auto until = clock::now() + std::chrono::seconds(3);
    uint32_t fw = 0, fh = 0;
    do {
        glfwWaitEventsTimeout(0.02);
        window_->framebuffer_size(fw, fh);
    } while ((fw != w || fh != h) && clock::now() < until);
    return fw == w && fh == h;
}

void Viewer::set_quality(renderer::Quality q) {
    quality_ = q;
    const renderer::IblSettings before = settings_.ibl;
    renderer::apply_quality(settings_, q);
    // The prefilter settings are baked into the environment: re-bake (or load from the cache).
    if (!renderer::same_environment_bake(settings_.ibl, before)) {
        renderer_->set_scene(scene_, frontend::scene_options(opt_.common, settings_));
        pose_dirty_ = true;  // scene_ holds the starting pose
    }
}

void Viewer::select_camera(int index) {
    if (index == -1)
        camera_.reset();
    else if (index == -2)
        camera_.set_view([this](float aspect) { return renderer::frame_bounds(scene_.bounds_min, scene_.bounds_max, aspect); });
    else if (index >= 0 && size_t(index) < scene_.cameras.size())
        camera_.set_view([this, index](float aspect) {
            return renderer::from_scene_camera(scene_.cameras[size_t(index)], aspect, scene_.bounds_min, scene_.bounds_max);
        });
}

std::vector<std::string> Viewer::reload_shaders() {
    auto errors = renderer_->reload_shaders(opt_.shader_dir);
    auto ui_errors = ui_pass_->reload_shaders(opt_.shader_dir);
    errors.insert(errors.end(), ui_errors.begin(), ui_errors.end());
    shader_errors_ = errors;
    status_line_ = errors.empty() ? "shaders reloaded from " + opt_.shader_dir.string()
                                  : std::to_string(errors.size()) + " shader(s) failed: the previous pipelines are kept";
    std::fprintf(stderr, "reload: %s\n", status_line_.c_str());
    for (const auto& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
    pump_messages();
    return errors;
}

void Viewer::poll_shader_files() {
    if (!opt_.watch_shaders || !std::filesystem::is_directory(opt_.shader_dir)) return;
    const auto now = clock::now();
    if (now - last_watch_ < std::chrono::milliseconds(500)) return;
    last_watch_ = now;
    bool changed = false;
    std::error_code ec;
    for (const auto& e : std::filesystem::recursive_directory_iterator(opt_.shader_dir, ec)) {
        if (!is_shader_file(e.path())) continue;
        const auto t = e.last_write_time(ec);
        auto& known = shader_times_[e.path().string()];
        if (known != t) {
            known = t;
            changed = true;
        }
    }
    if (changed) reload_shaders();
}

void Viewer::pump_messages() {
    for (auto& m : device_->take_messages()) {
        std::fprintf(stderr, "validation: %s\n", m.text.c_str());
        messages_.push_back(std::move(m.text));
        ++message_count_;
    }
}

std::vector<std::string> Viewer::take_messages() {
    pump_messages();
    return std::exchange(messages_, {});
}

const std::vector<uint8_t>& Viewer::last_pixels() {
    if (!pixels_valid_) {
        if (!scene_image_) throw std::runtime_error("no scene image (the window is minimised)");
        const auto bytes = device_->read_texture(*scene_image_);
        pixels_.resize(bytes.size());
        std::memcpy(pixels_.data(), bytes.data(), bytes.size());
        pixels_valid_ = true;
    }
    return pixels_;
}

void Viewer::screenshot(const std::filesystem::path& path) {
    const auto& px = last_pixels();
    write_png(path, width_, height_, px.data());
    status_line_ = "wrote " + path.string();
    std::printf("wrote %s (%ux%u, scene image)\n", path.string().c_str(), width_, height_);
}

void Viewer::screenshot_window(const std::filesystem::path& path) {
    if (!scene_image_) throw std::runtime_error("no window image (the window is minimised)");
    auto capture = device_->create_texture({.format = rhi::Format::RGBA8_SRGB,
                                            .width = width_,
                                            .height = height_,
                                            .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                            .name = "window capture"});
    std::vector<renderer::UiDrawList> lists;
    collect_ui(lists);
    const ImGuiIO& io = ImGui::GetIO();
    auto cmd = device_->begin_commands();
    ui_pass_->record(*cmd, *capture, scene_image_.get(), lists, *font_, io.DisplaySize.x, io.DisplaySize.y);
    ui_pass_->submitted(device_->submit(*cmd));
    const auto bytes = device_->read_texture(*capture);
    write_png(path, width_, height_, bytes.data());
    status_line_ = "wrote " + path.string();
    std::printf("wrote %s (%ux%u, window with panel)\n", path.string().c_str(), width_, height_);
}

std::filesystem::path Viewer::next_screenshot_path(const char* what) {
    std::filesystem::path dir = std::filesystem::path(opt_.common.output).parent_path();
    if (dir.empty()) dir = ".";
    char name[64];
    std::snprintf(name, sizeof name, "viewer-%s%03u.png", what, screenshot_counter_++);
    return dir / name;
}

void Viewer::collect_ui(std::vector<renderer::UiDrawList>& out) {
    out.clear();
    const ImDrawData* dd = ImGui::GetDrawData();
    if (!dd || !dd->Valid) return;
    for (int i = 0; i < dd->CmdListsCount; ++i) {
        const ImDrawList* l = dd->CmdLists[i];
        renderer::UiDrawList d;
        d.vertices.resize(size_t(l->VtxBuffer.Size));
        static_assert(sizeof(ImDrawVert) == sizeof(renderer::UiVertex) && sizeof(ImDrawIdx) == 2);
        std::memcpy(d.vertices.data(), l->VtxBuffer.Data, d.vertices.size() * sizeof(ImDrawVert));
        d.indices.assign(l->IdxBuffer.Data, l->IdxBuffer.Data + l->IdxBuffer.Size);
        for (const ImDrawCmd& c : l->CmdBuffer) {
            if (c.UserCallback) continue;
            renderer::UiDrawCmd rc;
            rc.clip[0] = c.ClipRect.x - dd->DisplayPos.x;
            rc.clip[1] = c.ClipRect.y - dd->DisplayPos.y;
            rc.clip[2] = c.ClipRect.z - dd->DisplayPos.x;
            rc.clip[3] = c.ClipRect.w - dd->DisplayPos.y;
            rc.texture = static_cast<const rhi::Texture*>(c.TextureId);
            rc.first_index = c.IdxOffset;
            rc.index_count = c.ElemCount;
            rc.vertex_offset = int32_t(c.VtxOffset);
            d.commands.push_back(rc);
        }
        out.push_back(std::move(d));
    }
}

void Viewer::set_animation(int index, double time) {
    if (index < -1 || index >= int(rest_.animations.size()))
        throw std::runtime_error("animation " + std::to_string(index) + ": the scene has " + std::to_string(rest_.animations.size()) +
                                 " animation(s)");
    animation_ = index;
    anim_time_ = time;
    pose_dirty_ = true;
}

void Viewer::select_variant(const std::string& name) {
    frontend::Options o = opt_.common;
    o.variant = name;
    scene::Scene rest = frontend::load_rest_scene(o);  // throws, naming the file's variants, for a name it lacks
    opt_.common.variant = name;
    rest_ = std::move(rest);
    const std::vector<scene::Camera> cameras = scene_.cameras;  // the pose's, as apply_pose left them
    scene_ = rest_;
    scene_.cameras = cameras;
    rest_.images.clear();
    rest_.environment.reset();
    device_->wait_idle();
    renderer_->set_scene(scene_, frontend::scene_options(opt_.common, settings_));
    pose_dirty_ = true;
    status_line_ = "material variant: " + (name.empty() ? std::string("none") : name);
}

void Viewer::apply_pose() {
    pose_dirty_ = false;
    if (rest_.animations.empty() && !scene::has_deformations(rest_)) return;  // static: nothing ever moves
    scene::Scene posed = rest_;
    frontend::pose_scene(posed, animation_, anim_time_);
    renderer_->update_pose(posed);
    scene_.cameras = posed.cameras;  // a glTF camera on an animated node follows it
    scene_.bounds_min = posed.bounds_min;
    scene_.bounds_max = posed.bounds_max;
}

bool Viewer::frame(double dt) {
    glfwPollEvents();
    poll_shader_files();
    uint32_t fw = 0, fh = 0;
    window_->framebuffer_size(fw, fh);
    if (minimized()) fw = fh = 0;
    if (fw != width_ || fh != height_) on_resize(fw, fh);
    if (fw == 0 || fh == 0) return false;  // minimised: nothing to draw into

    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    handle_input(dt);
    if (show_panel_) build_panel();
    ImGui::Render();
    if (playing_ && animation_ >= 0) {
        const scene::Animation& a = rest_.animations[size_t(animation_)];
        const double length = double(a.end) - double(a.start);
        anim_time_ = length > 0.0 ? a.start + std::fmod(anim_time_ + dt - a.start, length) : a.start;  // loops
        pose_dirty_ = true;
    }
    if (pose_dirty_) apply_pose();

    const auto t0 = clock::now();
    const renderer::CameraView view = camera_.view(float(width_) / float(height_));
    if (reference_view_) {
        // One sample per frame; the accumulation restarts by itself when the camera moves or
        // a setting it depends on changes, so it converges while the camera is still.
        renderer::ReferenceSettings ref;
        ref.ao_radius = settings_.ao.radius;
        try {
            last_ = renderer_->render_reference(view, settings_, ref, *scene_image_);
        } catch (const rhi::Error& e) {
            reference_view_ = false;
            status_line_ = std::string("reference: ") + e.what();
        }
    }
    if (!reference_view_) {
        // The frame is submitted, not waited for; the panel shows the previous frame, whose
        // timers have arrived by now (or arrive after a short wait).
        renderer::FrameResult frame = renderer_->render(view, settings_, *scene_image_);
        if (pending_.submission) {
            renderer_->complete(pending_);
            last_ = std::move(pending_);
        }
        pending_ = std::move(frame);
        if (pending_.complete) last_ = pending_;
    }
    frame_ms_ = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
    pixels_valid_ = false;
    if (want_screenshot_) screenshot(next_screenshot_path(""));
    if (want_window_screenshot_) screenshot_window(next_screenshot_path("window-"));
    want_screenshot_ = want_window_screenshot_ = false;

    std::vector<renderer::UiDrawList> lists;
    collect_ui(lists);
    const rhi::Texture* target = swapchain_->acquire();
    if (!target) {
        pump_messages();
        return false;
    }
    const ImGuiIO& io = ImGui::GetIO();
    auto cmd = device_->begin_commands();
    ui_pass_->record(*cmd, *target, scene_image_.get(), lists, *font_, io.DisplaySize.x, io.DisplaySize.y);
    ui_pass_->submitted(device_->submit(*cmd));
    swapchain_->present();
    pump_messages();
    return true;
}

void Viewer::run() {
    auto last = clock::now();
    while (!should_close()) {
        const auto now = clock::now();
        const double dt = std::min(std::chrono::duration<double>(now - last).count(), 0.25);
        last = now;
        if (!frame(dt)) glfwWaitEventsTimeout(0.1);  // minimised: sleep until something happens
    }
}

// ---- input ----------------------------------------------------------------------------------

namespace {

Viewer* viewer_of(GLFWwindow* w) { return static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }

void key_callback(GLFWwindow* w, int key, int, int action, int mods) {
    Viewer* v = viewer_of(w);
    if (!v || action != GLFW_PRESS || (ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureKeyboard)) return;
    v->on_key(key, mods);
}

void scroll_callback(GLFWwindow* w, double, double dy) {
    Viewer* v = viewer_of(w);
    if (!v || (ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureMouse)) return;
    v->camera().zoom(std::pow(0.9f, float(dy)));
}

}  // namespace

void Viewer::on_key(int key, int mods) {
    switch (key) {
        case GLFW_KEY_ESCAPE: request_close(); break;
        case GLFW_KEY_F: select_camera(-2); break;
        case GLFW_KEY_HOME: select_camera(-1); break;
        case GLFW_KEY_TAB: camera_.set_mode(camera_.mode() == CameraMode::Orbit ? CameraMode::Fly : CameraMode::Orbit); break;
        case GLFW_KEY_C:
            if (!scene_.cameras.empty()) {
                gltf_camera_ = (gltf_camera_ + 1) % int(scene_.cameras.size());
                select_camera(gltf_camera_);
            }
            break;
        case GLFW_KEY_R:
        case GLFW_KEY_F5: reload_shaders(); break;
        case GLFW_KEY_F12:
        case GLFW_KEY_P:
            if (mods & GLFW_MOD_SHIFT)
                want_window_screenshot_ = true;
            else
                want_screenshot_ = true;
            break;
        case GLFW_KEY_H: show_panel_ = !show_panel_; break;
        case GLFW_KEY_T: reference_view_ = !reference_view_; break;
        case GLFW_KEY_M:
            settings_.debug_mode = renderer::DebugMode((uint32_t(settings_.debug_mode) + 1) % (uint32_t(renderer::DebugMode::UV) + 1));
            break;
        default: break;
    }
}

void Viewer::handle_input(double dt) {
    GLFWwindow* w = window_->handle();
    double cx = 0, cy = 0;
    glfwGetCursorPos(w, &cx, &cy);
    const float dx = float(cx - last_cursor_x_), dy = float(cy - last_cursor_y_);
    last_cursor_x_ = cx;
    last_cursor_y_ = cy;
    const ImGuiIO& io = ImGui::GetIO();
    const bool mouse_free = !io.WantCaptureMouse;
    const bool left = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    const bool middle = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    if (mouse_free && (dx != 0 || dy != 0)) {
        if (camera_.mode() == CameraMode::Orbit) {
            if (left)
                camera_.orbit(-dx * 0.3f, dy * 0.3f);
            else if (middle || right)
                camera_.pan(dx / float(std::max(height_, 1u)), dy / float(std::max(height_, 1u)));
        } else if (left || right) {
            camera_.look(dx * 0.2f, dy * 0.2f);
        }
    }
    if (camera_.mode() == CameraMode::Fly && !io.WantCaptureKeyboard) {
        glm::vec3 m(0.0f);
        auto down = [&](int k) { return glfwGetKey(w, k) == GLFW_PRESS; };
        if (down(GLFW_KEY_W)) m.z += 1;
        if (down(GLFW_KEY_S)) m.z -= 1;
        if (down(GLFW_KEY_D)) m.x += 1;
        if (down(GLFW_KEY_A)) m.x -= 1;
        if (down(GLFW_KEY_E)) m.y += 1;
        if (down(GLFW_KEY_Q)) m.y -= 1;
        if (m != glm::vec3(0.0f)) {
            const float speed = camera_.move_speed() * (down(GLFW_KEY_LEFT_SHIFT) ? 4.0f : 1.0f);
            camera_.move(m * float(dt) * speed);
        }
    }
}

// ---- the panel ----------------------------------------------------------------------------

void Viewer::build_panel() {
    const auto& info = device_->info();
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(380, std::min(float(height_) - 16.0f, 680.0f)), ImGuiCond_FirstUseEver);
    ImGui::Begin("Himalaya");
    ImGui::Text("%s  %s", rhi::to_string(info.backend), info.device_name.c_str());
    ImGui::Text("%ux%u   frame %.1f ms   scene '%s'", width_, height_, frame_ms_, scene_.name.c_str());
    if (!status_line_.empty()) ImGui::TextWrapped("%s", status_line_.c_str());

    ImGui::Checkbox("path-traced reference (T)", &reference_view_);
    if (reference_view_) {
        const auto ri = renderer_->reference_info();
        ImGui::SameLine();
        ImGui::Text("%u spp, BVH %llu tris", renderer_->reference_samples(), (unsigned long long)ri.triangles);
        if (!ri.note.empty()) ImGui::TextWrapped("%s", ri.note.c_str());
    }
    if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) {
        int mode = int(settings_.debug_mode);
        if (ImGui::BeginCombo("debug mode", renderer::to_string(settings_.debug_mode))) {
            for (int i = 0; i <= int(renderer::DebugMode::UV); ++i)
                if (ImGui::Selectable(renderer::to_string(renderer::DebugMode(i)), i == mode))
                    settings_.debug_mode = renderer::DebugMode(i);
            ImGui::EndCombo();
        }
        ImGui::SliderFloat("exposure", &settings_.exposure, 0.01f, 16.0f, "%.3f", ImGuiSliderFlags_Logarithmic);
        int tm = int(settings_.tonemap);
        const char* tonemaps[] = {"ACES (Narkowicz)", "ACES (Hill)", "none (linear, clamped)"};
        if (ImGui::Combo("tonemap", &tm, tonemaps, 3)) settings_.tonemap = renderer::Tonemap(tm);
        if (ImGui::BeginCombo("quality", renderer::to_string(quality_))) {
            for (auto q : {renderer::Quality::Low, renderer::Quality::Medium, renderer::Quality::High, renderer::Quality::Reference})
                if (ImGui::Selectable(renderer::to_string(q), q == quality_)) set_quality(q);
            ImGui::EndCombo();
        }
        ImGui::SliderAngle("env rotation", &settings_.env_rotation, -180.0f, 180.0f);
        ImGui::SliderFloat("env intensity", &settings_.env_intensity, 0.0f, 4.0f);
        if (!scene_.environment) ImGui::TextDisabled("(no environment: start with --env FILE)");
        ImGui::ColorEdit3("ambient", &settings_.ambient.x, ImGuiColorEditFlags_Float | ImGuiColorEditFlags_HDR);
    }
    if (!scene_.variants.empty() && ImGui::CollapsingHeader("Material variants", ImGuiTreeNodeFlags_DefaultOpen)) {
        const std::string& current = opt_.common.variant;
        if (ImGui::BeginCombo("variant", current.empty() ? "(none)" : current.c_str())) {
            if (ImGui::Selectable("(none)", current.empty())) select_variant("");
            for (const std::string& v : scene_.variants)
                if (ImGui::Selectable(v.c_str(), v == current)) select_variant(v);
            ImGui::EndCombo();
        }
    }
    if (!rest_.animations.empty() && ImGui::CollapsingHeader("Animation", ImGuiTreeNodeFlags_DefaultOpen)) {
        auto name = [&](int i) { return i < 0 ? std::string("rest pose") : std::to_string(i) + ": " + rest_.animations[size_t(i)].name; };
        if (ImGui::BeginCombo("animation", name(animation_).c_str())) {
            for (int i = -1; i < int(rest_.animations.size()); ++i)
                if (ImGui::Selectable(name(i).c_str(), i == animation_)) set_animation(i, i >= 0 ? rest_.animations[size_t(i)].start : 0.0);
            ImGui::EndCombo();
        }
        if (animation_ >= 0) {
            const scene::Animation& a = rest_.animations[size_t(animation_)];
            if (ImGui::Button(playing_ ? "pause" : "play")) playing_ = !playing_;
            ImGui::SameLine();
            float t = float(anim_time_);
            if (ImGui::SliderFloat("time", &t, a.start, a.end, "%.3f s")) set_animation(animation_, t);
        }
    }
    if (ImGui::CollapsingHeader("Quality knobs")) {
        auto& s = settings_.shadow;
        int res_log = int(std::round(std::log2(float(std::max(s.resolution, 1u)))));
        if (ImGui::SliderInt("shadow resolution", &res_log, 8, 12, "")) s.resolution = 1u << res_log;
        ImGui::SameLine();
        ImGui::Text("%u", s.resolution);
        int cascades = int(s.cascades), pcf = s.pcf_radius;
        if (ImGui::SliderInt("cascades", &cascades, 1, int(renderer::kMaxCascades))) s.cascades = uint32_t(cascades);
        if (ImGui::SliderInt("PCF radius", &pcf, 0, 4)) s.pcf_radius = pcf;
        ImGui::SliderFloat("split lambda", &s.split_lambda, 0.0f, 1.0f);
        ImGui::SliderFloat("max distance", &s.max_distance, 0.0f, 200.0f, s.max_distance == 0.0f ? "scene extent" : "%.1f");
        ImGui::SliderFloat("normal offset", &s.normal_offset, 0.0f, 5.0f);
        ImGui::SliderFloat("bias constant", &s.depth_bias_constant, 0.0f, 8.0f);
        ImGui::SliderFloat("bias slope", &s.depth_bias_slope, 0.0f, 8.0f);
        ImGui::Checkbox("keep prepass normals", &settings_.prepass_normals);
    }
    if (ImGui::CollapsingHeader("Camera", ImGuiTreeNodeFlags_DefaultOpen)) {
        int m = int(camera_.mode());
        if (ImGui::RadioButton("orbit", &m, 0)) camera_.set_mode(CameraMode::Orbit);
        ImGui::SameLine();
        if (ImGui::RadioButton("fly (Tab)", &m, 1)) camera_.set_mode(CameraMode::Fly);
        if (ImGui::Button("frame scene (F)")) select_camera(-2);
        ImGui::SameLine();
        if (ImGui::Button("start view (Home)")) select_camera(-1);
        for (size_t i = 0; i < scene_.cameras.size(); ++i) {
            const std::string label = "glTF camera " + std::to_string(i) + ": " + scene_.cameras[i].name;
            if (ImGui::Selectable(label.c_str(), gltf_camera_ == int(i))) {
                gltf_camera_ = int(i);
                select_camera(int(i));
            }
        }
        ImGui::PushTextWrapPos(0.0f);
        ImGui::TextDisabled(
            "orbit: left drag, pan: right/middle drag, zoom: wheel. fly: WASD + QE, look: drag, Shift: faster. C: next glTF camera");
        ImGui::PopTextWrapPos();
    }
    if (ImGui::CollapsingHeader("Passes", ImGuiTreeNodeFlags_DefaultOpen)) {
        std::map<std::string, double> ms;
        double total = 0;
        for (const auto& t : last_.timers) {
            ms[t.name] += t.ms;
            total += t.ms;
        }
        ImGui::Text("GPU time: %.3f ms (%s)", total, last_.timers.empty() ? "no timers" : rhi::to_string(last_.timers.front().source));
        if (ImGui::BeginTable("passes", 3, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingFixedFit)) {
            ImGui::TableSetupColumn("pass");
            ImGui::TableSetupColumn("ms");
            ImGui::TableSetupColumn("why", ImGuiTableColumnFlags_WidthStretch);
            ImGui::TableHeadersRow();
            for (const auto& p : last_.passes) {
                ImGui::TableNextRow();
                ImGui::TableNextColumn();
                if (p.ran)
                    ImGui::Text("%s", p.name.c_str());
                else
                    ImGui::TextDisabled("%s", p.name.c_str());
                ImGui::TableNextColumn();
                if (p.ran && ms.count(p.name))
                    ImGui::Text("%.3f", ms[p.name]);
                else
                    ImGui::TextDisabled(p.ran ? "-" : "cut");
                ImGui::TableNextColumn();
                ImGui::TextWrapped("%s", p.reason.c_str());
            }
            ImGui::EndTable();
        }
        const auto targets = renderer_->allocated_targets();
        std::string t;
        for (const auto& n : targets) t += (t.empty() ? "" : ", ") + n;
        ImGui::TextWrapped("targets: %s", t.c_str());
    }
    if (ImGui::CollapsingHeader("Shaders", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::TextWrapped("%s", opt_.shader_dir.string().c_str());
        if (ImGui::Button("reload (R)")) reload_shaders();
        ImGui::SameLine();
        ImGui::Checkbox("watch files", &opt_.watch_shaders);
        ImGui::SameLine();
        if (ImGui::Button("screenshot (F12)")) want_screenshot_ = true;
    }
    ImGui::End();

    if (!shader_errors_.empty()) {
        ImGui::SetNextWindowPos(ImVec2(float(width_) * 0.5f, 8), ImGuiCond_Always, ImVec2(0.5f, 0.0f));
        ImGui::SetNextWindowSize(ImVec2(std::min(float(width_) - 16.0f, 720.0f), 0), ImGuiCond_Always);
        ImGui::Begin("Shader errors (previous pipelines kept)", nullptr, ImGuiWindowFlags_NoCollapse);
        for (const auto& e : shader_errors_) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "%s", e.c_str());
        ImGui::End();
    }
}

}  // namespace hm::viewer
