// Anti-aliasing through the renderer (RenderSettings::msaa, RenderSettings::fxaa). The truth is
// an 8x supersampled render of the same view: the scene at 8x the size with no AA, each 8x8
// block averaged on the CPU in linear light. The scene is a grid of spheres in the base-colour
// debug view (unlit, one flat colour per material), so every difference from that truth is an
// edge. MSAA must at least halve the no-AA edge error; FXAA must reduce it.
#include <catch2/catch.hpp>

#include <cmath>

#include "../support/render_scene.h"
#include "../support/rhi_error.h"
#include "../support/skip.h"
#include "hm/scene/builtin_scenes.h"

using namespace hm;

namespace {

constexpr uint32_t kW = 72, kH = 48, kSuper = 8;

float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

scene::Scene edge_scene() {
    // 25 spheres: silhouettes at every angle against each other and the background.
    return scene::make_stress_scene(25, 160);
}

renderer::RenderSettings unlit(uint32_t msaa, bool fxaa) {
    renderer::RenderSettings s;
    s.debug_mode = renderer::DebugMode::BaseColor;
    s.shadow.enabled = false;
    s.msaa = msaa;
    s.fxaa = fxaa;
    return s;
}

// Linear RGB of an RGBA8_SRGB image, box-averaged over `block` x `block` pixels.
std::vector<float> linear_downsampled(const test::Image& img, uint32_t block) {
    const uint32_t w = img.width / block, h = img.height / block;
    std::vector<float> out(size_t(w) * h * 3, 0.0f);
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x)
            for (uint32_t c = 0; c < 3; ++c)
                out[(size_t(y / block) * w + x / block) * 3 + c] += srgb_to_linear(img.channel(x, y, c)) / float(block * block);
    return out;
}

double mean_abs_error(const std::vector<float>& a, const std::vector<float>& b) {
    double sum = 0;
    for (size_t i = 0; i < a.size(); ++i) sum += std::abs(double(a[i]) - double(b[i]));
    return sum / double(a.size());
}

// Mean |error| of a render of the edge scene at `msaa` / `fxaa` against the 8x supersampled
// truth. Each image also agrees with the live parity device. FXAA's bilinear taps land up to
// 3/255 apart on lavapipe and llvmpipe in a pixel (measured: 1 of 3456); across families the
// silhouettes of this thumbnail differ as the demo scene's do (test::demo_scene_rule). No stored
// reference: the truth is the supersampled render.
struct EdgeError {
    rhi::Device& device;
    scene::Scene scene = edge_scene();
    std::vector<float> truth = linear_downsampled(test::render_frame(device, scene, unlit(1, false), kW* kSuper, kH* kSuper).ldr, kSuper);

    double operator()(uint32_t msaa, bool fxaa) const {
        const std::string name = "aa-spheres-msaa" + std::to_string(msaa) + (fxaa ? "-fxaa" : "");
        const test::Image img = test::render_parity(
            name, [&](rhi::Device& dev) { return test::render_frame(dev, scene, unlit(msaa, fxaa), kW, kH).ldr; },
            fxaa ? 4.0f / 255.0f : 0.0f, test::demo_scene_rule(name), test::StoredReference::None);
        return mean_abs_error(linear_downsampled(img, 1), truth);
    }
};

}  // namespace

TEST_CASE("antialiasing: MSAA and FXAA reduce the edge error against an 8x supersampled render", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    const EdgeError error{*d};
    const double none = error(1, false), msaa4 = error(4, false), fxaa = error(1, true);
    WARN("[aa] " << test::backend_under_test().name << " mean |error| vs 8x supersampled: none " << none << ", msaa 4 " << msaa4 << " ("
                 << msaa4 / none << "x), fxaa " << fxaa << " (" << fxaa / none << "x)");
    REQUIRE(none > 1e-3);  // the scene has edges to get wrong
    CHECK(msaa4 <= 0.5 * none);
    CHECK(fxaa <= 0.9 * none);
}

// A device without 8x reports the case skipped with its reason (ctest counts it apart); the
// renderer's refusal of 8x there is tested in conformance_msaa.cpp. No CPU device of the matrix
// has 8x (PLATFORM.md), so this runs only on a GPU (bench/run_device.sh's parity stage).
TEST_CASE("antialiasing: MSAA 8x is at least as close to the supersampled render as 4x", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    const rhi::DeviceInfo& info = d->info();
    if (!(info.color_sample_counts & info.depth_sample_counts & 8u))
        return test::skip_optional("'" + info.device_name + "' has no 8x MSAA (colour " +
                                   rhi::sample_counts_string(info.color_sample_counts) + ", depth " +
                                   rhi::sample_counts_string(info.depth_sample_counts) + ")");
    const EdgeError error{*d};
    const double msaa4 = error(4, false), msaa8 = error(8, false);
    WARN("[aa] msaa 4 " << msaa4 << ", msaa 8 " << msaa8 << " (" << msaa8 / msaa4 << "x)");
    CHECK(msaa8 <= msaa4 * 1.05);
}

TEST_CASE("antialiasing: msaa 1 allocates no multisampled target, msaa 4 resolves before tonemapping", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    // Lit, with a shadow light: GTAO and contact shadows run.
    const scene::Scene s = scene::make_stress_scene(4, 80);
    renderer::RenderSettings settings;
    settings.shadow.resolution = 256;
    settings.shadow.cascades = 1;
    const test::Frame plain = test::render_frame(*d, s, settings, 48, 32);
    CHECK(plain.max_target_samples == 1u);
    CHECK_FALSE(test::pass_ran(plain.result, "msaa_resolve"));
    CHECK_FALSE(test::pass_ran(plain.result, "fxaa"));
    // A pass that is not in the frame's graph is still a row of the report (the pass table).
    CHECK(test::pass_reason(plain.result, "fxaa").find("FXAA is off") != std::string::npos);
    CHECK(test::pass_reason(plain.result, "msaa_resolve").find("msaa is 1") != std::string::npos);
    for (const std::string& name : plain.allocated) CHECK(name.find("_msaa") == std::string::npos);

    settings.msaa = 4;
    settings.fxaa = true;
    const test::Frame aa = test::render_frame(*d, s, settings, 48, 32);
    test::require_no_messages(*d, "msaa 4 + fxaa frame");
    CHECK(aa.max_target_samples == 4u);
    CHECK(test::pass_ran(aa.result, "msaa_resolve"));
    CHECK(test::pass_ran(aa.result, "fxaa"));
    // GTAO and contact shadows still run, on the resolved depth.
    CHECK(test::pass_ran(aa.result, "gtao"));
    CHECK(test::pass_ran(aa.result, "contact_shadows"));
    // The resolved HDR target is what hdr() shows (single-sample, readable).
    REQUIRE(aa.hdr.width == 48u);
}

TEST_CASE("antialiasing: an msaa count the device lacks is an error naming its counts", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    const scene::Scene s = scene::make_stress_scene(1, 40);
    renderer::RenderSettings settings;
    settings.msaa = 3;
    REQUIRE_THROWS_MATCHES(test::render_frame(*d, s, settings, 16, 16), rhi::Error,
                           test::IsRhiError(rhi::ErrorCode::Misuse, "msaa 3: samples 3 is not a sample count"));
    const uint32_t have = d->info().color_sample_counts & d->info().depth_sample_counts;
    for (uint32_t n : {2u, 8u})
        if (!(have & n)) {
            settings.msaa = n;
            REQUIRE_THROWS_MATCHES(
                test::render_frame(*d, s, settings, 16, 16), rhi::Error,
                test::IsRhiError(rhi::ErrorCode::Unsupported,
                                 "msaa " + std::to_string(n) + ": " + std::to_string(n) + " samples are not supported by '" +
                                     d->info().device_name + "' for colour and depth targets; it has " + rhi::sample_counts_string(have),
                                 std::to_string(n) + "x MSAA colour and depth targets"));
        }
}
