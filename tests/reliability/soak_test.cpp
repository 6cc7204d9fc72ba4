// Long runs on every backend: thousands of small frames with scene reloads, output resizes and
// pipeline rebuilds, checking that GPU objects (live_objects) and file descriptors stay flat,
// that everything is returned when the renderer is dropped, and (second case, without the
// layer's synchronization validation, whose history grows per submission) that the C heap in
// use and RSS stay flat. docs/reliability.md has the figures and the environment variables
// (HM_SOAK_CYCLES, HM_SOAK_FRAMES, HM_SOAK_MEMORY_CYCLES, HM_SOAK_MEMORY_FRAMES) for longer runs.
#include <catch2/catch.hpp>

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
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

// Bytes the C heap has handed out and not taken back (every arena, plus mmapped chunks): what
// the process holds through malloc/new, unlike RSS not inflated by freed-but-cached pages.
uint64_t heap_in_use() {
    const struct mallinfo2 m = mallinfo2();
    return uint64_t(m.uordblks) + uint64_t(m.hblkhd);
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

// What one soak run measured, one entry per checkpoint.
struct SoakRun {
    uint64_t frames = 0, reloads = 0, rebuilds = 0, resizes = 0;
    uint64_t live_start = 0, live_end = 0;
    std::vector<uint64_t> live, rss, heap;
    std::vector<size_t> fds;
    double seconds = 0;
};

// `cycles` cycles of `frames_per_cycle` frames, each cycle: load a scene (alternating the demo
// scene and a 9-instance stress scene), render into a new output of another size, every other
// cycle reload the shaders (alternating between the source tree and a copy whose tone mapping
// differs by an identity operation: different SPIR-V, the same image), then a checkpoint frame
// (demo scene, 32x32) that must be bit-identical to the first one, and the measurements.
SoakRun run_soak(uint32_t cycles, uint32_t frames_per_cycle, bool sync_validation, const std::string& tag) {
    const fs::path src = test::source_shader_dir();
    const test::TempDir alt_dir("soak-" + tag);
    test::copy_source_shaders(alt_dir);
    const fs::path& alt = alt_dir.path();
    {
        std::string text = test::read_text(alt / "tonemapping.frag");
        const std::string marker = "out_color = vec4(ldr, 1.0);";
        REQUIRE(text.find(marker) != std::string::npos);
        text.replace(text.find(marker), marker.size(), "out_color = vec4(ldr + vec3(0.0), 1.0);");
        std::ofstream(alt / "tonemapping.frag") << text;
    }

    const scene::Scene scenes[2] = {scene::make_demo_scene(), scene::make_stress_scene(9, 120)};
    const std::pair<uint32_t, uint32_t> sizes[3] = {{32, 32}, {48, 24}, {24, 40}};
    const auto settings = cheap_settings();

    SoakRun run;
    auto d = test::make_device(test::backend_under_test(), sync_validation);
    d->wait_idle();
    run.live_start = d->live_objects();
    const auto t0 = std::chrono::steady_clock::now();
    test::Image checkpoint_image;
    {
        renderer::Renderer r(*d);
        for (uint32_t cycle = 0; cycle < cycles; ++cycle) {
            const scene::Scene& s = scenes[cycle % 2];
            r.set_scene(s);
            ++run.reloads;
            const auto [w, h] = sizes[cycle % 3];
            auto out = d->create_texture(
                {.format = rhi::Format::RGBA8_SRGB, .width = w, .height = h, .usage = rhi::kTextureRenderTarget, .name = "soak output"});
            ++run.resizes;
            if (cycle % 2 == 1 && !std::getenv("HM_SOAK_NO_RELOAD")) {
                const auto errors = r.reload_shaders(cycle % 4 == 1 ? alt : src);
                REQUIRE(errors.empty());
                ++run.rebuilds;
            }
            const float aspect = float(w) / float(h);
            for (uint32_t f = 0; f < frames_per_cycle; ++f) {
                // A slowly moving camera so culling and cascades see different inputs.
                const float t = float(run.frames) * 0.01f;
                const glm::vec3 c = (s.bounds_min + s.bounds_max) * 0.5f;
                const float radius = glm::length(s.bounds_max - s.bounds_min);
                const auto cam =
                    renderer::look_at(c + glm::vec3(std::sin(t), 0.6f, std::cos(t)) * radius, c, 0.9f, aspect, 0.05f, radius * 4);
                r.render(cam, settings, *out);
                ++run.frames;
            }
            // Checkpoint: the same state every cycle (demo scene, 32x32), then measure.
            r.set_scene(scenes[0]);
            auto cp = d->create_texture({.format = rhi::Format::RGBA8_SRGB,
                                         .width = 32,
                                         .height = 32,
                                         .usage = rhi::kTextureRenderTarget,
                                         .name = "soak checkpoint"});
            const auto cam = renderer::frame_bounds(scenes[0].bounds_min, scenes[0].bounds_max, 1.0f);
            r.render(cam, settings, *cp);
            ++run.frames;
            const test::Image img = test::read_image(*d, *cp);
            if (cycle == 0)
                checkpoint_image = img;
            else {
                // Every checkpoint renders the same frame: bit-identical after any reload.
                INFO("cycle " << cycle);
                CHECK(test::compare(checkpoint_image, img).differing_pixels == 0);
            }
            out.reset();
            cp.reset();
            d->wait_idle();
            run.live.push_back(d->live_objects());
            // Give the allocator's free pages back first: RSS then counts what is held (incl.
            // memory outside malloc, e.g. a driver's mmapped JIT code), not what glibc caches.
            malloc_trim(0);
            run.rss.push_back(rss_bytes());
            run.heap.push_back(heap_in_use());
            run.fds.push_back(open_fds());
            test::require_no_messages(*d, tag + " cycle " + std::to_string(cycle));
        }
    }
    d->wait_idle();
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.live_end = d->live_objects();
    test::require_no_messages(*d, tag + " end");

    std::printf(
        "%s [%s]: %llu frames, %llu scene loads, %llu resizes, %llu shader reloads in %.1f s; "
        "live objects %llu (start %llu, end %llu); RSS %.1f -> %.1f MiB; heap in use %.1f -> %.1f MiB; fds %zu -> %zu\n",
        tag.c_str(), test::backend_under_test().name.c_str(), (unsigned long long)run.frames, (unsigned long long)run.reloads,
        (unsigned long long)run.resizes, (unsigned long long)run.rebuilds, run.seconds, (unsigned long long)run.live[1],
        (unsigned long long)run.live_start, (unsigned long long)run.live_end, run.rss[1] / 1048576.0, run.rss.back() / 1048576.0,
        run.heap[1] / 1048576.0, run.heap.back() / 1048576.0, run.fds[1], run.fds.back());
    for (size_t i = 0; i < run.rss.size(); i += 5)
        std::printf("[%s] checkpoint %zu: RSS %.1f MiB, heap in use %.1f MiB\n", tag.c_str(), i, run.rss[i] / 1048576.0,
                    run.heap[i] / 1048576.0);

    // GPU objects and fds: flat from the second checkpoint on (the first may still create
    // lazily cached objects), and the objects back to the start once the renderer is gone.
    for (size_t i = 1; i < run.live.size(); ++i) {
        INFO("checkpoint " << i);
        CHECK(run.live[i] == run.live[1]);
        CHECK(run.fds[i] == run.fds[1]);
    }
    CHECK(run.live_end == run.live_start);
    return run;
}

// Growth of a per-checkpoint series, robust to transient peaks (scene and size alternate, the
// layer frees some of its state lazily: the Vulkan heap reads 61.6 or 72.8 MiB at neighbouring
// checkpoints): the smallest value of the last third minus the smallest of the first third
// (from the second checkpoint on). A steady leak raises the smallest values as well.
double window_growth_mib(const std::vector<uint64_t>& v) {
    const size_t n = v.size(), third = std::max<size_t>(1, (n - 1) / 3);
    const uint64_t first = *std::min_element(v.begin() + 1, v.begin() + 1 + third);
    const uint64_t last = *std::min_element(v.end() - third, v.end());
    return (double(last) - double(first)) / 1048576.0;
}

uint32_t env_or(const char* name, uint32_t fallback) {
    const char* env = std::getenv(name);
    return env ? std::max(1u, uint32_t(std::atoi(env))) : fallback;
}

}  // namespace

// The long run, with everything validated (Vulkan: the layer's synchronization validation too).
// Memory is asserted by the next test case: the synchronization validation's own history grows
// with every submission (measured in docs/reliability.md), which would hide a leak of ours.
TEST_CASE("soak: thousands of frames with reloads, resizes and rebuilds leak nothing", "[reliability][soak]") {
    const uint32_t cycles = std::max(3u, env_or("HM_SOAK_CYCLES", 40));
    // 40 x 50 = 2000 frames (+40 checkpoint frames); ASan is ~5x slower: 400 frames there.
    const uint32_t frames_per_cycle = std::max(1u, env_or("HM_SOAK_FRAMES", kAsan ? 10 * cycles : 50 * cycles) / cycles);
    const SoakRun run = run_soak(cycles, frames_per_cycle, true, "soak");
    const double heap_growth = window_growth_mib(run.heap);
    INFO("heap growth " << heap_growth << " MiB over " << run.frames << " frames");
    // Without the synchronization validation (GL; Vulkan in the next case) the heap is flat; with
    // it, the layer adds its ~30-45 KiB per frame. Either way a leak of ours above 64 KiB per
    // frame fails here too. Not checked under ASan: its allocator is not glibc's.
    if (!kAsan) CHECK(heap_growth < 64.0 / 1024.0 * double(run.frames));
}

// Memory, measured without the synchronization validation (the rest of the layer stays on):
// the C heap in use (glibc's mallinfo2: ours, the driver's and the layer's allocations) and RSS
// must stay flat through reloads, resizes and rebuilds.
TEST_CASE("soak memory: heap in use and RSS stay flat over reloads, resizes and rebuilds", "[reliability][soak]") {
    const uint32_t cycles = std::max(6u, env_or("HM_SOAK_MEMORY_CYCLES", 24));
    const uint32_t frames_per_cycle = env_or("HM_SOAK_MEMORY_FRAMES", kAsan ? 4 : 20);
    const SoakRun run = run_soak(cycles, frames_per_cycle, false, "soak-memory");
    if (kAsan) return;  // ASan's allocator keeps freed memory in quarantine; LeakSanitizer covers leaks there
    const double heap_growth = window_growth_mib(run.heap), rss_growth = window_growth_mib(run.rss);
    std::printf("soak-memory [%s]: heap growth %.2f MiB, RSS growth %.2f MiB over %llu frames\n", test::backend_under_test().name.c_str(),
                heap_growth, rss_growth, (unsigned long long)run.frames);
    INFO("heap growth " << heap_growth << " MiB, RSS growth " << rss_growth << " MiB over " << run.frames << " frames");
    // The heap is the leak detector: a leaked 32x32 RGBA8 readback per frame alone would add
    // ~2 MiB here (frames x 4 KiB). RSS (after malloc_trim) also sees memory outside malloc
    // (mmapped driver memory, JIT code of rebuilt pipelines); it moves by a few MiB between
    // checkpoints as the two scenes alternate, so its bound only catches growth beyond that.
    CHECK(heap_growth < 1.0);
    CHECK(rss_growth < 24.0);
}
