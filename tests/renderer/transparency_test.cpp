// Ordered transparency (issue 16): BLEND instances composite back to front from any side, cast
// alpha-tested shadows, and take no screen-space AO or contact shadows. The expected values are
// alpha-over compositing evaluated here in double precision from the materials, and the rules
// of README's "Transparency" (shadow cutoff 0.5), not anything the renderer computes.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "render_scene.h"
#include "truth.h"
#include "hm/scene/geometry.h"

using namespace hm;
using test::Image;
using namespace hm::test::truth;

namespace {

// Only the term under test: no shadows, AO, contact shadows, ambient or sky.
renderer::RenderSettings plain_settings() {
    renderer::RenderSettings s = direct_light_only();
    s.tonemap = renderer::Tonemap::None;
    s.background = glm::vec4(0.1f, 0.2f, 0.3f, 1.0f);
    return s;
}

struct Layer {
    float z;
    glm::vec3 emission;
    float alpha;
};

// Black, rough, double-sided emissive squares facing +Z at the layers' depths. Added in the
// order given, which is also the order of their materials and so of the scene's batches: the
// test passes an order that is wrong from both sides.
scene::Scene layered_scene(const std::array<Layer, 3>& layers) {
    scene::Scene s;
    s.name = "three layers";
    for (const Layer& l : layers) {
        scene::Material m = material(glm::vec3(0.0f), 0.0f, 1.0f);
        m.base_color_factor.a = l.alpha;
        m.alpha_mode = scene::AlphaMode::Blend;
        m.double_sided = true;
        m.emissive = l.emission;
        const glm::mat4 world = glm::rotate(glm::translate(glm::mat4(1.0f), {0.0f, 0.0f, l.z}), glm::radians(90.0f), glm::vec3(1, 0, 0));
        add_instance(s, scene::make_plane({1.0f, 1.0f}), m, world);
    }
    scene::compute_bounds(s);
    return s;
}

// Alpha-over compositing of the layers seen from a camera on the +Z (or -Z) side, far to near,
// over the background: the truth the image must show where all three overlap.
glm::dvec3 composite(std::array<Layer, 3> layers, glm::dvec3 background, bool from_positive_z) {
    std::sort(layers.begin(), layers.end(), [&](const Layer& a, const Layer& b) { return from_positive_z ? a.z < b.z : a.z > b.z; });
    glm::dvec3 c = background;
    for (const Layer& l : layers) c = glm::dvec3(l.emission) * double(l.alpha) + c * (1.0 - double(l.alpha));
    return c;
}

}  // namespace

TEST_CASE("three transparent layers composite back to front from both sides", "[transparency]") {
    // Scene order (and material order): middle, near side (+Z), far side (-Z). Unsorted, neither
    // view would be right.
    const std::array<Layer, 3> layers{
        {{0.0f, {0.0f, 1.0f, 0.0f}, 0.6f}, {0.5f, {1.0f, 0.0f, 0.0f}, 0.5f}, {-0.5f, {0.0f, 0.0f, 1.0f}, 0.4f}}};
    scene::Scene s = layered_scene(layers);
    const renderer::RenderSettings settings = plain_settings();
    const glm::dvec3 background(settings.background);
    constexpr uint32_t kSize = 48;
    for (const bool front : {true, false}) {
        // Off the axis by a fraction of a pixel, so no square's edge runs through pixel centres
        // (where implementations' tie-breaking rules differ).
        s.cameras = {camera_at({0.037f, 0.021f, front ? 3.0f : -3.0f}, {0.0f, 0.0f, 0.0f})};
        const std::string side = front ? "front" : "back";
        const Image hdr = test::render_parity("transparent-layers-" + side,
                                              [&](rhi::Device& d) { return test::render_frame(d, s, settings, kSize, kSize).hdr; });
        const glm::dvec3 expected = composite(layers, background, front);
        const glm::dvec3 reversed = composite(layers, background, !front);
        INFO(side << ": expected " << expected.r << "," << expected.g << "," << expected.b << "; the reverse order gives " << reversed.r
                  << "," << reversed.g << "," << reversed.b);
        // The two orders differ by far more than the tolerance, so the check can fail.
        REQUIRE(glm::length(expected - reversed) > 0.1);
        for (const auto& [x, y] : {std::pair{kSize / 2, kSize / 2}, std::pair{kSize / 2 - 3, kSize / 2 + 2}}) {
            for (int c = 0; c < 3; ++c) {
                INFO("pixel " << x << "," << y << " channel " << c);
                // RGBA16F target: a half-float step at these values is under 1e-3.
                CHECK(hdr.channel(x, y, c) == Approx(expected[c]).margin(0.003));
            }
        }
        // Outside the squares: the background.
        for (int c = 0; c < 3; ++c) CHECK(hdr.channel(0, 0, c) == Approx(background[c]).margin(0.002));
    }
}

TEST_CASE("the path tracer's stochastic transparency averages to the same compositing", "[transparency]") {
    // The reference accepts a BLEND hit with probability alpha: in expectation, alpha-over
    // compositing. No background light (black), so the black layers reflect nothing and only
    // their emission counts. 64 samples over a 6x6 block: a standard error near 0.008.
    const std::array<Layer, 3> layers{
        {{0.0f, {0.0f, 1.0f, 0.0f}, 0.6f}, {0.5f, {1.0f, 0.0f, 0.0f}, 0.5f}, {-0.5f, {0.0f, 0.0f, 1.0f}, 0.4f}}};
    scene::Scene s = layered_scene(layers);
    renderer::RenderSettings settings = plain_settings();
    settings.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    constexpr uint32_t kSize = 32;
    for (const bool front : {true, false}) {
        s.cameras = {camera_at({0.037f, 0.021f, front ? 3.0f : -3.0f}, {0.0f, 0.0f, 0.0f})};
        const Image hdr = test::render_parity(
            std::string("transparent-layers-traced-") + (front ? "front" : "back"),
            [&](rhi::Device& d) {
                renderer::Renderer r(d);
                r.set_scene(s);
                auto out = d.create_texture({.format = rhi::Format::RGBA8_SRGB,
                                             .width = kSize,
                                             .height = kSize,
                                             .usage = rhi::kTextureRenderTarget,
                                             .name = "output"});
                renderer::ReferenceSettings ref;
                ref.samples = 64;
                r.render_reference(test::scene_camera(s, kSize, kSize), settings, ref, *out);
                return test::read_image(d, *r.hdr());
            },
            1e-4f, {0.05f, 0.05f, "Monte Carlo: a float result that differs sends a path another way"},
            test::StoredReference::None);  // Monte Carlo output, checked against the compositing below
        const glm::dvec3 expected = composite(layers, glm::dvec3(0.0), front);
        glm::dvec3 mean(0.0);
        for (uint32_t y = kSize / 2 - 3; y < kSize / 2 + 3; ++y)
            for (uint32_t x = kSize / 2 - 3; x < kSize / 2 + 3; ++x)
                for (int c = 0; c < 3; ++c) mean[c] += hdr.channel(x, y, c) / 36.0;
        std::printf("[transparency] %s, %s: traced %.4f %.4f %.4f, compositing %.4f %.4f %.4f\n", test::backend_under_test().name.c_str(),
                    front ? "front" : "back", mean.r, mean.g, mean.b, expected.r, expected.g, expected.b);
        for (int c = 0; c < 3; ++c) CHECK(mean[c] == Approx(expected[c]).margin(0.03));
    }
}

TEST_CASE("a BLEND caster is alpha-tested at 0.5 in the shadow map", "[transparency]") {
    // A horizontal square at height 1 over a white ground, the sun straight down: its shadow is
    // the square below it, seen obliquely past the square. Alpha 0.7 casts, 0.3 does not.
    const auto make = [](float alpha) {
        scene::Scene s;
        s.name = "blend caster";
        add_instance(s, scene::make_plane({6.0f, 6.0f}), material(glm::vec3(0.8f), 0.0f, 1.0f), glm::mat4(1.0f));
        scene::Material m = material(glm::vec3(0.5f), 0.0f, 1.0f);
        m.base_color_factor.a = alpha;
        m.alpha_mode = scene::AlphaMode::Blend;
        m.double_sided = true;
        // Off round numbers, so no edge runs through pixel or shadow-texel centres.
        add_instance(s, scene::make_plane({0.83f, 0.83f}), m, glm::translate(glm::mat4(1.0f), {0.011f, 1.0f, 0.007f}));
        s.directional_lights.push_back({.direction = {0.0f, -1.0f, 0.0f}, .color = glm::vec3(1.0f), .intensity = 2.0f});
        s.cameras.push_back(camera_at({0.031f, 3.0f, 3.02f}, {0.0f, 0.0f, 0.0f}));
        scene::compute_bounds(s);
        return s;
    };
    renderer::RenderSettings settings = plain_settings();
    settings.shadow.enabled = true;
    settings.shadow.resolution = 512;
    settings.shadow.cascades = 1;
    constexpr uint32_t kSize = 64;
    // The ground at the origin is the image centre; the ray to it passes the square's height at
    // z = 1, outside the square (|z| <= 0.42), so that pixel shows the ground alone.
    const auto centre = [&](const Image& hdr) { return hdr.channel(kSize / 2, kSize / 2, 0); };
    const Image casting = test::render_parity("blend-shadow-casts", [&](rhi::Device& d) {
        const auto f = test::render_frame(d, make(0.7f), settings, kSize, kSize);
        CHECK(test::pass_ran(f.result, "shadow"));
        return f.hdr;
    });
    const Image clear = test::render_parity("blend-shadow-clear",
                                            [&](rhi::Device& d) { return test::render_frame(d, make(0.3f), settings, kSize, kSize).hdr; });
    // The lit white ground: 0.8 / pi x 2 lux in diffuse plus a little rough specular.
    const double lit = 0.8 / M_PI * 2.0;
    std::printf("[transparency] %s: ground at the centre %.4f under alpha 0.7, %.4f under alpha 0.3 (lit diffuse %.4f)\n",
                test::backend_under_test().name.c_str(), centre(casting), centre(clear), lit);
    INFO("ground at the centre: " << centre(casting) << " under alpha 0.7, " << centre(clear) << " under alpha 0.3");
    CHECK(centre(clear) > 0.9 * lit);
    CHECK(centre(casting) < 0.02 * lit);
}

TEST_CASE("a BLEND surface takes no screen-space AO", "[transparency]") {
    // A translucent square in front of an opaque inner corner (two walls and a floor): GTAO
    // darkens the corner's ambient light. The square is not in the depth prepass, so its own
    // ambient term must not change with AO on; the pixel's change with AO is then (1 - alpha)
    // times the change of the corner behind it, measured without the square.
    const auto make = [](bool with_square) {
        scene::Scene s;
        s.name = "blend over corner";
        const scene::Material wall = material(glm::vec3(0.8f), 0.0f, 1.0f);
        add_instance(s, scene::make_plane({2.0f, 2.0f}), wall, glm::mat4(1.0f));
        add_instance(s, scene::make_plane({2.0f, 2.0f}), wall,
                     glm::rotate(glm::translate(glm::mat4(1.0f), {0.0f, 1.0f, -1.0f}), glm::radians(90.0f), glm::vec3(1, 0, 0)));
        add_instance(s, scene::make_plane({2.0f, 2.0f}), wall,
                     glm::rotate(glm::translate(glm::mat4(1.0f), {-1.0f, 1.0f, 0.0f}), glm::radians(-90.0f), glm::vec3(0, 0, 1)));
        if (with_square) {
            scene::Material m = material(glm::vec3(0.9f), 0.0f, 1.0f);
            m.base_color_factor.a = 0.5f;
            m.alpha_mode = scene::AlphaMode::Blend;
            m.double_sided = true;
            add_instance(s, scene::make_plane({3.0f, 3.0f}), m,
                         glm::rotate(glm::translate(glm::mat4(1.0f), {0.0f, 0.5f, 1.2f}), glm::radians(90.0f), glm::vec3(1, 0, 0)));
        }
        s.cameras.push_back(camera_at({0.6f, 0.8f, 3.0f}, {-0.9f, 0.05f, -0.9f}));
        scene::compute_bounds(s);
        return s;
    };
    renderer::RenderSettings off = plain_settings();
    off.ambient = glm::vec3(1.0f);
    renderer::RenderSettings on = off;
    on.ao.enabled = true;
    constexpr uint32_t kSize = 64;
    const auto frame = [&](rhi::Device& d, bool square, const renderer::RenderSettings& s) {
        return test::render_frame(d, make(square), s, kSize, kSize).hdr;
    };
    double corner_change = 0.0, square_change = 0.0;
    test::render_parity("blend-ao",
                        [&](rhi::Device& d) {
                            const Image corner_off = frame(d, false, off), corner_on = frame(d, false, on);
                            const Image square_off = frame(d, true, off), square_on = frame(d, true, on);
                            // Sum over a block around the corner, where GTAO is darkest.
                            corner_change = square_change = 0.0;
                            for (uint32_t y = kSize / 2 - 4; y < kSize / 2 + 4; ++y)
                                for (uint32_t x = kSize / 2 - 4; x < kSize / 2 + 4; ++x) {
                                    corner_change += corner_off.channel(x, y, 1) - corner_on.channel(x, y, 1);
                                    square_change += square_off.channel(x, y, 1) - square_on.channel(x, y, 1);
                                }
                            return square_on;
                        },
                        0.0f, {});
    std::printf("[transparency] %s: AO darkening over the block: corner alone %.4f, through the square %.4f (ratio %.4f, expected 0.5)\n",
                test::backend_under_test().name.c_str(), corner_change, square_change, square_change / corner_change);
    INFO("AO darkening over the block: corner alone " << corner_change << ", through the square " << square_change);
    REQUIRE(corner_change > 1.0);  // GTAO does darken the corner (else the test shows nothing)
    CHECK(square_change == Approx(0.5 * corner_change).epsilon(0.03));
}

namespace {

// One primitive made of two spheres, the near one's triangles first: drawn in index order with
// no depth write, the far sphere's triangles would land over the near one where they overlap on
// screen (the bunny whose far ear shows through its near one, issue 33).
scene::Scene two_spheres_one_mesh(scene::AlphaMode mode) {
    scene::Scene s;
    s.name = "two spheres, one mesh";
    scene::Primitive p = scene::make_uv_sphere(0.5f, 32, 16);
    const scene::Primitive far = scene::make_uv_sphere(0.5f, 32, 16);
    const uint32_t base = uint32_t(p.vertices.size());
    for (scene::Vertex v : far.vertices) {
        v.position += glm::vec3(0.45f, 0.0f, -0.9f);
        p.vertices.push_back(v);
    }
    for (uint32_t i : far.indices) p.indices.push_back(base + i);
    p.bounds_min = glm::min(p.bounds_min, far.bounds_min + glm::vec3(0.45f, 0.0f, -0.9f));
    p.bounds_max = glm::max(p.bounds_max, far.bounds_max + glm::vec3(0.45f, 0.0f, -0.9f));
    scene::Material m = material(glm::vec3(0.8f, 0.5f, 0.3f), 0.0f, 0.5f);
    m.alpha_mode = mode;  // alpha 1 either way
    add_instance(s, p, m, glm::mat4(1.0f));
    s.directional_lights.push_back({glm::normalize(glm::vec3(-0.3f, -1.0f, -0.5f)), glm::vec3(1.0f), 3.0f, false});
    s.cameras.push_back(camera_at({0.2f, 0.3f, 3.0f}, {0.2f, 0.0f, -0.4f}));
    scene::compute_bounds(s);
    return s;
}

}  // namespace

TEST_CASE("an alpha-1 BLEND mesh renders like its opaque twin, and with every face blended its far part shows through", "[transparency]") {
    renderer::RenderSettings settings = plain_settings();
    constexpr uint32_t kSize = 64;
    Image opaque, blended, every_face;
    test::render_parity(
        "blend-self-occlusion",
        [&](rhi::Device& d) {
            opaque = test::render_frame(d, two_spheres_one_mesh(scene::AlphaMode::Opaque), settings, kSize, kSize).ldr;
            const test::Frame f = test::render_frame(d, two_spheres_one_mesh(scene::AlphaMode::Blend), settings, kSize, kSize);
            CHECK(test::pass_ran(f.result, "transparent"));
            blended = f.ldr;
            renderer::RenderSettings over = settings;
            over.transparent_depth = false;
            every_face = test::render_frame(d, two_spheres_one_mesh(scene::AlphaMode::Blend), over, kSize, kSize).ldr;
            return blended;
        },
        0.0f, {}, test::StoredReference::None);
    // The opaque twin is the truth: depth-tested, its near sphere hides the far one.
    const auto same = test::compare(opaque, blended, 5.0f / 255.0f);
    INFO("BLEND against its opaque twin: " << same.summary());
    CHECK(same.fraction() <= 0.001);
    // The test's power: blending every face in index order puts the far sphere over the near one.
    const auto wrong = test::compare(opaque, every_face, 5.0f / 255.0f);
    INFO("every face blended against the opaque twin: " << wrong.summary());
    CHECK(wrong.differing_pixels > 50);
}

namespace {

// A MASK square at height 1 over a white ground under the sun straight down, seen obliquely.
// cut: COLOR_0's alpha ramps from 0 at its -X edge to 1 at its +X edge (cutoff 0.5), so the
// alpha test (texture x factor x COLOR_0, glTF 2.0 "alphaMode") cuts its -X half away, in the
// image and in its shadow. Otherwise the twin: only the +X half, with COLOR_0 white.
scene::Scene colour_cut_square(bool cut) {
    scene::Scene s;
    s.name = cut ? "colour-cut square" : "half square";
    add_instance(s, scene::make_plane({6.0f, 6.0f}), material(glm::vec3(0.8f), 0.0f, 1.0f), glm::mat4(1.0f));
    scene::Material m = material(glm::vec3(0.5f, 0.3f, 0.2f), 0.0f, 1.0f);
    m.alpha_mode = scene::AlphaMode::Mask;
    m.alpha_cutoff = 0.5f;
    m.double_sided = true;
    constexpr float kSide = 0.83f;  // off round numbers: no edge through pixel or texel centres
    scene::Primitive p = scene::make_plane({cut ? kSide : kSide / 2.0f, kSide});
    if (cut) {
        for (scene::Vertex& v : p.vertices) v.color.a = v.position.x > 0.0f ? 1.0f : 0.0f;
    }
    const float x = cut ? 0.011f : 0.011f + kSide / 4.0f;
    add_instance(s, p, m, glm::translate(glm::mat4(1.0f), {x, 1.0f, 0.007f}));
    s.directional_lights.push_back({.direction = {0.0f, -1.0f, 0.0f}, .color = glm::vec3(1.0f), .intensity = 2.0f});
    s.cameras.push_back(camera_at({0.031f, 3.0f, 3.02f}, {0.0f, 0.0f, 0.0f}));
    scene::compute_bounds(s);
    return s;
}

}  // namespace

TEST_CASE("a MASK mesh cut by its COLOR_0 alpha is cut alike in the prepass, the forward pass and its shadow", "[transparency]") {
    // The truth is the twin square that is only the kept half; the cut runs through the square's
    // middle, where the interpolated alpha crosses 0.5. Before the fix the prepass and the
    // shadow's alpha test ignored COLOR_0, so the whole square and its whole shadow showed.
    renderer::RenderSettings settings = plain_settings();
    settings.shadow.enabled = true;
    settings.shadow.resolution = 512;
    settings.shadow.cascades = 1;
    constexpr uint32_t kSize = 64;
    auto device = test::make_device(test::backend_under_test());
    const test::Frame cut = test::render_frame(*device, colour_cut_square(true), settings, kSize, kSize);
    CHECK(test::pass_ran(cut.result, "depth_prepass"));
    CHECK(test::pass_ran(cut.result, "shadow"));
    const Image half = test::render_frame(*device, colour_cut_square(false), settings, kSize, kSize).ldr;
    test::require_no_messages(*device, "colour-cut square");
    const auto same = test::compare(half, cut.ldr, 5.0f / 255.0f);
    INFO("COLOR_0-cut square against its kept half: " << same.summary());
    std::printf("[transparency] %s: COLOR_0-cut square against its kept half: %s\n", test::backend_under_test().name.c_str(),
                same.summary().c_str());
    CHECK(same.fraction() <= 0.01);
    // The test's power: the whole square (the cut ignored) differs from the half by much more.
    const Image whole = test::render_frame(
                            *device,
                            [] {
                                scene::Scene s = colour_cut_square(true);
                                for (scene::Vertex& v : s.meshes.back().primitives.back().vertices) v.color.a = 1.0f;
                                return s;
                            }(),
                            settings, kSize, kSize)
                            .ldr;
    const auto wrong = test::compare(half, whole, 5.0f / 255.0f);
    INFO("the uncut square against its kept half: " << wrong.summary());
    CHECK(wrong.fraction() > 0.05);
}
