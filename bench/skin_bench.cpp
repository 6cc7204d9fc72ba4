// hm_skin_bench (issue 17): what posing skinned geometry costs per frame, CPU skinning against
// GPU skinning (RenderSettings::skinning; docs/animation.md), against the same scene drawn in a
// fixed pose. The scene is uploaded with its skins (scene::evaluate only); per pose and per
// mode it times: evaluate (node and joint matrices), update_pose (instance matrices, batches,
// posed bounds), the frame after it (render and wait: under cpu it poses every vertex with
// scene::deformed_vertices and uploads the posed ranges, under gpu it uploads joint matrices
// and morph weights and runs the skinning pass), the skinning pass's own timer, and the same
// pose drawn again (the static frame: the buffer holds the pose, nothing is posed). Posing =
// the median over poses of (frame after update - static frame of the same pose): the frames of
// one pose are timed back to back, so machine load drifts less between them than between modes.
// Medians; ratios (CPU devices: ratios, not absolute times).
//
//   hm_skin_bench [--scene skinned:1000] [--backend vulkan|gl] [--size WxH] [--frames N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

#include "hm/renderer/renderer.h"
#include "hm/rhi/device.h"
#include "hm/scene/animation.h"
#include "hm/frontend/options.h"

using namespace hm;
using clock_type = std::chrono::steady_clock;

namespace {

double ms_since(clock_type::time_point t0) { return std::chrono::duration<double, std::milli>(clock_type::now() - t0).count(); }

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

struct ModeResult {
    double evaluate = 0, update = 0, frame = 0, pass = 0, statik = 0, cpu_skin = 0;
    double paired = 0;  // median over poses of (frame after update - static frame of that pose)
    double posing() const { return paired; }
};

}  // namespace

int main(int argc, char** argv) {
    frontend::Options opt;
    opt.scene = "skinned:1000";
    opt.width = 320;
    opt.height = 180;
    opt.frames = 20;
    frontend::CommandLine cl("hm_skin_bench", "Per-frame cost of CPU against GPU skinning, and of a static frame of the same scene.");
    frontend::add_options(cl, opt);
    if (const auto status = cl.parse_for_main(argc, argv, opt.help)) return *status;
    try {
        scene::Scene rest = frontend::load_rest_scene(opt);
        frontend::pose_scene(rest, -1, 0.0);
        auto device = rhi::create_device(frontend::device_desc(opt));
        auto target = device->create_texture({.format = rhi::Format::RGBA8_SRGB,
                                              .width = opt.width,
                                              .height = opt.height,
                                              .usage = rhi::kTextureRenderTarget,
                                              .name = "bench target"});
        const renderer::CameraView cam = frontend::pick_camera(opt, rest);
        const int animation = rest.animations.empty() ? -1 : 0;
        const float length = animation >= 0 ? rest.animations[0].end - rest.animations[0].start : 0.0f;
        size_t posed_vertices = 0, jobs = 0;
        // Both modes on one device, interleaved pose by pose (machine load drifts between
        // whole runs; back to back, the two modes see the same load).
        struct Run {
            renderer::Skinning mode;
            std::unique_ptr<renderer::Renderer> r;
            renderer::RenderSettings settings;
            std::vector<double> eval_ms, update_ms, frame_ms, pass_ms, static_ms, cpu_skin_ms, paired;
        };
        Run runs[2] = {{renderer::Skinning::Cpu, nullptr, {}, {}, {}, {}, {}, {}, {}, {}},
                       {renderer::Skinning::Gpu, nullptr, {}, {}, {}, {}, {}, {}, {}, {}}};
        auto timed_frame = [&](Run& run, double* pass_ms) {
            const auto t0 = clock_type::now();
            renderer::FrameResult f = run.r->render(cam, run.settings, *target);
            run.r->complete(f);
            device->wait_idle();
            const double ms = ms_since(t0);
            if (pass_ms)
                for (const auto& t : f.timers)
                    if (t.name == "skinning") *pass_ms = t.ms;
            return ms;
        };
        for (Run& run : runs) {
            run.r = std::make_unique<renderer::Renderer>(*device);
            run.settings = frontend::render_settings(opt);
            run.settings.skinning = run.mode;
            run.r->set_scene(rest, frontend::scene_options(opt, run.settings));
            if (const renderer::GpuDeformation* d = run.r->gpu_scene()->deformation()) {
                posed_vertices = d->posed_count();
                jobs = d->jobs().size();
            }
            timed_frame(run, nullptr);  // warm-up: pipelines, first-use allocations, the GPU path's buffers
        }
        for (uint32_t f = 0; f < opt.frames; ++f) {
            const float t = length * float(f + 1) / float(std::max(1u, opt.frames));
            for (int k = 0; k < 2; ++k) {
                Run& run = runs[(f + k) % 2];  // alternate which mode goes first
                scene::Scene frame_scene = rest;
                auto t0 = clock_type::now();
                if (animation >= 0) scene::evaluate(frame_scene, animation, t);
                run.eval_ms.push_back(ms_since(t0));
                t0 = clock_type::now();
                run.r->update_pose(frame_scene);
                run.update_ms.push_back(ms_since(t0));
                double pass = 0.0;
                run.frame_ms.push_back(timed_frame(run, &pass));
                run.pass_ms.push_back(pass);
                run.static_ms.push_back(timed_frame(run, nullptr));
                run.paired.push_back(run.frame_ms.back() - run.static_ms.back());
                if (run.mode == renderer::Skinning::Cpu && run.r->gpu_scene()->deformation()) {
                    // The CPU skinning alone (what the CPU frame does before its upload).
                    t0 = clock_type::now();
                    const size_t posed = run.r->gpu_scene()->deformation()->cpu_vertices(frame_scene).size();
                    run.cpu_skin_ms.push_back(ms_since(t0));
                    if (posed != posed_vertices) throw std::runtime_error("CPU skinning posed an unexpected vertex count");
                }
            }
        }
        ModeResult result[2];
        for (int k = 0; k < 2; ++k) {
            const Run& run = runs[k];
            result[k] = {median(run.eval_ms),   median(run.update_ms),   median(run.frame_ms), median(run.pass_ms),
                         median(run.static_ms), median(run.cpu_skin_ms), median(run.paired)};
        }
        const auto& info = device->info();
        std::printf("device,%s | %s\n", rhi::to_string(info.backend), info.device_name.c_str());
        std::printf("scene,%s,%zu skins,%zu deformed primitives,%zu posed vertices,%ux%u,%u poses\n", opt.scene.c_str(), rest.skins.size(),
                    jobs, posed_vertices, opt.width, opt.height, opt.frames);
        std::printf("mode,step,median_ms,ratio_to_static_frame\n");
        for (int k = 0; k < 2; ++k) {
            const ModeResult& m = result[k];
            const char* name = k ? "gpu" : "cpu";
            const double s = m.statik > 0.0 ? m.statik : 1.0;
            std::printf("%s,static_frame_same_pose,%.3f,1.000\n", name, m.statik);
            std::printf("%s,evaluate,%.3f,%.4f\n", name, m.evaluate, m.evaluate / s);
            std::printf("%s,update_pose,%.3f,%.4f\n", name, m.update, m.update / s);
            if (k == 0) std::printf("%s,cpu_skinning_alone,%.3f,%.4f\n", name, m.cpu_skin, m.cpu_skin / s);
            if (k == 1) std::printf("%s,skinning_pass_timer,%.3f,%.4f\n", name, m.pass, m.pass / s);
            std::printf("%s,frame_after_update,%.3f,%.4f\n", name, m.frame, m.frame / s);
            std::printf("%s,posing_frame_minus_static,%.3f,%.4f\n", name, m.posing(), m.posing() / s);
        }
        const double cpu_pose = result[0].evaluate + result[0].update + result[0].posing();
        const double gpu_pose = result[1].evaluate + result[1].update + result[1].posing();
        std::printf("ratio,gpu_posing_over_cpu_posing,%.4f\n", cpu_pose > 0.0 ? gpu_pose / cpu_pose : 0.0);
        std::printf("ratio,gpu_skinning_pass_over_cpu_skinning_alone,%.4f\n",
                    result[0].cpu_skin > 0.0 ? result[1].pass / result[0].cpu_skin : 0.0);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hm_skin_bench: error: %s\n", e.what());
        return 1;
    }
}
