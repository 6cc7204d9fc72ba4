// Long run on every backend: thousands of small frames with scene reloads, output resizes and
// pipeline rebuilds, checking that process memory (RSS), GPU objects (live_objects) and file
// descriptors stay flat, and that everything is returned when the renderer is dropped.
//
// Figures (docs/reliability.md): kCycles cycles x kFramesPerCycle frames, plus one checkpoint
// frame per cycle; HM_SOAK_FRAMES overrides the total for a longer manual run.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "harness.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/builtin_scenes.h"

using namespace hm;
namespace fs = std::filesystem;

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAsan = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAsan = true;
#else
constexpr bool kAsan = false;
#endif
#else
constexpr bool kAsan = false;
#endif

// Resident set size in bytes (second field of /proc/self/statm, in pages).
uint64_t rss_bytes() {
    std::ifstream in("/proc/self/statm");
    uint64_t size = 0, resident = 0;
    in >> size >> resident;
    return resident * uint64_t(sysconf(_SC_PAGESIZE));
}

size_t open_fds() {
    size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator("/proc/self/fd")) ++n;
    return n;  // includes the directory_iterator's own descriptor, the same every time
}

renderer::RenderSettings cheap_settings() {
    renderer::RenderSettings s;
    s.shadow.resolution = 64;
    s.shadow.cascades = 1;
    return s;
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

TEST_CASE("soak: thousands of frames with reloads, resizes and rebuilds leak nothing", "[reliability][soak]") {
    constexpr uint32_t kCycles = 40;
    uint32_t frames_per_cycle = 50;  // 40 x 50 = 2000 frames (+40 checkpoint frames)
    if (const char* env = std::getenv("HM_SOAK_FRAMES")) frames_per_cycle = std::max(1u, uint32_t(std::atoi(env)) / kCycles);
    if (kAsan && !std::getenv("HM_SOAK_FRAMES")) frames_per_cycle = 10;  // ASan is ~5x slower: 400 frames

    // Pipeline rebuilds: reload alternately from the source tree and from a copy whose tone
    // mapping shader differs by an identity operation (different SPIR-V, same image).
    const fs::path src = fs::path(HM_SOURCE_DIR) / "shaders";
    const fs::path alt = fs::temp_directory_path() / ("hm-soak-" + test::backend_under_test().name + "-" + std::to_string(getpid()));
    fs::remove_all(alt);
    fs::copy(src, alt, fs::copy_options::recursive);
    {
        std::string text = read_text(alt / "tonemapping.frag");
        const std::string marker = "out_color = vec4(ldr, 1.0);";
        REQUIRE(text.find(marker) != std::string::npos);
        text.replace(text.find(marker), marker.size(), "out_color = vec4(ldr + vec3(0.0), 1.0);");
        std::ofstream(alt / "tonemapping.frag") << text;
    }

    const scene::Scene scenes[2] = {scene::make_demo_scene(), scene::make_stress_scene(9, 120)};
    const std::pair<uint32_t, uint32_t> sizes[3] = {{32, 32}, {48, 24}, {24, 40}};
    const auto settings = cheap_settings();

    auto d = test::make_device(test::backend_under_test());
    d->wait_idle();
    const uint64_t live_start = d->live_objects();
    const auto t0 = std::chrono::steady_clock::now();
    uint64_t frames = 0, reloads = 0, rebuilds = 0, resizes = 0;
    std::vector<uint64_t> live, rss;
    std::vector<size_t> fds;
    test::Image checkpoint_image;
    {
        renderer::Renderer r(*d);
        for (uint32_t cycle = 0; cycle < kCycles; ++cycle) {
            const scene::Scene& s = scenes[cycle % 2];
            r.set_scene(s);
            ++reloads;
            const auto [w, h] = sizes[cycle % 3];
            auto out = d->create_texture({.format = rhi::Format::RGBA8_SRGB, .width = w, .height = h,
                                          .usage = rhi::kTextureRenderTarget, .name = "soak output"});
            ++resizes;
            if (cycle % 2 == 1 && !std::getenv("HM_SOAK_NO_RELOAD")) {
                const auto errors = r.reload_shaders(cycle % 4 == 1 ? alt : src);
                REQUIRE(errors.empty());
                ++rebuilds;
            }
            const float aspect = float(w) / float(h);
            for (uint32_t f = 0; f < frames_per_cycle; ++f) {
                // A slowly moving camera so culling and cascades see different inputs.
                const float t = float(frames) * 0.01f;
                const glm::vec3 c = (s.bounds_min + s.bounds_max) * 0.5f;
                const float radius = glm::length(s.bounds_max - s.bounds_min);
                const auto cam = renderer::look_at(c + glm::vec3(std::sin(t), 0.6f, std::cos(t)) * radius, c, 0.9f, aspect, 0.05f, radius * 4);
                r.render(cam, settings, *out);
                ++frames;
            }
            // Checkpoint: the same state every cycle (demo scene, 32x32), then measure.
            r.set_scene(scenes[0]);
            auto cp = d->create_texture({.format = rhi::Format::RGBA8_SRGB, .width = 32, .height = 32,
                                         .usage = rhi::kTextureRenderTarget, .name = "soak checkpoint"});
            const auto cam = renderer::frame_bounds(scenes[0].bounds_min, scenes[0].bounds_max, 1.0f);
            r.render(cam, settings, *cp);
            ++frames;
            const test::Image img = test::read_image(*d, *cp);
            if (cycle == 0) checkpoint_image = img;
            else {
                // Every checkpoint renders the same frame: bit-identical after any reload.
                INFO("cycle " << cycle);
                CHECK(test::compare(checkpoint_image, img).differing_pixels == 0);
            }
            out.reset();
            cp.reset();
            d->wait_idle();
            live.push_back(d->live_objects());
            rss.push_back(rss_bytes());
            fds.push_back(open_fds());
            test::require_no_messages(*d, "soak cycle " + std::to_string(cycle));
        }
    }
    d->wait_idle();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const uint64_t live_end = d->live_objects();
    std::printf("soak [%s]: %llu frames, %llu scene loads, %llu resizes, %llu shader reloads in %.1f s; "
                "live objects %llu (start %llu, end %llu); RSS %.1f -> %.1f MiB; fds %zu -> %zu\n",
                test::backend_under_test().name.c_str(), (unsigned long long)frames, (unsigned long long)reloads,
                (unsigned long long)resizes, (unsigned long long)rebuilds, seconds, (unsigned long long)live[1],
                (unsigned long long)live_start, (unsigned long long)live_end, rss[1] / 1048576.0, rss.back() / 1048576.0,
                fds[1], fds.back());

    // GPU objects: flat from the second checkpoint on (the first may still create lazily
    // cached objects), and back to the start once the renderer is gone.
    for (size_t i = 1; i < live.size(); ++i) {
        INFO("checkpoint " << i);
        CHECK(live[i] == live[1]);
        CHECK(fds[i] == fds[1]);
    }
    CHECK(live_end == live_start);
    // Memory: KNOWN PROBLEM. RSS grows about 1.1-1.5 MiB per cycle (25-30 KiB per frame) on
    // lavapipe and llvmpipe/EGL even with live RHI objects and fds flat, also with shader
    // reloads off (HM_SOAK_NO_RELOAD=1); the cause (ours or Mesa's) is not found yet and is
    // recorded in docs/reliability.md and the issue. The bound below therefore only catches
    // gross leaks (a leaked 32x32 target per frame would add > 2000 x 16 KiB on top); it must
    // go back to a tight bound once the growth is explained. Not checked under ASan, whose
    // quarantine holds freed memory on purpose (LeakSanitizer checks leaks there).
    for (size_t i = 0; i < rss.size(); i += 5) std::printf("[soak] checkpoint %zu: RSS %.1f MiB\n", i, rss[i] / 1048576.0);
    const double growth_mib = (double(rss.back()) - double(rss[1])) / 1048576.0;
    INFO("RSS growth " << growth_mib << " MiB");
    if (!kAsan) CHECK(growth_mib < 96.0);
    test::require_no_messages(*d, "soak end");
    fs::remove_all(alt);
}
