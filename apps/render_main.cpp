// hm_render: the headless render command (the project's main job). Renders a glTF file or a
// built-in scene to a PNG (and optionally the HDR buffer to EXR) on the backend chosen at run
// time. Exit 0 on success, 1 with a message on any failure, 2 on bad arguments.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "hm/renderer/renderer.h"
#include "hm/rhi/device.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/gltf.h"
#include "hm/scene/image.h"
#include "atomic_output.h"
#include "options.h"

using namespace hm;

namespace {

// The path-traced reference: batches of samples sized to about half a second each (progress
// between batches), until --spp samples or --time-limit seconds; then its noise estimate.
// Returns the last batch's frame with the timers summed over every batch.
renderer::FrameResult render_reference(renderer::Renderer& r, const apps::Options& opt, const renderer::CameraView& cam,
                                       const renderer::RenderSettings& settings, const rhi::Texture& output) {
    using clock = std::chrono::steady_clock;
    renderer::ReferenceSettings ref = opt.reference_settings;
    ref.ao_radius = settings.ao.radius;
    const auto start = clock::now();
    uint32_t done = 0, batch = 1;
    uint64_t rays = 0;
    renderer::FrameResult last;
    std::vector<rhi::TimerResult> timers;
    while (done < opt.spp) {
        ref.samples = std::min(batch, opt.spp - done);
        const auto t0 = clock::now();
        last = r.render_reference(cam, settings, ref, output);
        if (opt.timings) rays += r.reference_rays();
        const double batch_s = std::chrono::duration<double>(clock::now() - t0).count();
        done += ref.samples;
        for (const auto& t : last.timers) {
            auto it = std::find_if(timers.begin(), timers.end(), [&](const rhi::TimerResult& x) { return x.name == t.name; });
            if (it == timers.end())
                timers.push_back(t);
            else
                it->ms += t.ms;
        }
        const double elapsed = std::chrono::duration<double>(clock::now() - start).count();
        std::fprintf(stderr, "[reference] %u/%u samples per pixel, %.1f s\n", done, opt.spp, elapsed);
        if (opt.time_limit_s > 0 && elapsed >= opt.time_limit_s) break;
        // Aim at about 0.5 s per batch, never past the time limit.
        const double per_sample = batch_s / ref.samples;
        double target = 0.5;
        if (opt.time_limit_s > 0) target = std::min(target, opt.time_limit_s - elapsed);
        batch = std::clamp(uint32_t(target / std::max(per_sample, 1e-6)), 1u, 256u);
    }
    const double seconds = std::chrono::duration<double>(clock::now() - start).count();
    const auto noise = r.reference_noise();
    const auto info = r.reference_info();
    std::printf("reference: %s, %u samples per pixel in %.2f s, BVH of %llu triangles (%llu nodes, depth %u) built in %.1f ms, %.1f MiB\n",
                renderer::to_string(ref.view), noise.samples, seconds, (unsigned long long)info.triangles,
                (unsigned long long)info.bvh_nodes, info.bvh_depth, info.bvh_build_ms, double(info.gpu_bytes) / (1 << 20));
    std::printf(
        "reference noise: mean luminance %.5g, standard error %.3g (%.2f %%), 99th percentile %.3g, %llu non-finite samples dropped\n",
        noise.mean_luminance, noise.mean_std_error, 100.0 * noise.relative_std_error, noise.p99_std_error,
        (unsigned long long)noise.rejected);
    if (opt.timings) {
        double gpu_ms = 0;
        for (const auto& t : timers)
            if (t.name == "path_trace") gpu_ms += t.ms;
        const double pixels = double(output.width()) * output.height();
        std::printf("reference rate: %.3g samples/s, %.3g rays/s (over the GPU time of path_trace; %llu rays)\n",
                    pixels * done / (gpu_ms * 1e-3), double(rays) / (gpu_ms * 1e-3), (unsigned long long)rays);
    }
    last.timers = timers;
    return last;
}

}  // namespace

int main(int argc, char** argv) {
    apps::Options opt;
    apps::CommandLine cl("hm_render", "Renders a glTF 2.0 scene or a built-in scene with Himalaya.");
    apps::add_options(cl, opt);
    cl.note("\nExit status: 0 on success, 1 on any failure (with a message), 2 on bad arguments.\n");
    if (const auto status = cl.parse_for_main(argc, argv, opt.help)) return *status;
    try {
        using clock = std::chrono::steady_clock;
        const auto t0 = clock::now();
        scene::Scene scene = apps::load_scene(opt);
        apps::print_scene_warnings(scene, "hm_render");
        const auto t_load = clock::now();

        auto device = rhi::create_device(apps::device_desc(opt));
        apps::print_device(*device);
        for (const auto& note : device->info().driver_notes) std::fprintf(stderr, "hm_render: note: %s\n", note.c_str());
        renderer::Renderer r(*device);
        // Environment bakes are cached by content under ~/.cache/himalaya (HM_CACHE_DIR).
        const char* cache_env = std::getenv("HM_CACHE_DIR");
        const char* home = std::getenv("HOME");
        const std::filesystem::path cache = cache_env ? cache_env : home ? std::filesystem::path(home) / ".cache/himalaya" : "";
        r.set_ibl_cache(cache, [](const std::string& step) { std::fprintf(stderr, "[ibl bake] %s\n", step.c_str()); });
        const renderer::RenderSettings settings = apps::render_settings(opt);
        // The environment is baked with the quality preset's prefilter settings.
        r.set_scene(scene, apps::scene_options(opt, settings));
        if (const auto* env = r.environment())
            std::printf("environment: %s in %.1f ms\n", env->from_cache ? "loaded from cache" : "baked", env->bake_ms);
        const auto t_upload = clock::now();

        auto output = device->create_texture({.format = rhi::Format::RGBA8_SRGB,
                                              .width = opt.width,
                                              .height = opt.height,
                                              .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                              .name = "output"});
        const renderer::CameraView cam = apps::pick_camera(opt, scene);
        renderer::FrameResult frame;
        if (opt.reference) {
            frame = render_reference(r, opt, cam, settings, *output);
        } else {
            for (uint32_t i = 0; i < std::max(1u, opt.frames); ++i) frame = r.render(cam, settings, *output);
        }
        const auto t_frame = clock::now();

        // Every output or none (apps/atomic_output.h): encoded first, then written and renamed.
        const auto pixels = device->read_texture(*output);
        const std::filesystem::path out = opt.output;
        std::vector<apps::OutputFile> files{
            {out, apps::encode_png(reinterpret_cast<const uint8_t*>(pixels.data()), opt.width, opt.height)}};
        if (!opt.exr_output.empty()) {
            const rhi::Texture* hdr = r.hdr();
            const std::vector<float> rgba = apps::read_hdr_rgba(*device, r);
            files.push_back({opt.exr_output, apps::encode_exr(rgba.data(), hdr->width(), hdr->height())});
        }
        apps::write_outputs(files);

        const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
        const uint64_t tris = apps::triangle_count(scene);
        std::printf("scene '%s': %llu triangles, %zu instances, %zu materials, %zu directional lights\n", scene.name.c_str(),
                    (unsigned long long)tris, scene.instances.size(), scene.materials.size(), scene.directional_lights.size());
        std::printf("load %.1f ms, upload %.1f ms, %u frame(s) %.1f ms (first includes pipeline creation)\n", ms(t0, t_load),
                    ms(t_load, t_upload), std::max(1u, opt.frames), ms(t_upload, t_frame));
        if (opt.explain_passes) {
            std::printf("passes:\n");
            for (const auto& p : frame.passes) std::printf("  %-16s %-4s %s\n", p.name.c_str(), p.ran ? "ran" : "cut", p.reason.c_str());
        }
        if (opt.timings) {
            double total = 0;
            for (const auto& t : frame.timers) total += t.ms;
            std::printf("timings (%s):\n", frame.timers.empty() ? "none" : rhi::to_string(frame.timers.front().source));
            for (const auto& t : frame.timers) std::printf("  %-16s %8.3f ms\n", t.name.c_str(), t.ms);
            std::printf("  %-16s %8.3f ms\n", "total", total);
        }
        for (const auto& m : device->take_messages()) std::fprintf(stderr, "validation: %s\n", m.text.c_str());
        for (const auto& f : files) std::printf("wrote %s\n", f.path.string().c_str());
        return 0;
    } catch (const apps::UsageError& e) {  // a value only checkable later (the stress scene's counts)
        return apps::usage_error(cl.program(), e);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hm_render: error: %s\n", e.what());
        return 1;
    }
}
