// Screen-space effects (issue 5): GTAO with bent normals and contact shadows. Both compute
// passes agree bit for bit across backends, produce plausible values where the geometry says
// what to expect (a crease, open ground, the ground beside an object on the side away from the
// light), and are culled, with nothing allocated, when their conditions fail.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "harness.h"
#include "render_scene.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/builtin_scenes.h"

using namespace hm;
using test::Image;

namespace {

constexpr uint32_t kW = 256, kH = 144;

test::Frame render_scene(rhi::Device& d, const scene::Scene& s, const renderer::RenderSettings& settings, uint32_t w = kW,
                         uint32_t h = kH) {
    return test::render_frame(d, s, settings, w, h);
}

renderer::RenderSettings small_settings() {
    renderer::RenderSettings s;
    s.shadow.resolution = 256;
    s.shadow.cascades = 2;
    return s;
}

bool allocated(const test::Frame& r, const std::string& name) {
    return std::find(r.allocated.begin(), r.allocated.end(), name) != r.allocated.end();
}

// The pixel a world point lands on (row 0 = top on every backend: the Y flip is in the projection).
glm::ivec2 pixel_of(const renderer::CameraView& cam, glm::vec3 p, uint32_t w, uint32_t h) {
    const glm::vec4 clip = cam.projection * cam.view * glm::vec4(p, 1.0f);
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    return {int(std::floor((ndc.x * 0.5f + 0.5f) * float(w))), int(std::floor((ndc.y * 0.5f + 0.5f) * float(h)))};
}

// Mean / min / max of channel 0 over a (2r+1)^2 window.
struct Stats {
    float mean = 0, min = 1e30f, max = -1e30f;
};
Stats window(const Image& img, glm::ivec2 c, int r) {
    Stats s;
    int n = 0;
    for (int y = c.y - r; y <= c.y + r; ++y)
        for (int x = c.x - r; x <= c.x + r; ++x) {
            const float v = img.channel(uint32_t(std::clamp(x, 0, int(img.width) - 1)), uint32_t(std::clamp(y, 0, int(img.height) - 1)), 0);
            s.mean += v;
            s.min = std::min(s.min, v);
            s.max = std::max(s.max, v);
            ++n;
        }
    s.mean /= float(n);
    return s;
}

// The demo's front-row centre sphere (radius 0.8) stands on the ground here (builtin_scenes.cpp).
const glm::vec3 kFrontSphereBase(0.0f, 0.0f, 2.4f);
const glm::vec3 kOpenGround(0.0f, 0.0f, 9.0f);  // more than 6 units from any object

void dump(const std::string& name, const Image& img) {
    if (const char* dir = std::getenv("HM_SCREEN_SPACE_DUMP")) test::write_png(std::string(dir) + "/" + name + ".png", img);
}

}  // namespace

TEST_CASE("demo with GTAO and contact shadows renders identically on both backends", "[screen-space]") {
    const auto demo = scene::make_demo_scene();
    test::Frame mine;
    test::render_parity(
        "screen-space-demo",
        [&](rhi::Device& d) {
            mine = render_scene(d, demo, small_settings());
            return mine.hdr;
        },
        0.0f, test::demo_scene_rule("screen-space-demo"));
    dump("demo", mine.ldr);
    CHECK(test::pass_ran(mine.result, "gtao"));
    CHECK(test::pass_ran(mine.result, "gtao_filter"));
    CHECK(test::pass_ran(mine.result, "contact_shadows"));
    CHECK(allocated(mine, "ao_bent"));
    CHECK(allocated(mine, "contact_shadow"));
    CHECK(test::all_finite(mine.hdr));
    // Unfiltered GTAO too (the raw pass writes ao_bent itself).
    auto settings = small_settings();
    settings.ao.filter = false;
    test::render_parity(
        "screen-space-demo-unfiltered",
        [&](rhi::Device& d) {
            mine = render_scene(d, demo, settings);
            return mine.hdr;
        },
        0.0f, test::demo_scene_rule("screen-space-demo-unfiltered"));
    CHECK(test::pass_ran(mine.result, "gtao"));
    CHECK_FALSE(test::pass_ran(mine.result, "gtao_filter"));
    CHECK(allocated(mine, "ao_bent"));
    CHECK_FALSE(allocated(mine, "gtao_raw"));
}

TEST_CASE("GTAO is in [0, 1], dark in the crease under a sphere and 1 on open ground", "[screen-space]") {
    const auto demo = scene::make_demo_scene();
    auto d = test::make_device(test::backend_under_test());
    for (bool filter : {true, false}) {
        INFO("filter " << filter);
        auto settings = small_settings();
        settings.ao.filter = filter;
        settings.debug_mode = renderer::DebugMode::AO;  // HDR = min(material AO (1 here), GTAO)
        const auto r = render_scene(*d, demo, settings);
        REQUIRE(test::pass_ran(r.result, "gtao"));
        dump(filter ? "ao" : "ao_raw", r.hdr);
        float lo = 1e30f, hi = -1e30f;
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW; ++x) {
                lo = std::min(lo, r.hdr.channel(x, y, 0));
                hi = std::max(hi, r.hdr.channel(x, y, 0));
            }
        CHECK(lo >= 0.0f);
        CHECK(hi <= 1.0f);
        // The ground just in front of the sphere's contact point (toward the camera).
        const auto crease = window(r.hdr, pixel_of(r.camera, kFrontSphereBase + glm::vec3(0.0f, 0.0f, 0.3f), kW, kH), 1);
        INFO("crease mean " << crease.mean << " min " << crease.min);
        CHECK(crease.mean < 0.8f);
        const auto open = window(r.hdr, pixel_of(r.camera, kOpenGround, kW, kH), 2);
        INFO("open ground mean " << open.mean << " min " << open.min);
        CHECK(open.min > 0.97f);
        // The top of a sphere sees the whole sky.
        const auto top = window(r.hdr, pixel_of(r.camera, kFrontSphereBase + glm::vec3(0.0f, 1.6f, 0.0f), kW, kH), 0);
        CHECK(top.mean > 0.9f);
    }
    test::require_no_messages(*d, "gtao values");
}

TEST_CASE("contact shadows darken the ground beside an object away from the light and nowhere in the open", "[screen-space]") {
    const auto demo = scene::make_demo_scene();
    auto d = test::make_device(test::backend_under_test());
    auto settings = small_settings();
    settings.debug_mode = renderer::DebugMode::ContactShadows;  // HDR = contact visibility
    const auto r = render_scene(*d, demo, settings);
    REQUIRE(test::pass_ran(r.result, "contact_shadows"));
    dump("contact", r.hdr);
    // Binary visibility on every surface; the rest is the background clear colour.
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const float v = r.hdr.channel(x, y, 0);
            INFO("pixel " << x << ", " << y << ": " << v);
            REQUIRE((v == 0.0f || v == 1.0f || std::abs(v - settings.background.r) < 1e-3f));
        }
    // The light travels along (-0.45, -1, -0.35): the contact shadow of the front sphere falls
    // on the ground to its -x side, next to where it touches the ground.
    const auto beside = window(r.hdr, pixel_of(r.camera, kFrontSphereBase + glm::vec3(-0.55f, 0.0f, 0.1f), kW, kH), 3);
    INFO("beside the sphere: min " << beside.min << " mean " << beside.mean);
    CHECK(beside.min == 0.0f);
    const auto open = window(r.hdr, pixel_of(r.camera, kOpenGround, kW, kH), 3);
    CHECK(open.min == 1.0f);
    // The lit side of the sphere (facing the light) is not shadowed by itself.
    const glm::vec3 L = -glm::normalize(glm::vec3(-0.45f, -1.0f, -0.35f));
    const auto lit = window(r.hdr, pixel_of(r.camera, kFrontSphereBase + glm::vec3(0.0f, 0.8f, 0.0f) + 0.8f * L, kW, kH), 1);
    CHECK(lit.min == 1.0f);
    test::require_no_messages(*d, "contact values");
}

TEST_CASE("screen-space passes are culled, with nothing allocated, when not needed", "[screen-space]") {
    const auto demo = scene::make_demo_scene();
    auto d = test::make_device(test::backend_under_test());
    {
        auto settings = small_settings();
        settings.ao.enabled = false;
        const auto r = render_scene(*d, demo, settings);
        CHECK_FALSE(test::pass_ran(r.result, "gtao"));
        CHECK_FALSE(test::pass_ran(r.result, "gtao_filter"));
        CHECK(test::pass_reason(r.result, "gtao") == "ambient occlusion is off");
        CHECK_FALSE(allocated(r, "ao_bent"));
        CHECK_FALSE(allocated(r, "gtao_raw"));
        CHECK_FALSE(allocated(r, "prepass_normal"));  // nothing else asked for normals
        CHECK(test::pass_ran(r.result, "contact_shadows"));
    }
    {
        auto s = demo;
        for (auto& l : s.directional_lights) l.casts_shadows = false;
        const auto r = render_scene(*d, s, small_settings());
        CHECK_FALSE(test::pass_ran(r.result, "contact_shadows"));
        CHECK(test::pass_reason(r.result, "contact_shadows") == "no light to cast contact shadows");
        CHECK_FALSE(allocated(r, "contact_shadow"));
        CHECK(test::pass_ran(r.result, "gtao"));
    }
    {
        auto settings = small_settings();
        settings.contact.enabled = false;
        const auto r = render_scene(*d, demo, settings);
        CHECK_FALSE(test::pass_ran(r.result, "contact_shadows"));
        CHECK(test::pass_reason(r.result, "contact_shadows") == "contact shadows are off");
        CHECK_FALSE(allocated(r, "contact_shadow"));
    }
    {
        auto settings = small_settings();
        settings.debug_mode = renderer::DebugMode::BaseColor;
        const auto r = render_scene(*d, demo, settings);
        CHECK_FALSE(test::pass_ran(r.result, "gtao"));
        CHECK_FALSE(test::pass_ran(r.result, "contact_shadows"));
        CHECK_FALSE(allocated(r, "ao_bent"));
        CHECK_FALSE(allocated(r, "contact_shadow"));
    }
    for (auto mode : {renderer::DebugMode::AO, renderer::DebugMode::BentNormals, renderer::DebugMode::SpecularOcclusion}) {
        INFO(renderer::to_string(mode));
        auto settings = small_settings();
        settings.debug_mode = mode;
        const auto r = render_scene(*d, demo, settings);
        CHECK(test::pass_ran(r.result, "gtao"));
        CHECK_FALSE(test::pass_ran(r.result, "contact_shadows"));
    }
    test::require_no_messages(*d, "screen-space culling");
}

TEST_CASE("AO, bent-normal, specular-occlusion and contact-shadow debug modes are finite and agree across backends", "[screen-space]") {
    const auto demo = scene::make_demo_scene();
    for (auto mode : {renderer::DebugMode::AO, renderer::DebugMode::BentNormals, renderer::DebugMode::SpecularOcclusion,
                      renderer::DebugMode::ContactShadows}) {
        auto settings = small_settings();
        settings.debug_mode = mode;
        test::Frame mine;
        const std::string name = std::string("screen-space-debug-") + renderer::to_string(mode);
        test::render_parity(
            name,
            [&](rhi::Device& d) {
                mine = render_scene(d, demo, settings);
                return mine.hdr;
            },
            0.0f, test::demo_scene_rule(name));
        INFO(renderer::to_string(mode));
        CHECK(test::all_finite(mine.hdr));
        dump(std::string("debug-") + renderer::to_string(mode), mine.ldr);
    }
}
