// The renderer on every backend: built-in scenes render the expected passes, images agree
// across backends, culled passes allocate nothing, and a pass forced on where its effect cannot
// show leaves the image bit-identical.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "harness.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/builtin_scenes.h"

using namespace hm;
using test::Image;

namespace {

constexpr uint32_t kW = 160, kH = 96;

std::vector<std::string> ran(const renderer::FrameResult& f) {
    std::vector<std::string> out;
    for (const auto& p : f.passes)
        if (p.ran) out.push_back(p.name);
    return out;
}

struct Rendered {
    Image ldr, hdr;
    renderer::FrameResult frame;
    std::vector<std::string> allocated;
};

Rendered render_scene(rhi::Device& d, const scene::Scene& s, const renderer::RenderSettings& settings) {
    renderer::Renderer r(d);
    r.set_scene(s);
    auto out = d.create_texture({.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "output"});
    const auto cam = s.cameras.empty() ? renderer::frame_bounds(s.bounds_min, s.bounds_max, float(kW) / kH)
                                       : renderer::from_scene_camera(s.cameras[0], float(kW) / kH, s.bounds_min, s.bounds_max);
    Rendered res;
    res.frame = r.render(cam, settings, *out);
    res.ldr = test::read_image(d, *out);
    if (r.hdr()) res.hdr = test::read_image(d, *r.hdr());
    res.allocated = r.allocated_targets();
    return res;
}

renderer::RenderSettings small_settings() {
    renderer::RenderSettings s;
    s.shadow.resolution = 256;
    s.shadow.cascades = 2;
    return s;
}

bool finite_hdr(const Image& img) {
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x)
            for (uint32_t c = 0; c < 4; ++c)
                if (!std::isfinite(img.channel(x, y, c))) return false;
    return true;
}

}  // namespace

TEST_CASE("demo scene renders every pass it needs, identically on both backends", "[renderer]") {
    const auto demo = scene::make_demo_scene();
    Rendered mine;
    test::render_parity("demo", [&](rhi::Device& d) {
        mine = render_scene(d, demo, small_settings());
        return mine.ldr;
    });
    CHECK(ran(mine.frame) == std::vector<std::string>{"shadow", "depth_prepass", "forward", "tonemap"});
    CHECK(finite_hdr(mine.hdr));
    // Not black: the lit spheres reach well above the background.
    float brightest = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) brightest = std::max(brightest, mine.ldr.channel(x, y, 0));
    CHECK(brightest > 0.5f);
}

TEST_CASE("HDR buffer of the demo agrees across backends", "[renderer]") {
    const auto demo = scene::make_demo_scene();
    test::render_parity("demo-hdr", [&](rhi::Device& d) { return render_scene(d, demo, small_settings()).hdr; });
}

TEST_CASE("no shadow-casting light: no shadow pass and no shadow map", "[renderer]") {
    auto s = scene::make_demo_scene();
    for (auto& l : s.directional_lights) l.casts_shadows = false;
    auto d = test::make_device(test::backend_under_test());
    const auto r = render_scene(*d, s, small_settings());
    CHECK(ran(r.frame) == std::vector<std::string>{"depth_prepass", "forward", "tonemap"});
    CHECK(std::find(r.allocated.begin(), r.allocated.end(), "shadow_map") == r.allocated.end());
    const auto shadow = std::find_if(r.frame.passes.begin(), r.frame.passes.end(), [](const auto& p) { return p.name == "shadow"; });
    REQUIRE(shadow != r.frame.passes.end());
    CHECK(shadow->reason == "no shadow-casting directional light");
    test::require_no_messages(*d, "no shadows");
}

TEST_CASE("debug modes that show material inputs skip the shadow pass", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    const auto demo = scene::make_demo_scene();
    for (auto mode : {renderer::DebugMode::Normals, renderer::DebugMode::BaseColor, renderer::DebugMode::Metallic, renderer::DebugMode::Roughness,
                      renderer::DebugMode::AO, renderer::DebugMode::ShadowCascades, renderer::DebugMode::Emissive, renderer::DebugMode::UV}) {
        INFO(renderer::to_string(mode));
        auto settings = small_settings();
        settings.debug_mode = mode;
        const auto r = render_scene(*d, demo, settings);
        CHECK(ran(r.frame) == std::vector<std::string>{"depth_prepass", "forward", "tonemap"});
        CHECK(finite_hdr(r.hdr));
    }
    for (auto mode : {renderer::DebugMode::DiffuseOnly, renderer::DebugMode::SpecularOnly}) {
        auto settings = small_settings();
        settings.debug_mode = mode;
        const auto r = render_scene(*d, demo, settings);
        CHECK(ran(r.frame) == std::vector<std::string>{"shadow", "depth_prepass", "forward", "tonemap"});
    }
    test::require_no_messages(*d, "debug modes");
}

TEST_CASE("each debug mode renders identically on both backends", "[renderer]") {
    const auto demo = scene::make_demo_scene();
    for (auto mode : {renderer::DebugMode::Normals, renderer::DebugMode::BaseColor, renderer::DebugMode::Roughness, renderer::DebugMode::ShadowCascades,
                      renderer::DebugMode::DiffuseOnly, renderer::DebugMode::SpecularOnly}) {
        auto settings = small_settings();
        settings.debug_mode = mode;
        test::render_parity(std::string("debug-") + renderer::to_string(mode), [&](rhi::Device& d) { return render_scene(d, demo, settings).ldr; });
    }
}

TEST_CASE("shadow pass forced on where no shadow can show leaves the image identical", "[renderer]") {
    // The light does not cast shadows: the pass is culled. Forcing it on renders a shadow map
    // that the forward pass does not use (the light's shadow flag is off), so nothing changes.
    auto s = scene::make_demo_scene();
    for (auto& l : s.directional_lights) l.casts_shadows = false;
    auto d = test::make_device(test::backend_under_test());
    auto settings = small_settings();
    const auto culled = render_scene(*d, s, settings);
    settings.force_passes.insert("shadow");
    const auto forced = render_scene(*d, s, settings);
    CHECK(ran(culled.frame) == std::vector<std::string>{"depth_prepass", "forward", "tonemap"});
    CHECK(ran(forced.frame) == std::vector<std::string>{"shadow", "depth_prepass", "forward", "tonemap"});
    const auto cmp = test::compare(culled.hdr, forced.hdr);
    INFO(cmp.summary());
    CHECK(cmp.differing_pixels == 0);
    test::require_no_messages(*d, "forced shadow");
}

TEST_CASE("skybox forced on without an environment leaves the image identical", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    const auto demo = scene::make_demo_scene();
    auto settings = small_settings();
    const auto culled = render_scene(*d, demo, settings);
    settings.force_passes.insert("skybox");
    const auto forced = render_scene(*d, demo, settings);
    const auto forced_passes = ran(forced.frame);
    CHECK(std::count(forced_passes.begin(), forced_passes.end(), "skybox") == 1);
    CHECK(test::compare(culled.ldr, forced.ldr).differing_pixels == 0);
}

TEST_CASE("stress scene renders without masked pipelines", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    const auto s = scene::make_stress_scene(16, 200);
    const auto r = render_scene(*d, s, small_settings());
    CHECK(ran(r.frame) == std::vector<std::string>{"shadow", "depth_prepass", "forward", "tonemap"});
    CHECK(finite_hdr(r.hdr));
    test::require_no_messages(*d, "stress");
}

TEST_CASE("an empty scene clears to the background", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    scene::Scene empty;
    empty.name = "empty";
    empty.bounds_min = glm::vec3(-1);
    empty.bounds_max = glm::vec3(1);
    const auto r = render_scene(*d, empty, small_settings());
    CHECK(ran(r.frame) == std::vector<std::string>{"depth_prepass", "forward", "tonemap"});
    CHECK(finite_hdr(r.hdr));
    test::require_no_messages(*d, "empty");
}

TEST_CASE("hot reload: a broken shader keeps the previous pipeline, a fixed one replaces it", "[renderer]") {
    namespace fs = std::filesystem;
    const fs::path src = fs::path(HM_SOURCE_DIR) / "shaders";
    const fs::path dir = fs::temp_directory_path() / ("hm-reload-" + test::backend_under_test().name);
    fs::remove_all(dir);
    fs::copy(src, dir, fs::copy_options::recursive);
    auto d = test::make_device(test::backend_under_test());
    const auto demo = scene::make_demo_scene();
    renderer::Renderer r(*d);
    r.set_scene(demo);
    auto out = d->create_texture({.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "output"});
    const auto cam = renderer::from_scene_camera(demo.cameras.at(0), float(kW) / kH, demo.bounds_min, demo.bounds_max);
    const auto settings = small_settings();
    r.render(cam, settings, *out);
    const Image before = test::read_image(*d, *out);

    // Break tonemapping.frag on a known line: the error names file and line, the frame still
    // renders with the previous pipeline, bit for bit.
    const fs::path tm = dir / "tonemapping.frag";
    std::string text;
    {
        std::ifstream in(tm);
        text.assign(std::istreambuf_iterator<char>(in), {});
    }
    const std::string broken = text + "\nvoid broken() { undeclared_symbol = 1; }\n";
    std::ofstream(tm) << broken;
    const auto errors = r.reload_shaders(dir);
    REQUIRE(errors.size() == 1);
    CHECK_THAT(errors[0], Catch::Matchers::Contains("tonemapping.frag:") && Catch::Matchers::Contains("undeclared_symbol"));
    r.render(cam, settings, *out);
    CHECK(test::compare(before, test::read_image(*d, *out)).differing_pixels == 0);

    // A valid edit (output inverted) takes effect.
    std::string inverted = text;
    const std::string marker = "out_color = vec4(ldr, 1.0);";
    REQUIRE(inverted.find(marker) != std::string::npos);
    inverted.replace(inverted.find(marker), marker.size(), "out_color = vec4(1.0 - ldr, 1.0);");
    std::ofstream(tm) << inverted;
    CHECK(r.reload_shaders(dir).empty());
    r.render(cam, settings, *out);
    const Image after = test::read_image(*d, *out);
    CHECK(test::compare(before, after).differing_pixels > uint64_t(kW) * kH / 2);
    test::require_no_messages(*d, "hot reload");
    fs::remove_all(dir);
}
