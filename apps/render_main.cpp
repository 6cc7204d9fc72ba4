// hm_render: the headless render command (the project's main job). Renders a glTF file or a
// built-in scene to a PNG (and optionally the HDR buffer to EXR) on the backend chosen at run
// time. Exit 0 on success, 1 with a message on any failure, 2 on bad arguments.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <stb/stb_image_write.h>

#include "hm/renderer/renderer.h"
#include "hm/rhi/device.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/gltf.h"
#include "hm/scene/image.h"
#include "options.h"

using namespace hm;

int main(int argc, char** argv) {
    apps::Options opt;
    try {
        opt = apps::parse_options(argc, argv, "hm_render");
    } catch (const apps::UsageError& e) {
        std::fprintf(stderr, "hm_render: %s\n(see hm_render --help)\n", e.what());
        return 2;
    }
    if (opt.help) {
        std::fputs(apps::help_text("hm_render").c_str(), stdout);
        return 0;
    }
    try {
        using clock = std::chrono::steady_clock;
        const auto t0 = clock::now();
        scene::Scene scene = apps::load_scene(opt);
        apps::print_scene_warnings(scene, "hm_render");
        const auto t_load = clock::now();

        auto device = rhi::create_device(apps::device_desc(opt));
        const auto& info = device->info();
        std::printf("device: %s | %s | %s (%s)\n", rhi::to_string(info.backend), info.api_version.c_str(), info.device_name.c_str(),
                    info.context.c_str());
        for (const auto& note : info.driver_notes) std::fprintf(stderr, "hm_render: note: %s\n", note.c_str());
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

        auto output = device->create_texture({.format = rhi::Format::RGBA8_SRGB, .width = opt.width, .height = opt.height,
                                              .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled, .name = "output"});
        const renderer::CameraView cam = apps::pick_camera(opt, scene);
        renderer::FrameResult frame;
        for (uint32_t i = 0; i < std::max(1u, opt.frames); ++i) frame = r.render(cam, settings, *output);
        const auto t_frame = clock::now();

        const auto pixels = device->read_texture(*output);
        std::filesystem::path out = opt.output;
        if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
        if (!stbi_write_png(out.string().c_str(), int(opt.width), int(opt.height), 4, pixels.data(), int(opt.width * 4)))
            throw std::runtime_error(out.string() + ": cannot write PNG");
        if (!opt.exr_output.empty()) apps::write_hdr_exr(*device, r, opt.exr_output);

        const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
        uint64_t tris = 0;
        for (const auto& inst : scene.instances)
            if (inst.mesh >= 0 && size_t(inst.mesh) < scene.meshes.size())
                for (const auto& p : scene.meshes[inst.mesh].primitives) tris += p.indices.size() / 3;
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
        std::printf("wrote %s\n", out.string().c_str());
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hm_render: error: %s\n", e.what());
        return 1;
    }
}
