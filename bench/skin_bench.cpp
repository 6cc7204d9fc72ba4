// hm_skin_bench (issue 17): what animating skinned geometry costs per frame, against the same
// scene drawn in a fixed pose. The design being measured (hm/scene/animation.h): the CPU
// evaluates the animation and skins every instance into its own posed mesh, then
// Renderer::update_pose rewrites the vertex and instance buffers. Per frame it reports the
// median of: evaluate (node, joint matrices), deform (CPU skinning of every vertex), upload
// (update_pose, including its wait for the device to be idle) and the frame itself (render
// and wait), and the ratio of the animated frame to a static frame of the same scene.
//
//   hm_skin_bench [--scene skinned:1000] [--backend vulkan|gl] [--size WxH] [--frames N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "hm/renderer/renderer.h"
#include "hm/rhi/device.h"
#include "hm/scene/animation.h"
#include "options.h"

using namespace hm;
using clock_type = std::chrono::steady_clock;

namespace {

double ms_since(clock_type::time_point t0) { return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count(); }

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    apps::Options opt;
    opt.scene = "skinned:1000";
    opt.width = 320;
    opt.height = 180;
    opt.frames = 20;
    apps::CommandLine cl("hm_skin_bench", "Per-frame cost of CPU skinning + upload against a static frame of the same scene.");
    apps::add_options(cl, opt);
    if (const auto status = cl.parse_for_main(argc, argv, opt.help)) return *status;
    try {
        const scene::Scene rest = apps::load_rest_scene(opt);
        scene::Scene posed = rest;
        apps::pose_scene(posed, -1, 0.0);
        auto device = rhi::create_device(apps::device_desc(opt));
        renderer::Renderer r(*device);
        const renderer::RenderSettings settings = apps::render_settings(opt);
        r.set_scene(posed, apps::scene_options(opt, settings));
        auto target = device->create_texture({.format = rhi::Format::RGBA8_SRGB,
                                              .width = opt.width,
                                              .height = opt.height,
                                              .usage = rhi::kTextureRenderTarget,
                                              .name = "bench target"});
        const renderer::CameraView cam = apps::pick_camera(opt, posed);
        size_t vertices = 0;
        for (const auto& inst : posed.instances)
            for (const auto& p : posed.meshes[size_t(inst.mesh)].primitives) vertices += p.vertices.size();

        const int animation = rest.animations.empty() ? -1 : 0;
        const float length = animation >= 0 ? rest.animations[0].end - rest.animations[0].start : 0.0f;
        std::vector<double> static_ms, eval_ms, deform_ms, upload_ms, frame_ms;
        // Warm-up frame (pipelines, first-use allocations). Then per pose: evaluate, deform,
        // upload, the frame after the upload, and the same pose drawn again without any update
        // (the static frame the ratios divide by: the same triangles, nothing animated).
        r.render(cam, settings, *target);
        device->wait_idle();
        auto timed_frame = [&] {
            const auto t0 = clock_type::now();
            r.render(cam, settings, *target);
            device->wait_idle();
            return ms_since(t0);
        };
        for (uint32_t f = 0; f < opt.frames; ++f) {
            const float t = length * float(f) / float(std::max(1u, opt.frames));
            scene::Scene frame_scene = rest;
            auto t0 = clock_type::now();
            if (animation >= 0) scene::evaluate(frame_scene, animation, t);
            eval_ms.push_back(ms_since(t0));
            t0 = clock_type::now();
            scene::deform_instances(frame_scene);
            deform_ms.push_back(ms_since(t0));
            t0 = clock_type::now();
            r.update_pose(frame_scene);
            upload_ms.push_back(ms_since(t0));
            frame_ms.push_back(timed_frame());
            static_ms.push_back(timed_frame());
        }
        const auto& info = device->info();
        const double s = median(static_ms), e = median(eval_ms), d = median(deform_ms), u = median(upload_ms), fr = median(frame_ms);
        std::printf("device,%s | %s\n", rhi::to_string(info.backend), info.device_name.c_str());
        std::printf("scene,%s,%zu skinned instances,%zu vertices drawn,%ux%u,%u poses\n", opt.scene.c_str(), posed.skins.size(), vertices,
                    opt.width, opt.height, opt.frames);
        std::printf("step,median_ms,ratio_to_static_frame\n");
        std::printf("static_frame_same_pose,%.3f,1.000\n", s);
        std::printf("evaluate,%.3f,%.3f\n", e, e / s);
        std::printf("deform_cpu_skinning,%.3f,%.3f\n", d, d / s);
        std::printf("upload_update_pose,%.3f,%.3f\n", u, u / s);
        std::printf("frame_after_update,%.3f,%.3f\n", fr, fr / s);
        std::printf("animated_total,%.3f,%.3f\n", e + d + u + fr, (e + d + u + fr) / s);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hm_skin_bench: error: %s\n", e.what());
        return 1;
    }
}
