#include "render_scene.h"

#include <algorithm>

#include "hm/renderer/camera.h"
#include "hm/renderer/test_access.h"

namespace hm::test {

renderer::CameraView scene_camera(const scene::Scene& s, uint32_t w, uint32_t h) {
    const float aspect = float(w) / float(h);
    return s.cameras.empty() ? renderer::frame_bounds(s.bounds_min, s.bounds_max, aspect)
                             : renderer::from_scene_camera(s.cameras[0], aspect, s.bounds_min, s.bounds_max);
}

Frame render_frame(rhi::Device& d, const scene::Scene& s, const renderer::RenderSettings& settings, uint32_t w, uint32_t h,
                   const renderer::SceneOptions& options, const std::set<std::string>& forced) {
    return render_frame(d, s, scene_camera(s, w, h), settings, w, h, options, forced);
}

Frame render_frame(rhi::Device& d, const scene::Scene& s, const renderer::CameraView& camera, const renderer::RenderSettings& settings,
                   uint32_t w, uint32_t h, const renderer::SceneOptions& options, const std::set<std::string>& forced) {
    renderer::Renderer r(d);
    if (!forced.empty()) renderer::TestAccess::force_passes(r, forced);
    r.set_scene(s, options);
    auto out = d.create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = w, .height = h, .usage = rhi::kTextureRenderTarget, .name = "output"});
    Frame f;
    f.camera = camera;
    f.result = r.render(f.camera, settings, *out);
    f.ldr = read_image(d, *out);
    if (r.hdr()) f.hdr = read_image(d, *r.hdr());
    f.allocated = r.allocated_targets();
    f.max_target_samples = renderer::TestAccess::max_target_samples(r);
    return f;
}

renderer::SceneOptions small_bake() {
    renderer::SceneOptions o;
    o.ibl.prefilter_size = 32;
    o.ibl.prefilter_samples = 64;
    return o;
}

std::vector<std::string> ran_passes(const renderer::FrameResult& f) {
    std::vector<std::string> out;
    for (const auto& p : f.passes)
        if (p.ran) out.push_back(p.name);
    return out;
}

bool pass_ran(const renderer::FrameResult& f, const std::string& name) {
    return std::any_of(f.passes.begin(), f.passes.end(), [&](const auto& p) { return p.name == name && p.ran; });
}

std::string pass_reason(const renderer::FrameResult& f, const std::string& name) {
    for (const auto& p : f.passes)
        if (p.name == name) return p.reason;
    return "(no such pass)";
}

}  // namespace hm::test
