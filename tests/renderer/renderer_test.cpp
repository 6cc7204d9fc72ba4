// The renderer on every backend: built-in scenes render the expected passes, images agree
// across backends, culled passes allocate nothing, and a pass forced on where its effect cannot
// show leaves the image bit-identical.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "harness.h"
#include "render_scene.h"
#include "hm/renderer/renderer.h"
#include "hm/renderer/test_access.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/geometry.h"

#include <glm/gtc/matrix_transform.hpp>

using namespace hm;
using test::Image;

namespace {

constexpr uint32_t kW = 160, kH = 96;

// Every frame here is a kW x kH thumbnail. `forced`: passes kept even where the scene does not
// call for them (TestAccess).
test::Frame render_scene(rhi::Device& d, const scene::Scene& s, const renderer::RenderSettings& settings,
                         const std::set<std::string>& forced = {}) {
    return test::render_frame(d, s, settings, kW, kH, {}, forced);
}

renderer::RenderSettings default_small_settings() {
    renderer::RenderSettings s;
    s.shadow.resolution = 256;
    s.shadow.cascades = 2;
    return s;
}

// The raster passes alone: the screen-space passes (GTAO, contact shadows) have their own
// tests (screen_space_test.cpp); here they are off so the pass lists stay the seed's.
renderer::RenderSettings small_settings() {
    renderer::RenderSettings s = default_small_settings();
    s.ao.enabled = false;
    s.contact.enabled = false;
    return s;
}

}  // namespace

TEST_CASE("demo scene renders every pass it needs, identically on both backends", "[renderer]") {
    const auto demo = scene::make_demo_scene();
    test::Frame mine;
    test::render_parity(
        "demo",
        [&](rhi::Device& d) {
            mine = render_scene(d, demo, default_small_settings());
            return mine.ldr;
        },
        0.0f, test::demo_scene_rule("demo"));
    CHECK(test::ran_passes(mine.result) ==
          std::vector<std::string>{"shadow", "depth_prepass", "gtao", "gtao_filter", "contact_shadows", "forward", "tonemap"});
    CHECK(test::all_finite(mine.hdr));
    // Not black: the lit spheres reach well above the background.
    float brightest = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) brightest = std::max(brightest, mine.ldr.channel(x, y, 0));
    CHECK(brightest > 0.5f);
}

TEST_CASE("HDR buffer of the demo agrees across backends", "[renderer]") {
    const auto demo = scene::make_demo_scene();
    test::render_parity(
        "demo-hdr", [&](rhi::Device& d) { return render_scene(d, demo, small_settings()).hdr; }, 0.0f, test::demo_scene_rule("demo-hdr"));
}

TEST_CASE("no shadow-casting light: no shadow pass and no shadow map", "[renderer]") {
    auto s = scene::make_demo_scene();
    for (auto& l : s.directional_lights) l.casts_shadows = false;
    auto d = test::make_device(test::backend_under_test());
    const auto r = render_scene(*d, s, small_settings());
    CHECK(test::ran_passes(r.result) == std::vector<std::string>{"depth_prepass", "forward", "tonemap"});
    CHECK(std::find(r.allocated.begin(), r.allocated.end(), "shadow_map") == r.allocated.end());
    CHECK(test::pass_reason(r.result, "shadow") == "no shadow-casting directional light");
    test::require_no_messages(*d, "no shadows");
}

TEST_CASE("debug modes that show material inputs skip the shadow pass", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    const auto demo = scene::make_demo_scene();
    for (auto mode :
         {renderer::DebugMode::Normals, renderer::DebugMode::BaseColor, renderer::DebugMode::Metallic, renderer::DebugMode::Roughness,
          renderer::DebugMode::AO, renderer::DebugMode::ShadowCascades, renderer::DebugMode::Emissive, renderer::DebugMode::UV}) {
        INFO(renderer::to_string(mode));
        auto settings = small_settings();
        settings.debug_mode = mode;
        const auto r = render_scene(*d, demo, settings);
        CHECK(test::ran_passes(r.result) == std::vector<std::string>{"depth_prepass", "forward", "tonemap"});
        CHECK(test::all_finite(r.hdr));
    }
    for (auto mode : {renderer::DebugMode::DiffuseOnly, renderer::DebugMode::SpecularOnly}) {
        auto settings = small_settings();
        settings.debug_mode = mode;
        const auto r = render_scene(*d, demo, settings);
        CHECK(test::ran_passes(r.result) == std::vector<std::string>{"shadow", "depth_prepass", "forward", "tonemap"});
    }
    test::require_no_messages(*d, "debug modes");
}

TEST_CASE("each debug mode renders identically on both backends", "[renderer]") {
    const auto demo = scene::make_demo_scene();
    for (auto mode : {renderer::DebugMode::Normals, renderer::DebugMode::BaseColor, renderer::DebugMode::Roughness,
                      renderer::DebugMode::ShadowCascades, renderer::DebugMode::DiffuseOnly, renderer::DebugMode::SpecularOnly}) {
        auto settings = small_settings();
        settings.debug_mode = mode;
        const std::string name = std::string("debug-") + renderer::to_string(mode);
        test::render_parity(
            name, [&](rhi::Device& d) { return render_scene(d, demo, settings).ldr; }, 0.0f, test::demo_scene_rule(name));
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
    const auto forced = render_scene(*d, s, settings, {"shadow"});
    CHECK(test::ran_passes(culled.result) == std::vector<std::string>{"depth_prepass", "forward", "tonemap"});
    CHECK(test::ran_passes(forced.result) == std::vector<std::string>{"shadow", "depth_prepass", "forward", "tonemap"});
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
    const auto forced = render_scene(*d, demo, settings, {"skybox"});
    const auto forced_passes = test::ran_passes(forced.result);
    CHECK(std::count(forced_passes.begin(), forced_passes.end(), "skybox") == 1);
    CHECK(test::compare(culled.ldr, forced.ldr).differing_pixels == 0);
}

// Named for what it checks (issue 36; it was "renders without masked pipelines", which nothing
// here looks at): the pass list of a scene with no masked material, finite values, no messages.
TEST_CASE("stress scene (16 x 200 instances, no masked material) runs the opaque passes, finite, without messages", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    const auto s = scene::make_stress_scene(16, 200);
    const auto r = render_scene(*d, s, small_settings());
    CHECK(test::ran_passes(r.result) == std::vector<std::string>{"shadow", "depth_prepass", "forward", "tonemap"});
    CHECK(test::all_finite(r.hdr));
    test::require_no_messages(*d, "stress");
}

TEST_CASE("an empty scene clears to the background", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    scene::Scene empty;
    empty.name = "empty";
    empty.bounds_min = glm::vec3(-1);
    empty.bounds_max = glm::vec3(1);
    auto settings = small_settings();
    settings.background = glm::vec4(0.25f, 0.5f, 0.75f, 1.0f);  // exact in half precision
    const auto r = render_scene(*d, empty, settings);
    CHECK(test::ran_passes(r.result) == std::vector<std::string>{"depth_prepass", "forward", "tonemap"});
    CHECK(test::all_finite(r.hdr));
    // The promise of the name: every HDR pixel is the background, exactly.
    uint32_t other = 0;
    for (uint32_t y = 0; y < r.hdr.height; ++y)
        for (uint32_t x = 0; x < r.hdr.width; ++x)
            for (uint32_t c = 0; c < 3; ++c)
                if (r.hdr.channel(x, y, c) != settings.background[int(c)]) ++other;
    INFO("channels that are not the background: " << other << ", first pixel " << r.hdr.channel(0, 0, 0) << " " << r.hdr.channel(0, 0, 1)
                                                  << " " << r.hdr.channel(0, 0, 2));
    CHECK(r.hdr.width == kW);
    CHECK(other == 0);
    test::require_no_messages(*d, "empty");
}

TEST_CASE("hot reload: a broken shader keeps the previous pipeline, a fixed one replaces it", "[renderer]") {
    const test::TempDir dir("reload");
    test::copy_source_shaders(dir);
    auto d = test::make_device(test::backend_under_test());
    const auto demo = scene::make_demo_scene();
    renderer::Renderer r(*d);
    r.set_scene(demo);
    auto out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "output"});
    const auto cam = test::scene_camera(demo, kW, kH);
    const auto settings = small_settings();
    r.render(cam, settings, *out);
    const Image before = test::read_image(*d, *out);

    // Break tonemapping.frag on a known line: the error names file and line, the frame still
    // renders with the previous pipeline, bit for bit.
    const auto tm = dir / "tonemapping.frag";
    const std::string text = test::read_text(tm);
    const std::string broken = text + "\nvoid broken() { undeclared_symbol = 1; }\n";
    std::ofstream(tm) << broken;
    const auto errors = r.reload_shaders(dir.path());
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
    CHECK(r.reload_shaders(dir.path()).empty());
    r.render(cam, settings, *out);
    const Image after = test::read_image(*d, *out);
    CHECK(test::compare(before, after).differing_pixels > uint64_t(kW) * kH / 2);
    test::require_no_messages(*d, "hot reload");
}

namespace {

// A camera-facing quad (z = 0, facing +Z) textured with a 2x1 image: left texel red, right green.
scene::Scene two_colour_quad(const scene::TextureTransform& xf, int texcoord, glm::vec2 uv1_scale) {
    scene::Scene s;
    s.name = "two-colour quad";
    scene::Image img;
    img.width = 2;
    img.height = 1;
    img.color_space = scene::ColorSpace::Srgb;
    img.rgba8 = {255, 0, 0, 255, 0, 255, 0, 255};
    img.source = "two-colour";
    s.images.push_back(img);
    s.samplers.push_back(
        {.mag_filter = scene::Filter::Nearest, .min_filter = scene::Filter::Nearest, .mip_filter = scene::MipFilter::None});
    scene::Material m;
    m.name = "quad";
    m.base_color = {.image = 0, .sampler = 0, .texcoord = texcoord, .transform = xf};
    s.materials.push_back(m);
    scene::Primitive p = scene::make_plane({2.0f, 2.0f});
    // make_plane lies in XZ facing +Y: turn it to face +Z.
    for (auto& v : p.vertices) {
        v.position = glm::vec3(v.position.x, -v.position.z, v.position.y);
        v.normal = glm::vec3(0, 0, 1);
        v.uv1 = v.uv0 * uv1_scale;
    }
    p.material = 0;
    scene::compute_primitive_bounds(p);
    s.meshes.push_back({"quad", {p}});
    s.instances.push_back({0, glm::mat4(1.0f)});
    scene::Camera cam;
    cam.name = "front";
    cam.yfov = 0.9f;
    cam.znear = 0.1f;
    cam.world = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 1.2f));
    s.cameras.push_back(cam);
    scene::compute_bounds(s);
    return s;
}

}  // namespace

TEST_CASE("KHR_texture_transform and texCoord 1 are applied by the shaders", "[renderer]") {
    auto settings = small_settings();
    settings.debug_mode = renderer::DebugMode::BaseColor;
    // Identity: red on the left half, green on the right.
    const Image plain = test::render_parity("uv-identity", [&](rhi::Device& d) {
        return render_scene(d, two_colour_quad({}, 0, {1, 1}), settings).ldr;
    });
    CHECK(plain.channel(20, kH / 2, 0) > 0.9f);
    CHECK(plain.channel(kW - 20, kH / 2, 1) > 0.9f);
    // Offset by half a texture: the colours swap.
    scene::TextureTransform shift;
    shift.offset = {0.5f, 0.0f};
    const Image shifted = test::render_parity("uv-offset", [&](rhi::Device& d) {
        return render_scene(d, two_colour_quad(shift, 0, {1, 1}), settings).ldr;
    });
    CHECK(shifted.channel(20, kH / 2, 1) > 0.9f);
    CHECK(shifted.channel(kW - 20, kH / 2, 0) > 0.9f);
    // texCoord 1 with uv1 = uv0 * (0.5, 1): the whole quad samples the left (red) texel.
    const Image second = test::render_parity("uv-texcoord1", [&](rhi::Device& d) {
        return render_scene(d, two_colour_quad({}, 1, {0.49f, 1}), settings).ldr;
    });
    CHECK(second.channel(kW - 20, kH / 2, 0) > 0.9f);
    CHECK(second.channel(kW - 20, kH / 2, 1) < 0.1f);
}

TEST_CASE("BC5 normal maps render like RGB normal maps, identically on both backends", "[renderer]") {
    const auto demo = scene::make_demo_scene();
    auto settings = small_settings();
    settings.debug_mode = renderer::DebugMode::Normals;
    auto render = [&](rhi::Device& d, bool bc5) {
        renderer::Renderer r(d);
        r.set_scene(demo, {.bc5_normal_maps = bc5});
        if (bc5) CHECK(r.gpu_scene()->bc5_textures() >= 1);
        auto out = d.create_texture(
            {.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "output"});
        r.render(test::scene_camera(demo, kW, kH), settings, *out);
        return test::read_image(d, *out);
    };
    // One (RGB, BC5) pair per render: render_parity renders on the parity device, the device
    // under test and, where their anisotropy differs, again at the stored references' setting.
    // Each pair comes from one device at one setting (comparing across them measured the
    // anisotropy, not BC5: 13 pixels on Dawn-on-NVIDIA).
    std::vector<std::pair<Image, Image>> pairs;
    test::render_parity(
        "bc5-normals",
        [&](rhi::Device& d) {
            Image rgb = render(d, false);
            pairs.emplace_back(std::move(rgb), render(d, true));
            return pairs.back().second;
        },
        0.0f, test::demo_scene_rule("bc5-normals"));
    REQUIRE(!pairs.empty());
    for (const auto& [rgb, bc5] : pairs) {
        // Compression error: the normal (0.5 + 0.5 n, sRGB-encoded in debug output) moves by a few
        // 8-bit steps at most where the bump map has detail.
        const auto cmp = test::compare(rgb, bc5, 0.08f);
        INFO(cmp.summary());
        CHECK(cmp.differing_pixels == 0);
        CHECK(cmp.max_channel_difference > 0.0f);  // the BC5 path really shaded the torus
        std::printf("[bc5] largest normal-debug difference vs RGB: %g\n", cmp.max_channel_difference);
    }
}
