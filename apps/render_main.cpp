// hm_render: the headless render command (the project's main job). Renders a glTF file or a
// built-in scene to a PNG (and optionally the HDR buffer to EXR) on the backend chosen at run
// time. Exit 0 on success, 1 with a message on any failure, 2 on bad arguments. With --jobs it
// renders a list of jobs in one process (hm/frontend/batch.h).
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
#include "hm/frontend/atomic_output.h"
#include "hm/frontend/batch.h"
#include "hm/frontend/options.h"

using namespace hm;

int main(int argc, char** argv) {
    frontend::Options opt;
    frontend::CommandLine cl("hm_render", "Renders a glTF 2.0 scene or a built-in scene with Himalaya.");
    frontend::add_options(cl, opt);
    std::string jobs, manifest;
    frontend::BatchOptions batch;
    bool no_overlap = false;
    bool list_variants = false;
    cl.flag("--list-variants",
            "print the --scene file's KHR_materials_variants variants, one a line\n"
            "(index and name, the names --variant takes), and render nothing",
            list_variants);
    cl.note("\nBatch mode (one process, the device and loaded scenes kept warm):\n")
        .text("--jobs", "FILE",
              "render the jobs of FILE, one JSON object a line: hm_render's options\n"
              "without '--' ({\"scene\": \"a.glb\", \"size\": [256, 256], \"camera\": 0,\n"
              "\"output\": \"a.png\", \"id\": \"a\"}); the options above are every job's\n"
              "defaults; backend, gl-context, adapter and validation are the process's",
              jobs)
        .text("--manifest", "FILE", "one JSON record a job (default: the job file's name + .manifest.jsonl)", manifest)
        .custom("--cache-mib", "MIB", "what the warm scenes, and apart the environments, may hold (default 1024)",
                [&batch](const std::string& n, const std::string& v) {
                    batch.limits.scene_bytes = batch.limits.environment_bytes = frontend::parse_integer<uint64_t>(v, n, 1, 1u << 20) << 20;
                })
        .flag("--no-overlap",
              "one job at a time: by default a job's wait, readback, PNG encoding and\n"
              "write run while the next job renders (the same images and manifest)",
              no_overlap);
    cl.note(
        "\nExit status: 0 on success (batch: every job), 1 on any failure (with a message), 2 on bad arguments,\n130 when a batch was "
        "stopped by SIGINT or SIGTERM (the jobs begun are finished and written).\n");
    if (const auto status = cl.parse_for_main(argc, argv, opt.help)) return *status;
    if (!jobs.empty()) {
        try {
            if (manifest.empty()) manifest = std::filesystem::path(jobs).replace_extension().string() + ".manifest.jsonl";
            batch.overlap = !no_overlap;
            return frontend::run_batch(jobs, manifest, opt, batch);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "hm_render: error: %s\n", e.what());
            return 1;
        }
    }
    if (list_variants) {
        try {
            const scene::Scene s = frontend::load_scene(opt);
            if (s.variants.empty()) std::printf("%s: no material variants (KHR_materials_variants)\n", opt.scene.c_str());
            for (size_t i = 0; i < s.variants.size(); ++i) std::printf("%zu %s\n", i, s.variants[i].c_str());
            return 0;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "hm_render: error: %s\n", e.what());
            return 1;
        }
    }
    try {
        using clock = std::chrono::steady_clock;
        const auto t0 = clock::now();
        const frontend::RenderRequest req = frontend::render_request(opt);  // the edge: what follows reads req
        scene::Scene scene = frontend::load_scene(req.scene);
        frontend::print_scene_warnings(scene, "hm_render");
        const auto t_load = clock::now();

        auto device = rhi::create_device(frontend::device_desc(opt));
        frontend::print_device(*device);
        if (const rhi::PipelineCacheStatus& pc = device->info().pipeline_cache; !pc.path.empty())
            std::printf("pipeline cache: %s (%s)\n", pc.path.c_str(),
                        pc.loaded ? ("warm, " + std::to_string(pc.loaded_bytes) + " bytes").c_str() : "cold");
        else
            std::printf("pipeline cache: %s\n", pc.note.c_str());
        for (const auto& note : device->info().driver_notes) std::fprintf(stderr, "hm_render: note: %s\n", note.c_str());
        renderer::Renderer r(*device, opt.binding);
        // Environment bakes are cached by content under ~/.cache/himalaya (HM_CACHE_DIR).
        const char* cache_env = std::getenv("HM_CACHE_DIR");
        const char* home = std::getenv("HOME");
        const std::filesystem::path cache = cache_env ? cache_env : home ? std::filesystem::path(home) / ".cache/himalaya" : "";
        r.set_ibl_cache(cache, [](const std::string& step) { std::fprintf(stderr, "[ibl bake] %s\n", step.c_str()); });
        const renderer::RenderSettings& settings = req.settings;
        // Framed and counted before the renderer takes the scene (moved in: no copy of its nodes).
        const renderer::CameraView cam = frontend::pick_camera(req, scene);
        const uint64_t tris = frontend::triangle_count(scene);
        const std::string counts = "scene '" + scene.name + "': " + std::to_string(tris) + " triangles, " +
                                   std::to_string(scene.instances.size()) + " instances, " + std::to_string(scene.materials.size()) +
                                   " materials, " + std::to_string(scene.directional_lights.size()) + " directional lights\n";
        // The environment is baked with the quality preset's prefilter settings.
        r.set_scene(std::move(scene), req.scene.options);
        if (const auto* env = r.environment())
            std::printf("environment: %s in %.1f ms\n", env->from_cache ? "loaded from cache" : "baked", env->bake_ms);
        const auto t_upload = clock::now();

        auto output = device->create_texture({.format = rhi::Format::RGBA8_SRGB,
                                              .width = req.view.width,
                                              .height = req.view.height,
                                              .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                              .name = "output"});
        renderer::FrameResult frame;
        if (req.reference) {
            frame = frontend::render_reference(r, *req.reference, cam, settings, *output);
        } else {
            // Frames overlap (settings.frames_in_flight): each render() waits only for the frame
            // that used its per-frame slot; the last frame's list also copies the output back.
            const uint32_t frames = std::max(1u, req.frames);
            for (uint32_t i = 0; i < frames; ++i) frame = r.render(cam, settings, *output, i + 1 == frames);
            r.complete(frame);
        }
        const auto t_frame = clock::now();

        // Every output or none (hm/frontend/atomic_output.h): encoded first, then written and renamed.
        const auto pixels = frame.pixels.empty() ? device->read_texture(*output) : std::move(frame.pixels);
        const std::filesystem::path out = req.output;
        std::vector<frontend::OutputFile> files{
            {out, frontend::encode_png(reinterpret_cast<const uint8_t*>(pixels.data()), req.view.width, req.view.height)}};
        if (!req.exr_output.empty()) {
            const rhi::Texture* hdr = r.hdr();
            const std::vector<float> rgba = frontend::read_hdr_rgba(*device, r);
            files.push_back({req.exr_output, frontend::encode_exr(rgba.data(), hdr->width(), hdr->height())});
        }
        frontend::write_outputs(files);

        const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
        std::fputs(counts.c_str(), stdout);
        std::printf("load %.1f ms, upload %.1f ms, %u frame(s) %.1f ms (first includes pipeline creation)\n", ms(t0, t_load),
                    ms(t_load, t_upload), std::max(1u, req.frames), ms(t_upload, t_frame));
        if (opt.explain_passes) {
            std::printf("binding: %s\n", r.binding_reason().c_str());
            std::printf("passes:\n");
            for (const auto& p : frame.passes) std::printf("  %-16s %-4s %s\n", p.name.c_str(), p.ran ? "ran" : "cut", p.reason.c_str());
            // Culled on the GPU, the counts are known only once the frame ran.
            const auto counts = r.gpu_cull_counts();
            if (!counts.empty()) {
                std::printf("visible instances per view (instance_cull, of %llu):", (unsigned long long)r.gpu_scene()->instance_count());
                for (size_t i = 0; i < counts.size(); ++i) std::printf("%s %s %u", i ? "," : "", counts[i].first.c_str(), counts[i].second);
                std::printf("\n");
            }
        }
        if (opt.timings) {
            double total = 0;
            for (const auto& t : frame.timers) total += t.ms;
            std::printf("timings (%s):\n", frame.timers.empty() ? "none" : rhi::to_string(frame.timers.front().source));
            for (const auto& t : frame.timers) std::printf("  %-16s %8.3f ms\n", t.name.c_str(), t.ms);
            std::printf("  %-16s %8.3f ms\n", "total", total);
        }
        for (const auto& m : device->take_messages()) {
            // The validation layer's and KHR_debug's findings as before; the device's own notes
            // (a pipeline cache file ignored, a driver's hint) say what they are.
            const char* kind = m.type == rhi::MessageType::Validation     ? "validation"
                               : m.severity == rhi::MessageSeverity::Info ? "hm_render: note"
                                                                          : "hm_render: warning";
            std::fprintf(stderr, "%s: %s\n", kind, m.text.c_str());
        }
        for (const auto& f : files) std::printf("wrote %s\n", f.path.string().c_str());
        return 0;
    } catch (const frontend::UsageError& e) {  // a value only checkable later (the stress scene's counts)
        return frontend::usage_error(cl.program(), e);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hm_render: error: %s\n", e.what());
        return 1;
    }
}
