// The path-traced reference (issue 15) against analytic answers that do not come from the
// renderer: a white metal sphere in a white furnace returns its background, a lit plane returns
// the glTF BRDF (Appendix B, double precision) per pixel, a sphere under a vertical light shades
// exactly the disk below it, an emissive quad shows its emission. Then its own properties
// (reproducible, equal on Vulkan and GL, allocated only while used), and raster against it.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "harness.h"
#include "render_scene.h"
#include "skip.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/geometry.h"
#include "truth.h"

using namespace hm;
using namespace hm::test::truth;
using test::Image;

namespace {

struct Traced {
    Image hdr;
    renderer::CameraView camera;
    Camera truth;  // the truths' camera, from the scene's camera definition (truth.h)
    renderer::ReferenceNoise noise;
    renderer::FrameResult result;
};

renderer::RenderSettings clean_settings() {
    renderer::RenderSettings s;
    s.ao.enabled = false;
    s.contact.enabled = false;
    s.ambient = glm::vec3(0.0f);
    s.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    s.ibl.lut_size = 64;
    s.ibl.lut_samples = 512;
    return s;
}

Traced trace(rhi::Device& d, const scene::Scene& s, renderer::ReferenceSettings ref, uint32_t w, uint32_t h,
             const renderer::RenderSettings& settings = clean_settings()) {
    renderer::Renderer r(d);
    r.set_scene(s, test::small_bake());
    auto out = d.create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = w, .height = h, .usage = rhi::kTextureRenderTarget, .name = "output"});
    Traced t;
    t.camera = test::scene_camera(s, w, h);
    t.truth = camera_of(s, w, h);
    t.result = r.render_reference(t.camera, settings, ref, *out);
    t.hdr = test::read_image(d, *r.hdr());
    t.noise = r.reference_noise();
    return t;
}

// On the device under test and the parity device (same family: within kFamilyTolerance;
// SwiftShader: under kPathTraceRule); returns the device under test's result. lavapipe and
// llvmpipe differ in the last bits of some unfused products (the tracer is not written in
// parity.glsl's fma chains): measured at most 3.8e-6 on the demo.
constexpr float kFamilyTolerance = 1e-4f;
const test::ImageRule kPathTraceRule{0.05f, 0.05f,
                                     "path tracer on an independent implementation: where a float result differs, a path takes "
                                     "another branch and its Monte Carlo noise differs per pixel"};

Traced trace_checked(const std::string& tag, const scene::Scene& s, const renderer::ReferenceSettings& ref, uint32_t w, uint32_t h,
                     const renderer::RenderSettings& settings = clean_settings()) {
    Traced last;
    const Image under_test = test::render_parity(
        tag,
        [&](rhi::Device& d) {
            last = trace(d, s, ref, w, h, settings);
            return last.hdr;
        },
        kFamilyTolerance, kPathTraceRule, test::StoredReference::None);  // the tracer is a truth, checked against analytic answers
    REQUIRE(under_test.bytes == last.hdr.bytes);
    return last;
}

renderer::ReferenceSettings samples(uint32_t n, renderer::ReferenceView view = renderer::ReferenceView::Full) {
    renderer::ReferenceSettings r;
    r.samples = n;
    r.view = view;
    return r;
}

const char* backend() { return test::backend_under_test().name.c_str(); }

// A 64 x 64 image whose texel (x, y) is texel(x, y) (four bytes), with a sampler of its own.
template <class Texel>
void add_pattern_image(scene::Scene& s, const char* source, scene::ColorSpace space, Texel texel) {
    scene::Image img;
    img.width = img.height = 64;
    img.color_space = space;
    img.source = source;
    img.rgba8.resize(64 * 64 * 4);
    for (uint32_t y = 0; y < 64; ++y)
        for (uint32_t x = 0; x < 64; ++x) texel(x, y, &img.rgba8[(y * 64 + x) * 4]);
    s.images.push_back(img);
    s.samplers.push_back(scene::SamplerInfo{});
}

// An orthographic camera 4 from the origin, looking at it from `degrees` off the +Y axis
// toward +Z, half-extents xmag, ymag.
scene::Camera tilted_ortho(double degrees, float xmag, float ymag) {
    const double theta = glm::radians(degrees);
    scene::Camera cam = camera_at({0.0f, 4.0f * float(std::cos(theta)), 4.0f * float(std::sin(theta))}, {0.0f, 0.0f, 0.0f});
    cam.perspective = false;
    cam.xmag = xmag;
    cam.ymag = ymag;
    cam.zfar = 10.0f;
    return cam;
}

}  // namespace

TEST_CASE("path tracer: a white metal sphere in a uniform environment equals its background within 1 %", "[path-trace]") {
    // Energy-compensated GGX with f0 = 1 reflects everything: every pixel of the sphere is the
    // environment's radiance, whatever the roughness (multiple bounces included).
    // Roughness 1 found a raster defect: the LUT was read at texel centres, so roughness 1 got
    // the albedo of roughness 1 - 0.5 / 64, 2 % too high, and the compensation 2 % too little
    // (this test returned 0.4898). The LUT's texels are now edge to edge (hm_dfg_lut_uv): 0.4996.
    for (float roughness : {0.3f, 0.6f, 1.0f}) {
        scene::Scene s;
        s.name = "furnace sphere";
        add_instance(s, scene::make_uv_sphere(1.0f, 48, 24), material(glm::vec3(1.0f), 1.0f, roughness), glm::mat4(1.0f));
        s.environment = uniform_environment(glm::vec3(0.5f));
        s.cameras.push_back(camera_at({0.0f, 0.0f, 4.0f}, {0.0f, 0.0f, 0.0f}));
        scene::compute_bounds(s);
        constexpr uint32_t kW = 48, kH = 48;
        const Traced t = trace_checked("furnace", s, samples(64), kW, kH);
        double sum = 0.0, worst = 0.0;
        uint64_t n = 0;
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW; ++x) {
                const Ray r = pixel_ray(t.truth, x, y, kW, kH);
                const double b = glm::dot(-r.o, r.d), miss = glm::length(r.o + b * r.d);      // distance of the ray from the centre
                if (miss > 1.05) CHECK(t.hdr.channel(x, y, 1) == Approx(0.5).epsilon(1e-4));  // background
                if (miss > 0.9) continue;
                const double v = t.hdr.channel(x, y, 1);
                sum += v;
                worst = std::max(worst, std::fabs(v / 0.5 - 1.0));
                ++n;
            }
        const double mean = sum / double(n);
        std::printf("[furnace] %s roughness %.1f: %llu sphere pixels, mean %.5f (background 0.5), worst pixel %.3f, std error %.2f %%\n",
                    backend(), roughness, (unsigned long long)n, mean, worst, 100.0 * t.noise.relative_std_error);
        CHECK(n > 900);
        CHECK(mean == Approx(0.5).epsilon(0.01));
        CHECK(worst < 0.4);  // 64 samples: a pixel's standard error is 2 % (roughness 0.3) to 5 % (1.0)
        CHECK(t.noise.rejected == 0);
    }
}

TEST_CASE("path tracer: an unshadowed plane under a directional light equals the glTF BRDF per pixel within 1 %", "[path-trace]") {
    scene::Scene s;
    s.name = "lit plane";
    const glm::vec3 base(0.8f, 0.5f, 0.3f);
    add_instance(s, scene::make_plane({40.0f, 40.0f}, 8), material(base, 0.0f, 0.6f), glm::mat4(1.0f));
    const glm::vec3 dir = glm::normalize(glm::vec3(0.4f, -1.0f, 0.3f));
    s.directional_lights.push_back({dir, glm::vec3(1.0f), 3.0f, true});
    s.cameras.push_back(camera_at({0.0f, 6.0f, 6.0f}, {0.0f, 0.0f, 0.0f}));
    scene::compute_bounds(s);
    auto settings = clean_settings();
    settings.multiscatter = false;  // the specification's single-scattering BRDF
    constexpr uint32_t kW = 96, kH = 64;
    const Traced t = trace_checked("lit-plane", s, samples(16), kW, kH, settings);
    const glm::dvec3 L = -glm::dvec3(dir);
    uint64_t checked = 0, off = 0;
    double worst = 0.0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(t.truth, x, y, kW, kH);
            if (r.d.y >= -1e-3) continue;
            const double dist = -r.o.y / r.d.y;
            const glm::dvec3 p = r.o + dist * r.d;
            if (std::abs(p.x) > 18.0 || std::abs(p.z) > 18.0 || dist > 60.0) continue;
            const glm::dvec3 expected = gltf_radiance(glm::dvec3(base), 0.0, 0.6, {0, 1, 0}, -r.d, L, 3.0);
            for (uint32_t c = 0; c < 3; ++c) {
                const double rel = std::fabs(t.hdr.channel(x, y, c) - expected[c]) / expected[c];
                worst = std::max(worst, rel);
                if (rel > 0.01) ++off;
            }
            ++checked;
        }
    std::printf("[lit plane] %s: %llu pixels, %llu channels off by > 1 %% of the glTF BRDF (worst %.4f)\n", backend(),
                (unsigned long long)checked, (unsigned long long)off, worst);
    CHECK(checked > kW * kH / 3);
    CHECK(off == 0);
}

TEST_CASE("path tracer: a plane under a point light equals I cos(theta) / d^2 in its range window times the glTF BRDF", "[path-trace]") {
    scene::Scene s;
    s.name = "point-lit plane";
    const glm::vec3 base(0.8f, 0.5f, 0.3f);
    add_instance(s, scene::make_plane({12.0f, 12.0f}, 8), material(base, 0.0f, 0.6f), glm::mat4(1.0f));
    scene::PunctualLight light;
    light.position = glm::vec3(0.3f, 1.5f, -0.2f);
    light.intensity = 8.0f;
    light.range = 3.5f;
    s.punctual_lights.push_back(light);
    // Straight down: every pixel covers the same small patch, so the box filter's jitter noise
    // stays under the tolerance everywhere.
    s.cameras.push_back(camera_at({0.0f, 8.0f, 0.01f}, {0.0f, 0.0f, 0.0f}, 0.9f));
    scene::compute_bounds(s);
    auto settings = clean_settings();
    settings.multiscatter = false;  // the specification's single-scattering BRDF
    constexpr uint32_t kW = 80, kH = 80;
    const Traced t = trace_checked("point-plane", s, samples(32), kW, kH, settings);
    const double peak = 8.0 / (1.5 * 1.5) * 0.8 / kPi;
    // The tracer box-filters each pixel: the truth is the mean over 4 x 4 points of the pixel.
    const auto plane_point = [&](double px, double py) {
        const Ray r = image_ray(t.truth, px, py, kW, kH);
        const glm::dvec3 o = r.o, dir = r.d;
        return std::pair(o + (-o.y / dir.y) * dir, dir);
    };
    uint64_t checked = 0, off = 0, outside = 0, outside_lit = 0;
    double worst = 0.0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            glm::dvec3 expected(0.0);
            bool on_plane = true, any_lit = false;
            for (int sy = 0; sy < 4; ++sy)
                for (int sx = 0; sx < 4; ++sx) {
                    const auto [p, dir] = plane_point(x + (sx + 0.5) / 4.0, y + (sy + 0.5) / 4.0);
                    if (std::abs(p.x) > 5.9 || std::abs(p.z) > 5.9) on_plane = false;
                    const glm::dvec3 to_light = glm::dvec3(light.position) - p;
                    const double d = glm::length(to_light), q = d / light.range;
                    const double window = std::clamp(1.0 - q * q * q * q, 0.0, 1.0);
                    expected +=
                        gltf_radiance(glm::dvec3(base), 0.0, 0.6, {0, 1, 0}, -dir, to_light / d, light.intensity * window / (d * d)) / 16.0;
                }
            for (int c = 0; c < 4; ++c)  // dark only if every point of the pixel, corners too, is past the range
                any_lit = any_lit || glm::length(glm::dvec3(light.position) - plane_point(x + (c & 1), y + (c >> 1)).first) < light.range;
            any_lit = any_lit || expected.x > 0.0;
            if (!on_plane) continue;
            if (!any_lit) {  // KHR_lights_punctual: no light past the range
                ++outside;
                for (uint32_t c = 0; c < 3; ++c) outside_lit += t.hdr.channel(x, y, c) != 0.0f ? 1 : 0;
                continue;
            }
            for (uint32_t c = 0; c < 3; ++c) {  // 32 samples of the pixel's box: 1 % + 0.5 % of the peak
                const double err = std::fabs(t.hdr.channel(x, y, c) - expected[c]);
                worst = std::max(worst, err / peak);
                if (err > 0.01 * expected[c] + 0.005 * peak) ++off;
            }
            ++checked;
        }
    std::printf("[point-lit plane] %s: %llu pixels, %llu channels off (worst %.4f of the peak); %llu past the range\n", backend(),
                (unsigned long long)checked, (unsigned long long)off, worst, (unsigned long long)outside);
    CHECK(checked > kW * kH / 4);
    CHECK(outside > kW * kH / 8);
    CHECK(off == 0);
    CHECK(outside_lit == 0);
}

TEST_CASE("path tracer: a sphere under a vertical light shadows exactly the disk below it", "[path-trace]") {
    scene::Scene s;
    s.name = "shadow footprint";
    const double radius = 0.5, height = 1.0;
    add_instance(s, scene::make_plane({6.0f, 6.0f}), material(glm::vec3(0.5f), 0.0f, 1.0f), glm::mat4(1.0f));
    add_instance(s, scene::make_uv_sphere(float(radius), 64, 32), material(glm::vec3(0.5f), 0.0f, 1.0f),
                 glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, float(height), 0.0f)));
    s.directional_lights.push_back({glm::vec3(0.0f, -1.0f, 0.0f), glm::vec3(1.0f), 3.0f, true});
    s.cameras.push_back(camera_at({0.0f, 5.0f, 2.5f}, {0.0f, 0.0f, 0.0f}));
    scene::compute_bounds(s);
    constexpr uint32_t kW = 96, kH = 96;
    const Traced t = trace_checked("shadow-footprint", s, samples(4, renderer::ReferenceView::ShadowVisibility), kW, kH);
    const double pixel_angle = 2.0 * std::tan(0.3) / kH;
    uint64_t checked = 0, wrong = 0, in_shadow = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(t.truth, x, y, kW, kH);
            if (hit_sphere(r, {0.0, height, 0.0}, radius * 1.02) > 0.0 || r.d.y >= -1e-3) continue;
            const double dist = -r.o.y / r.d.y;
            const glm::dvec3 p = r.o + dist * r.d;
            if (std::abs(p.x) > 2.9 || std::abs(p.z) > 2.9) continue;
            // The tessellated sphere's silhouette is within 0.2 % of the radius; a pixel covers
            // `footprint` of the plane: skip the rim.
            const double footprint = 2.0 * dist * pixel_angle / std::fabs(r.d.y);
            const double d = std::hypot(p.x, p.z);
            if (std::fabs(d - radius) < footprint + 0.01) continue;
            const float expected = d < radius ? 0.0f : 1.0f;
            ++checked;
            in_shadow += d < radius;
            if (std::fabs(t.hdr.channel(x, y, 0) - expected) > 1e-4) ++wrong;
        }
    std::printf("[shadow footprint] %s: %llu plane pixels (%llu in the disk), %llu wrong\n", backend(), (unsigned long long)checked,
                (unsigned long long)in_shadow, (unsigned long long)wrong);
    CHECK(in_shadow > 100);
    CHECK(checked > 4000);
    CHECK(wrong == 0);

    // Through pixel centres (PixelFilter::Centre, what the raster samples; issue 35) the rim's
    // pixels are exact too: each is the disk test at its centre ray, up to the tessellation
    // (0.2 % of the radius). Box-filtered, some rim pixels are partly shadowed.
    auto centre = samples(4, renderer::ReferenceView::ShadowVisibility);
    centre.pixel = renderer::PixelFilter::Centre;
    const Traced c = trace_checked("shadow-footprint-centre", s, centre, kW, kH);
    uint64_t rim = 0, rim_wrong = 0, box_partial = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(t.truth, x, y, kW, kH);
            if (hit_sphere(r, {0.0, height, 0.0}, radius * 1.02) > 0.0 || r.d.y >= -1e-3) continue;
            const glm::dvec3 p = r.o + (-r.o.y / r.d.y) * r.d;
            const double dist = -r.o.y / r.d.y, d = std::hypot(p.x, p.z);
            const double footprint = 2.0 * dist * pixel_angle / std::fabs(r.d.y);
            if (std::abs(p.x) > 2.9 || std::abs(p.z) > 2.9 || std::fabs(d - radius) >= footprint + 0.01 || std::fabs(d - radius) < 0.005)
                continue;
            ++rim;
            rim_wrong += std::fabs(c.hdr.channel(x, y, 0) - (d < radius ? 0.0f : 1.0f)) > 1e-4;
            box_partial += t.hdr.channel(x, y, 0) > 0.01f && t.hdr.channel(x, y, 0) < 0.99f;
        }
    std::printf("[shadow footprint] %s: through pixel centres %llu rim pixels, %llu wrong; box-filtered %llu of them partly shadowed\n",
                backend(), (unsigned long long)rim, (unsigned long long)rim_wrong, (unsigned long long)box_partial);
    CHECK(rim > 50);
    CHECK(rim_wrong == 0);
    CHECK(box_partial > 10);
}

TEST_CASE("path tracer: an emissive quad seen directly shows its emission exactly", "[path-trace]") {
    scene::Scene s;
    s.name = "emissive quad";
    scene::Material m = material(glm::vec3(0.0f), 0.0f, 1.0f);
    m.emissive = glm::vec3(2.0f, 1.0f, 0.25f);
    add_instance(s, scene::make_plane({2.0f, 2.0f}), m, glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(1, 0, 0)));
    s.cameras.push_back(camera_at({0.0f, 0.0f, 4.0f}, {0.0f, 0.0f, 0.0f}));
    scene::compute_bounds(s);
    constexpr uint32_t kW = 48, kH = 48;
    const Traced t = trace_checked("emissive-quad", s, samples(4), kW, kH);
    uint64_t quad = 0, wrong = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(t.truth, x, y, kW, kH);
            const glm::dvec3 p = r.o + (-r.o.z / r.d.z) * r.d;
            const double edge = std::max(std::fabs(p.x), std::fabs(p.y));
            if (std::fabs(edge - 1.0) < 0.06) continue;  // pixels the quad's edge crosses
            const glm::vec3 expected = edge < 1.0 ? m.emissive : glm::vec3(0.0f);
            quad += edge < 1.0;
            for (uint32_t c = 0; c < 3; ++c)
                if (std::fabs(t.hdr.channel(x, y, c) - expected[c]) > 1e-5f * std::max(1.0f, expected[c])) ++wrong;
        }
    std::printf("[emissive quad] %s: %llu quad pixels, %llu channels wrong\n", backend(), (unsigned long long)quad,
                (unsigned long long)wrong);
    CHECK(quad > 300);
    CHECK(wrong == 0);
}

// A truth pixel is its area, its textures filtered by supersampling (issue 35): seen at 75 degrees
// from its normal, a plane's emissive stripes along u (8 of 64 texels each, 4 pixels wide, their
// edges on pixel edges: orthographic, one pixel 2 texels in u and 7.7 in v) are exactly 1 or 0
// in every pixel's footprint, through the pixel centres as with the box filter. Within 0.15: 16
// samples, and bilinear taps at level 0 blur an edge by half a texel. Measured on lavapipe: 0 of
// 240 pixels past it (the worst 0.121); at 32 samples with the ray cone of the pixel's width of
// before (isotropic, by the footprint's long axis: level 2.9, a stripe 1-2 texels there) 112,
// the worst 0.37 off.
TEST_CASE("path tracer: textures at the camera hit are the pixel footprint's average, not a ray cone's mip", "[path-trace]") {
    scene::Scene s;
    s.name = "grazing stripes";
    add_pattern_image(s, "stripes", scene::ColorSpace::Srgb, [](uint32_t x, uint32_t, uint8_t* t) {
        for (uint32_t c = 0; c < 4; ++c) t[c] = c == 3 || (x / 8) % 2 == 0 ? 255 : 0;
    });
    scene::Material m = material(glm::vec3(0.0f), 0.0f, 1.0f);
    m.emissive = glm::vec3(1.0f);
    m.emissive_tex = scene::TextureRef{.image = 0, .sampler = 0};
    add_instance(s, scene::make_plane({2.0f, 2.0f}), m, glm::mat4(1.0f));
    s.cameras.push_back(tilted_ortho(75.0, 1.0f, 0.5f));
    scene::compute_bounds(s);
    constexpr uint32_t kW = 32, kH = 16;
    for (renderer::PixelFilter filter : {renderer::PixelFilter::Centre, renderer::PixelFilter::Box}) {
        auto ref = samples(16);
        ref.max_bounces = 0;
        ref.pixel = filter;
        auto d = test::make_device(test::backend_under_test());
        const Traced t = trace(*d, s, ref, kW, kH);
        uint64_t inside = 0, wrong = 0;
        double worst = 0.0;
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW; ++x) {
                bool covered = true;  // the pixel's four corners on the plane
                for (int k = 0; k < 4; ++k) {
                    const Ray r = image_ray(t.truth, x + (k & 1), y + (k >> 1), kW, kH);
                    const glm::dvec3 p = r.o + (-r.o.y / r.d.y) * r.d;
                    covered = covered && std::fabs(p.z) < 0.999;
                }
                if (!covered || x == 0 || x == kW - 1) continue;  // the outer columns: bilinear taps wrap to the far edge
                ++inside;
                const double expected = (x / 4) % 2 == 0 ? 1.0 : 0.0;
                const double e = std::fabs(t.hdr.channel(x, y, 1) - expected);
                worst = std::max(worst, e);
                wrong += e > 0.15;
            }
        std::printf("[stripes] %s %s: %llu pixels on the plane, %llu more than 0.15 from their footprint's average, worst %.3f\n",
                    backend(), filter == renderer::PixelFilter::Centre ? "centre" : "box", (unsigned long long)inside,
                    (unsigned long long)wrong, worst);
        CHECK(inside >= 5 * (kW - 2));
        CHECK(wrong == 0);
    }
}

// An environment that only lights (scene::Environment::visible = false, the built-in neutral
// environment's way): camera rays that leave the scene see the background colour, and the
// sphere still reflects the environment (the furnace above: the background's radiance).
TEST_CASE("path tracer: an environment that is not seen lights the sphere, and the camera sees the background", "[path-trace]") {
    scene::Scene s;
    s.name = "hidden furnace";
    add_instance(s, scene::make_uv_sphere(1.0f, 48, 24), material(glm::vec3(1.0f), 1.0f, 0.6f), glm::mat4(1.0f));
    s.environment = uniform_environment(glm::vec3(0.5f));
    s.environment->visible = false;
    s.cameras.push_back(camera_at({0.0f, 0.0f, 4.0f}, {0.0f, 0.0f, 0.0f}));
    scene::compute_bounds(s);
    auto settings = clean_settings();
    settings.background = glm::vec4(0.25f, 0.125f, 0.0625f, 1.0f);
    constexpr uint32_t kW = 32, kH = 32;
    const Traced t = trace_checked("hidden furnace", s, samples(32), kW, kH, settings);
    uint64_t background = 0, sphere = 0;
    double sum = 0.0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(t.truth, x, y, kW, kH);
            const double b = glm::dot(-r.o, r.d), miss = glm::length(r.o + b * r.d);
            if (miss > 1.05) {
                ++background;
                for (uint32_t c = 0; c < 3; ++c) CHECK(t.hdr.channel(x, y, c) == settings.background[c]);
            } else if (miss < 0.9) {
                ++sphere;
                sum += t.hdr.channel(x, y, 1);
            }
        }
    CHECK(background > 100);
    REQUIRE(sphere > 200);
    CHECK(sum / double(sphere) == Approx(0.5).epsilon(0.02));
}

TEST_CASE("path tracer: a scene with no geometry shows its background everywhere", "[path-trace]") {
    scene::Scene s;
    s.name = "empty";
    s.cameras.push_back(camera_at({0.0f, 0.0f, 4.0f}, {0.0f, 0.0f, 0.0f}));
    scene::compute_bounds(s);
    auto settings = clean_settings();
    settings.background = glm::vec4(0.25f, 0.5f, 0.75f, 1.0f);
    const Traced t = trace_checked("empty", s, samples(2), 16, 16, settings);
    uint64_t wrong = 0;
    for (uint32_t y = 0; y < 16; ++y)
        for (uint32_t x = 0; x < 16; ++x)
            for (uint32_t c = 0; c < 3; ++c) wrong += t.hdr.channel(x, y, c) != settings.background[c];
    CHECK(wrong == 0);
    CHECK(t.noise.rejected == 0);
}

TEST_CASE("path tracer: the sample sequence is reproducible (seed, batching) and Vulkan equals GL", "[path-trace]") {
    const auto s = scene::make_demo_scene();
    constexpr uint32_t kW = 64, kH = 36;
    auto d = test::make_device(test::backend_under_test());
    renderer::Renderer r(*d);
    r.set_scene(s);
    auto out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "output"});
    const auto cam = renderer::from_scene_camera(s.cameras.at(0), float(kW) / kH, s.bounds_min, s.bounds_max);
    const renderer::RenderSettings settings;
    auto run = [&](std::vector<uint32_t> batches, uint32_t seed) {
        r.release_reference();
        for (uint32_t b : batches) {
            renderer::ReferenceSettings ref = samples(b);
            ref.seed = seed;
            r.render_reference(cam, settings, ref, *out);
        }
        CHECK(r.reference_samples() == 4u);
        return test::read_image(*d, *r.hdr());
    };
    const Image a = run({4}, 0), b = run({4}, 0), c = run({1, 3}, 0), e = run({4}, 7);
    CHECK(a.bytes == b.bytes);
    CHECK(a.bytes == c.bytes);
    CHECK(a.bytes != e.bytes);
    test::require_no_messages(*d, "reproducible");
    // The demo on the parity device too.
    trace_checked("demo", s, samples(4), kW, kH, settings);
}

TEST_CASE("path tracer: its BVH and accumulation exist only while the reference is the view", "[path-trace]") {
    const auto s = scene::make_demo_scene();
    auto d = test::make_device(test::backend_under_test());
    renderer::Renderer r(*d);
    r.set_scene(s);
    auto out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = 32, .height = 18, .usage = rhi::kTextureRenderTarget, .name = "output"});
    const auto cam = renderer::from_scene_camera(s.cameras.at(0), 32.0f / 18.0f, s.bounds_min, s.bounds_max);
    const auto raster = r.render(cam, {}, *out);
    const auto cut = std::find_if(raster.passes.begin(), raster.passes.end(), [](const auto& p) { return p.name == "path_trace"; });
    REQUIRE(cut != raster.passes.end());
    CHECK(!cut->ran);
    CHECK(!r.reference_allocated());
    CHECK(r.reference_info().triangles == 0);
    const uint64_t raster_bytes = d->allocated_bytes();

    const auto ref = r.render_reference(cam, {}, samples(1), *out);
    CHECK(r.reference_allocated());
    CHECK(r.reference_info().triangles == r.gpu_scene()->triangle_count());
    CHECK(r.reference_info().bvh_nodes > 0);
    CHECK(r.reference_info().gpu_bytes > 0);
    CHECK(d->allocated_bytes() >= r.reference_info().gpu_bytes);
    for (const auto& p : ref.passes) CHECK((p.name == "path_trace" || p.name == "tonemap"));

    CHECK(r.reference_info().skipped_points_lines == 0);
    CHECK(r.reference_info().note.empty());

    r.render(cam, {}, *out);
    CHECK(!r.reference_allocated());
    CHECK(r.reference_info().triangles == 0);
    CHECK(d->allocated_bytes() <= raster_bytes);

    // Points and lines (here one of each, with the demo's instances) are no surface a path can
    // hit: the reference leaves them out, says how many in its note, and traces the triangles.
    scene::Scene with = s;
    for (scene::Topology t : {scene::Topology::Lines, scene::Topology::Points}) {
        scene::Primitive p;
        p.topology = t;
        p.unlit = true;
        p.vertices.resize(2);
        p.vertices[1].position = {1.0f, 1.0f, 0.0f};
        p.indices = {0, 1};
        scene::compute_primitive_bounds(p);
        add_instance(with, p, material(glm::vec3(1.0f), 0.0f, 1.0f), glm::mat4(1.0f));
    }
    scene::compute_bounds(with);
    r.set_scene(with);
    r.render_reference(cam, {}, samples(1), *out);
    CHECK(r.reference_info().triangles == r.gpu_scene()->triangle_count());
    CHECK(r.gpu_scene()->triangle_count() > 0);
    CHECK(r.reference_info().skipped_points_lines == 2);
    CHECK_THAT(r.reference_info().note, Catch::Matchers::Contains("leaves out 2 point and line primitives") &&
                                            Catch::Matchers::Contains("the raster view draws them"));
    test::require_no_messages(*d, "reference lifetime");
}

namespace {

// Two rows of three spheres on a plane as the demo's grid (radius 0.8, 0.6 apart: less than the
// AO radius, 0.75), seen from 25 degrees above, a sphere about 15 pixels across at 64x48.
scene::Scene sphere_rows() {
    scene::Scene s;
    s.name = "sphere rows";
    add_instance(s, scene::make_plane({10.0f, 10.0f}, 8), material(glm::vec3(0.6f), 0.0f, 0.8f), glm::mat4(1.0f));
    for (int row = 0; row < 2; ++row)
        for (int col = -1; col <= 1; ++col)
            add_instance(s, scene::make_uv_sphere(0.8f, 48, 24), material(glm::vec3(0.8f, 0.3f, 0.2f), 0.0f, 0.5f),
                         glm::translate(glm::mat4(1.0f), glm::vec3(2.2f * float(col), 0.8f, -2.2f * float(row))));
    s.environment = uniform_environment(glm::vec3(0.3f));
    s.cameras.push_back(camera_at({0.0f, 3.8f, 7.0f}, {0.0f, 0.5f, -1.1f}, 0.6f));
    scene::compute_bounds(s);
    return s;
}

// The reference preset with the small BRDF table the raster-against-truth cases use.
renderer::RenderSettings reference_preset() {
    renderer::RenderSettings settings;
    renderer::apply_quality(settings, renderer::Quality::Reference);
    settings.ibl.lut_size = 64;
    settings.ibl.lut_samples = 512;
    return settings;
}

// The traced AO the GTAO cases measure against: 128 samples of `settings`' AO radius, through
// the pixel centres (GTAO's own points).
renderer::ReferenceSettings ao_truth(const renderer::RenderSettings& settings) {
    auto ref = samples(128, renderer::ReferenceView::AmbientOcclusion);
    ref.ao_radius = settings.ao.radius;
    ref.pixel = renderer::PixelFilter::Centre;
    return ref;
}

// A sphere resting on a plane under a directional light and a uniform sky: shadows, contact
// and ambient occlusion all matter. Returns raster (HDR) and path-traced truth of `view`.
scene::Scene sphere_on_plane() {
    scene::Scene s;
    s.name = "sphere on plane";
    add_instance(s, scene::make_plane({8.0f, 8.0f}, 8), material(glm::vec3(0.6f), 0.0f, 0.8f), glm::mat4(1.0f));
    add_instance(s, scene::make_uv_sphere(0.5f, 64, 32), material(glm::vec3(0.8f, 0.3f, 0.2f), 0.0f, 0.5f),
                 glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.5f, 0.0f)));
    s.directional_lights.push_back({glm::normalize(glm::vec3(0.5f, -1.0f, 0.3f)), glm::vec3(1.0f), 3.0f, true});
    s.environment = uniform_environment(glm::vec3(0.3f));
    s.cameras.push_back(camera_at({0.0f, 2.5f, 3.0f}, {0.0f, 0.3f, 0.0f}, 0.7f));
    scene::compute_bounds(s);
    return s;
}

Image raster(rhi::Device& d, const scene::Scene& s, const renderer::RenderSettings& settings, uint32_t w, uint32_t h) {
    return test::render_frame(d, s, settings, w, h, test::small_bake()).hdr;
}

// Relative L1 error of the luminance over the pixels: sum |raster - truth| / sum truth.
double relative_error(const Image& a, const Image& truth) {
    double num = 0.0, den = 0.0;
    for (uint32_t y = 0; y < truth.height; ++y)
        for (uint32_t x = 0; x < truth.width; ++x) {
            double la = 0.0, lt = 0.0;
            for (uint32_t c = 0; c < 3; ++c) {
                const double w = c == 0 ? 0.2126 : c == 1 ? 0.7152 : 0.0722;
                la += w * a.channel(x, y, c);
                lt += w * truth.channel(x, y, c);
            }
            num += std::fabs(la - lt);
            den += lt;
        }
    return num / den;
}

double mean_luminance(const Image& a) {
    double sum = 0.0;
    for (uint32_t y = 0; y < a.height; ++y)
        for (uint32_t x = 0; x < a.width; ++x)
            sum += 0.2126 * a.channel(x, y, 0) + 0.7152 * a.channel(x, y, 1) + 0.0722 * a.channel(x, y, 2);
    return sum / double(a.width * a.height);
}

// Fraction of pixels whose visibility (0..1) differs from the truth's by more than 0.5.
double misclassified(const Image& a, const Image& truth) {
    uint64_t n = 0;
    for (uint32_t y = 0; y < truth.height; ++y)
        for (uint32_t x = 0; x < truth.width; ++x) n += std::fabs(a.channel(x, y, 0) - truth.channel(x, y, 0)) > 0.5f;
    return double(n) / double(truth.width * truth.height);
}

// Named bounds of the raster against the converged truth on sphere_on_plane (64x48), measured
// 2026-12-18 on lavapipe, llvmpipe and SwiftShader (which agree): the reference preset's whole
// image is 0.022 from the truth (relative L1 of luminance; 0.030 against a truth without
// interreflection, which the raster does not have), and 0.055 with shadows off: bound 0.035.
// (Until 2026-12-18 Mesa's loop limiter cut the truth's 256-sample dispatch on the sphere's
// tiles, the truth was 14 % too dark and these figures read 0.160 and 0.201.)
// Its shadow-light visibility misclassifies 0.85 % of the pixels (silhouette and shadow edges),
// 4.3 % with shadows off: bound 3 %. Turning the effect off must break each bound.
constexpr double kImageBound = 0.035;
constexpr double kShadowBound = 0.03;
// The image light alone (split-sum + SH against the environment through the BRDF once, no
// visibility) under the uniform sky: 0.038, mostly the truth's own noise at 64 samples: bound 0.06.
constexpr double kImageLightBound = 0.06;

// GTAO against the traced ambient occlusion (cosine-weighted visibility within the AO radius,
// through pixel centres) on sphere_on_plane at 64x48, 128 samples, RMSE over the pixels with
// geometry. Measured on lavapipe 2026-12-23: 0.028; before issue 35 (occluders faded over the
// outer 61.5 % of the radius, where the truth counts them fully) 0.059; AO off 0.114: bound 0.04.
constexpr double kAoBound = 0.04;
// The same between the spheres of sphere_rows (the demo grid's proportions): measured 2026-12-24
// on lavapipe: 0.0434 with GTAO's thickness heuristic (gtao_pass.cpp kThickness; the single
// sphere above 0.0264), 0.0733 without (the single sphere 0.0278): bound 0.055.
constexpr double kAoRowsBound = 0.055;

// The shadow light's visibility (shadow maps + PCF + contact shadows, debug mode
// shadow-visibility) against one shadow ray per pixel centre on sphere_on_plane at 64x48, RMSE over
// the pixels with geometry. Measured 2026-12-24 on lavapipe and llvmpipe (EGL): 0.0240 with the
// shadow lookup on the face's own normal where the interpolated one already faces away from the
// light (the band along the sphere's terminator whose faces still face it: the tracer lights
// them, the old lookup pushed them along the interpolated normal into the sphere's own shadow,
// and the view showed 0 there); 0.0447 before it, with the receiver-plane PCF (taps against the
// receiver's plane, a kernel within the pixel's footprint, the face's own normal for "faces
// away"); 0.0520 before that (0.0521 on SwiftShader); 0.0936 before issue 35's receiver-slope bias
// in the contact shadows (the sphere's steep rim shadowed itself one pixel over); contact shadows
// alone 0.203: bound 0.032.
constexpr double kVisibilityBound = 0.032;

double rmse_over_geometry(const Image& raster_img, const Image& truth) {
    double se = 0.0;
    uint64_t n = 0;
    for (uint32_t y = 0; y < truth.height; ++y)
        for (uint32_t x = 0; x < truth.width; ++x) {
            if (raster_img.channel(x, y, 0) < -0.5f) continue;  // the sky (marked by the background)
            const double e = raster_img.channel(x, y, 0) - truth.channel(x, y, 0);
            se += e * e;
            ++n;
        }
    return std::sqrt(se / double(std::max<uint64_t>(n, 1)));
}

}  // namespace

// A normal map of 16-texel checker cells tilted 45 degrees apart (+-45 about the plane's z axis),
// seen from far enough that every pixel covers 4 x 4 cells (mip 6), under a light straight above:
// each cell's N.L is cos 45 (the bilinear seams between cells a little more), so the truth's
// Lambertian light (level 0 at the pixel's footprint) is about cos 45 of a flat surface's; the
// mip's mean normal points straight up and is cos 45 long. The
// raster shaded the normalised mean, 1 / cos 45 = 41 % too bright (issue 35: the demo torus's
// bias); it now weights its diffuse terms by the filtered normal's length. Roughness 1: GGX's D is
// 1 / pi at every half-vector, so the specular lobe (F0 0.04) differs only by its small
// visibility term. Measured 2026-12-24 on lavapipe, llvmpipe (EGL) and SwiftShader: +0.363 before,
// -0.026 after (the seams): bound 0.05.
TEST_CASE("raster against the path tracer: a far normal-mapped plane's diffuse light is its bumps' mean cosine", "[path-trace]") {
    scene::Scene s;
    s.name = "tilted normal checker";
    const uint8_t lo = uint8_t(std::lround(255.0 * (0.5 - 0.5 * std::sqrt(0.5)))),
                  hi = uint8_t(std::lround(255.0 * (0.5 + 0.5 * std::sqrt(0.5))));
    add_pattern_image(s, "normal checker", scene::ColorSpace::Linear, [&](uint32_t x, uint32_t y, uint8_t* t) {
        t[0] = (x / 16 + y / 16) % 2 == 0 ? hi : lo;  // tangent-space x: +-sin 45
        t[1] = 128;
        t[2] = hi;  // z: cos 45
        t[3] = 255;
    });
    scene::Material m = material(glm::vec3(0.8f), 0.0f, 1.0f);
    m.normal = scene::TextureRef{.image = 0, .sampler = 0};
    add_instance(s, scene::make_plane({2.0f, 2.0f}, 1, 32.0f), m, glm::mat4(1.0f));
    s.directional_lights.push_back({glm::vec3(0.0f, -1.0f, 0.0f), glm::vec3(1.0f), 3.0f, false});
    s.cameras.push_back(tilted_ortho(30.0, 0.8f, 0.6f));
    scene::compute_bounds(s);
    constexpr uint32_t kW = 32, kH = 24;
    auto ref = samples(16);
    ref.max_bounces = 0;
    auto d = test::make_device(test::backend_under_test());
    const Traced t = trace(*d, s, ref, kW, kH);
    const Image r = test::render_frame(*d, s, clean_settings(), kW, kH, test::small_bake()).hdr;
    const double truth = mean_luminance(t.hdr), raster_mean = mean_luminance(r);
    const double e = (raster_mean - truth) / truth;
    std::printf("[normal checker] %s: mean luminance raster %.4f, truth %.4f (noise %.2g): %+.3f\n", backend(), raster_mean, truth,
                t.noise.relative_std_error, e);
    CHECK(truth > 0.1);
    CHECK(std::fabs(e) < 0.05);
}

TEST_CASE("raster against the path tracer: GTAO is within its named RMSE of the traced ambient occlusion, and AO off is not",
          "[path-trace]") {
    const auto s = sphere_on_plane();
    constexpr uint32_t kW = 64, kH = 48;
    auto d = test::make_device(test::backend_under_test());
    const renderer::RenderSettings settings = reference_preset();
    const auto ref = ao_truth(settings);
    const Traced truth = trace(*d, s, ref, kW, kH, settings);
    auto ao = settings;
    ao.debug_mode = renderer::DebugMode::AO;
    ao.background = glm::vec4(-1.0f, -1.0f, -1.0f, 1.0f);
    const double e_good = rmse_over_geometry(raster(*d, s, ao, kW, kH), truth.hdr);
    ao.ao.enabled = false;
    const double e_off = rmse_over_geometry(raster(*d, s, ao, kW, kH), truth.hdr);
    std::printf("[raster vs truth] %s: GTAO RMSE against the traced AO %.4f (bound %.3f; AO off %.4f)\n", backend(), e_good, kAoBound,
                e_off);
    CHECK(e_good < kAoBound);
    CHECK(e_off > kAoBound);
    // Spheres closer together than the radius: the ground between them sees their flanks,
    // which the depth buffer holds only behind their fronts (the thickness heuristic).
    const auto rows = sphere_rows();
    ao.ao.enabled = true;
    const Traced rows_truth = trace(*d, rows, ref, kW, kH, settings);
    const double e_rows = rmse_over_geometry(raster(*d, rows, ao, kW, kH), rows_truth.hdr);
    std::printf("[raster vs truth] %s: GTAO RMSE against the traced AO between spheres %.4f (bound %.3f)\n", backend(), e_rows,
                kAoRowsBound);
    CHECK(e_rows < kAoRowsBound);
    test::require_no_messages(*d, "gtao vs truth");
}

namespace {

// A thin holed sheet over the ground, as the demo's grille: a double-sided alpha-masked plane
// 1.6 square, 38 % round holes (4 x 4 of them), its lower edge 0.1 above the ground, seen from
// 30 degrees above its front at 64x48. GTAO takes a double-sided surface for a thin sheet
// (gtao.comp): it occludes only the angles its samples span, not everything below its horizon.
// The same sheet single-sided is a height field for GTAO (the old code's path for every surface,
// the prepass's normal alpha 1): against the same truth it must break the bound.
scene::Scene grille_over_plane(bool double_sided) {
    scene::Scene s;
    s.name = "grille over plane";
    add_instance(s, scene::make_plane({8.0f, 8.0f}, 8), material(glm::vec3(0.6f), 0.0f, 0.8f), glm::mat4(1.0f));
    scene::Image img;
    img.width = img.height = 32;
    img.color_space = scene::ColorSpace::Srgb;
    img.source = "holes";
    img.rgba8.resize(32 * 32 * 4);
    for (uint32_t y = 0; y < 32; ++y)
        for (uint32_t x = 0; x < 32; ++x) {
            const float cx = (float(x % 8) + 0.5f) / 8.0f - 0.5f, cy = (float(y % 8) + 0.5f) / 8.0f - 0.5f;
            for (uint32_t c = 0; c < 4; ++c) img.rgba8[(y * 32 + x) * 4 + c] = c < 3 || cx * cx + cy * cy >= 0.35f * 0.35f ? 255 : 0;
        }
    s.images.push_back(img);
    s.samplers.push_back(scene::SamplerInfo{});
    scene::Material m = material(glm::vec3(0.8f, 0.5f, 0.2f), 0.0f, 0.6f);
    m.alpha_mode = scene::AlphaMode::Mask;
    m.alpha_cutoff = 0.5f;
    m.double_sided = double_sided;
    m.base_color = scene::TextureRef{.image = 0, .sampler = 0};
    add_instance(
        s, scene::make_plane({1.6f, 1.6f}), m,
        glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.9f, 0.0f)), glm::radians(90.0f), glm::vec3(1.0f, 0.0f, 0.0f)));
    s.environment = uniform_environment(glm::vec3(0.3f));
    s.cameras.push_back(camera_at({0.0f, 2.0f, 3.0f}, {0.0f, 0.5f, 0.0f}, 0.7f));
    scene::compute_bounds(s);
    return s;
}

// GTAO against the traced AO on grille_over_plane (64x48, 128 samples through pixel centres, RMSE
// over the pixels with geometry). Measured 2026-12-24 on lavapipe: 0.0236 with the sheet's samples
// covering only the angles between them (gtao.comp); as a height field, the path every surface took
// before (the old gtao.comp ignores the normal's alpha), 0.1672: the ground below and behind the
// sheet dark where the truth's rays pass under it and through its holes. Bound 0.035.
constexpr double kAoSheetBound = 0.035;

}  // namespace

TEST_CASE("raster against the path tracer: GTAO under a holed sheet is within its RMSE of the traced AO, a height field is not",
          "[path-trace]") {
    constexpr uint32_t kW = 64, kH = 48;
    auto d = test::make_device(test::backend_under_test());
    const renderer::RenderSettings settings = reference_preset();
    const auto ref = ao_truth(settings);
    const auto sheet = grille_over_plane(true);
    const Traced truth = trace(*d, sheet, ref, kW, kH, settings);
    auto ao = settings;
    ao.debug_mode = renderer::DebugMode::AO;
    ao.background = glm::vec4(-1.0f, -1.0f, -1.0f, 1.0f);
    const double e_sheet = rmse_over_geometry(raster(*d, sheet, ao, kW, kH), truth.hdr);
    const double e_height = rmse_over_geometry(raster(*d, grille_over_plane(false), ao, kW, kH), truth.hdr);
    std::printf(
        "[raster vs truth] %s: GTAO RMSE against the traced AO under a thin holed sheet %.4f (bound %.3f; as a height field %.4f)\n",
        backend(), e_sheet, kAoSheetBound, e_height);
    CHECK(e_sheet < kAoSheetBound);
    CHECK(e_height > kAoSheetBound);
    test::require_no_messages(*d, "gtao thin sheet vs truth");
}

TEST_CASE("raster against the path tracer: shadow visibility is within its named RMSE of the traced one, and contact shadows alone are not",
          "[path-trace]") {
    const auto s = sphere_on_plane();
    constexpr uint32_t kW = 64, kH = 48;
    auto d = test::make_device(test::backend_under_test());
    const renderer::RenderSettings settings = reference_preset();
    // A delta light through pixel centres: one shadow ray per pixel is exact (no noise).
    auto ref = samples(2, renderer::ReferenceView::ShadowVisibility);
    ref.pixel = renderer::PixelFilter::Centre;
    const Traced truth = trace(*d, s, ref, kW, kH, settings);
    auto vis = settings;
    vis.debug_mode = renderer::DebugMode::ShadowVisibility;
    vis.background = glm::vec4(-1.0f, -1.0f, -1.0f, 1.0f);
    const double e_good = rmse_over_geometry(raster(*d, s, vis, kW, kH), truth.hdr);
    auto contact_only = vis;
    contact_only.shadow.enabled = false;
    const double e_contact = rmse_over_geometry(raster(*d, s, contact_only, kW, kH), truth.hdr);
    std::printf("[raster vs truth] %s: shadow visibility RMSE against the traced one %.4f (bound %.3f; contact shadows alone %.4f)\n",
                backend(), e_good, kVisibilityBound, e_contact);
    CHECK(e_good < kVisibilityBound);
    CHECK(e_contact > kVisibilityBound);
    test::require_no_messages(*d, "shadow visibility vs truth");
}

TEST_CASE("raster against the path tracer: the reference preset is within its named error of the truth, and an effect turned off is not",
          "[path-trace]") {
    const auto s = sphere_on_plane();
    constexpr uint32_t kW = 64, kH = 48;
    auto d = test::make_device(test::backend_under_test());
    renderer::RenderSettings settings = reference_preset();
    // The preset's 32 probes along the plane are a 32 x 4 x 32 grid here, a minute's bake on a
    // CPU device; 8 (8 x 1 x 8) keeps the case short.
    settings.probes.resolution = 8;
    const Traced truth = trace(*d, s, samples(256), kW, kH, settings);
    const Image good = raster(*d, s, settings, kW, kH);
    auto no_shadows = settings;
    no_shadows.shadow.enabled = false;
    no_shadows.contact.enabled = false;
    const Image bad = raster(*d, s, no_shadows, kW, kH);
    const double e_good = relative_error(good, truth.hdr), e_bad = relative_error(bad, truth.hdr);
    // What the raster leaves out: against a truth without light between surfaces (bounces 0:
    // direct light and the sky at the first hit, with visibility), printed for the record.
    renderer::ReferenceSettings direct = samples(256);
    direct.max_bounces = 0;
    const Traced truth_direct = trace(*d, s, direct, kW, kH, settings);
    const double e_direct = relative_error(good, truth_direct.hdr);
    std::printf(
        "[raster vs truth] %s: mean luminance: truth %.4f (%llu non-finite samples), truth without interreflection %.4f, raster %.4f, "
        "raster without shadows %.4f\n",
        backend(), mean_luminance(truth.hdr), (unsigned long long)truth.noise.rejected, mean_luminance(truth_direct.hdr),
        mean_luminance(good), mean_luminance(bad));

    const Traced vis_truth = trace(*d, s, samples(16, renderer::ReferenceView::ShadowVisibility), kW, kH, settings);
    auto vis = settings;
    vis.debug_mode = renderer::DebugMode::ShadowVisibility;
    vis.background = glm::vec4(1.0f);  // the sky: visible, as the tracer's misses
    const Image vis_good = raster(*d, s, vis, kW, kH);
    vis.shadow.enabled = false;
    vis.contact.enabled = false;
    const Image vis_bad = raster(*d, s, vis, kW, kH);
    const double m_good = misclassified(vis_good, vis_truth.hdr), m_bad = misclassified(vis_bad, vis_truth.hdr);

    // The image light alone: split-sum + SH irradiance (debug mode image-light) against the
    // environment through the BRDF once without visibility.
    const Traced ibl_truth = trace(*d, s, samples(64, renderer::ReferenceView::IblOneBounce), kW, kH, settings);
    auto ibl = settings;
    ibl.debug_mode = renderer::DebugMode::ImageLight;
    ibl.background = glm::vec4(0.3f, 0.3f, 0.3f, 1.0f);  // the sky, as the tracer's camera misses see it
    const double i_good = relative_error(raster(*d, s, ibl, kW, kH), ibl_truth.hdr);
    std::printf("[raster vs truth] %s: image light relative L1 %.4f (bound %.2f)\n", backend(), i_good, kImageLightBound);
    CHECK(i_good < kImageLightBound);
    std::printf(
        "[raster vs truth] %s: image relative L1 %.4f (bound %.3f; shadows off %.4f; against a truth without interreflection %.4f), shadow "
        "visibility misclassified %.4f (bound %.2f; "
        "shadows off %.4f), truth std error %.2f %%\n",
        backend(), e_good, kImageBound, e_bad, e_direct, m_good, kShadowBound, m_bad, 100.0 * truth.noise.relative_std_error);
    CHECK(e_good < kImageBound);
    CHECK(e_bad > kImageBound);
    CHECK(m_good < kShadowBound);
    CHECK(m_bad > kShadowBound);
    test::require_no_messages(*d, "raster vs truth");
}
namespace {

// The mean luminance of `a` over the pixels where `direct` (a truth without interreflection) is
// black and `truth` is not: where only light reflected between surfaces arrives.
double mean_where_only_indirect(const Image& a, const Image& direct, const Image& truth, uint64_t& pixels) {
    const auto lum = [](const Image& i, uint32_t x, uint32_t y) {
        return 0.2126 * i.channel(x, y, 0) + 0.7152 * i.channel(x, y, 1) + 0.0722 * i.channel(x, y, 2);
    };
    double sum = 0.0;
    pixels = 0;
    for (uint32_t y = 0; y < truth.height; ++y)
        for (uint32_t x = 0; x < truth.width; ++x) {
            if (lum(direct, x, y) > 1e-4 || lum(truth, x, y) < 1e-3) continue;
            sum += lum(a, x, y);
            ++pixels;
        }
    return pixels ? sum / double(pixels) : 0.0;
}

// Irradiance probes against the truth's interreflection, where it is the only light: the sphere
// of sphere_on_plane under its sun alone (no sky, no ambient), where the sun does not reach (the
// sphere's far side and its shadow on the ground). The truth lights them with the sun's light
// the ground and the sphere reflect; the raster had no term for it (black, 0 of the truth's);
// with probes the grid's SH brings it. Measured 2026-12-24 on lavapipe: see the printout.
constexpr double kProbeIndirectBound = 0.25;  // |raster / truth - 1| over those pixels

}  // namespace

TEST_CASE("raster against the path tracer: irradiance probes bring the light surfaces reflect where the sun does not reach",
          "[path-trace]") {
    auto s = sphere_on_plane();
    s.environment = {};
    constexpr uint32_t kW = 64, kH = 48;
    auto d = test::make_device(test::backend_under_test());
    renderer::RenderSettings settings = clean_settings();
    const Traced truth = trace(*d, s, samples(128), kW, kH, settings);
    auto direct_ref = samples(16);
    direct_ref.max_bounces = 0;
    const Traced direct = trace(*d, s, direct_ref, kW, kH, settings);
    const Image off = raster(*d, s, settings, kW, kH);
    settings.probes.enabled = true;
    renderer::Renderer r(*d);
    r.set_scene(s, test::small_bake());
    auto out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "output"});
    r.render(test::scene_camera(s, kW, kH), settings, *out);
    const Image on = test::read_image(*d, *r.hdr());
    const renderer::ProbeInfo info = r.probe_info();
    uint64_t n = 0;
    const double t = mean_where_only_indirect(truth.hdr, direct.hdr, truth.hdr, n);
    const double e_on = mean_where_only_indirect(on, direct.hdr, truth.hdr, n) / t - 1.0;
    const double e_off = mean_where_only_indirect(off, direct.hdr, truth.hdr, n) / t - 1.0;
    std::printf(
        "[probes] %s: %llu pixels lit only by interreflection, truth mean %.5f; raster with probes %+.3f, without %+.3f (bound "
        "%.2f); grid %ux%ux%u, %u inside geometry, bake %.0f ms, %llu rays\n",
        backend(), (unsigned long long)n, t, e_on, e_off, kProbeIndirectBound, info.dims[0], info.dims[1], info.dims[2], info.invalid,
        info.bake_ms, (unsigned long long)info.rays);
    CHECK(n > 100);
    CHECK(t > 0.0);
    CHECK(std::fabs(e_on) < kProbeIndirectBound);
    CHECK(std::fabs(e_off) > kProbeIndirectBound);
    CHECK(info.bakes == 1);
    // A second frame of the same scene and lighting keeps the grid; probes off frees it.
    r.render(test::scene_camera(s, kW, kH), settings, *out);
    CHECK(r.probe_info().bakes == 1);
    settings.probes.enabled = false;
    r.render(test::scene_camera(s, kW, kH), settings, *out);
    CHECK(r.probe_info().gpu_bytes == 0);
    CHECK_FALSE(r.reference_allocated());
    // Another upload is another scene: probes on again bake it.
    settings.probes.enabled = true;
    r.set_scene(s, test::small_bake());
    r.render(test::scene_camera(s, kW, kH), settings, *out);
    CHECK(r.probe_info().bakes == 2);
    CHECK(r.probe_info().gpu_bytes > 0);
    test::require_no_messages(*d, "probes vs truth");
}

TEST_CASE("path tracer: a dispatch Mesa's loop limiter cuts is detected and retried, and the image does not depend on the batching",
          "[path-trace]") {
    // Mesa's gallivm ends every loop of an invocation after 65535 iterations in all; 256 samples
    // with 8 bounces in one dispatch need more than that on the sphere's tiles. Before the
    // sentinel, those 8x8 tiles came out 30-55 % dark on lavapipe and llvmpipe (their loops
    // ended early) and the raster-vs-truth bound compared against a wrong truth.
    // Dawn over SwiftShader (test device webgpu with HM_WEBGPU_FULL): the process aborted after
    // 155 s on 2026-12-24 (cause not isolated: a rerun on 2026-12-24 got too little CPU on the
    // shared box to finish). The case is about Mesa's limiter, which SwiftShader lacks, and
    // vulkan-swiftshader leaves it out as well (tests/CMakeLists.txt); Dawn on NVIDIA runs it.
    if (test::backend_under_test().backend == rhi::Backend::WebGPU && test::rasterizes_on_swiftshader())
        return test::skip(
            "Dawn over SwiftShader: the 256-sample single dispatch aborted the process after 155 s (cause not isolated); the case is "
            "about Mesa's loop limiter, which SwiftShader lacks");
    const auto s = sphere_on_plane();
    const renderer::RenderSettings settings = reference_preset();
    auto d = test::make_device(test::backend_under_test());
    auto run = [&](uint32_t per_dispatch, uint32_t* limit) {
        renderer::Renderer r(*d);
        r.set_scene(s, test::small_bake());
        auto out = d->create_texture(
            {.format = rhi::Format::RGBA8_SRGB, .width = 64, .height = 48, .usage = rhi::kTextureRenderTarget, .name = "output"});
        renderer::ReferenceSettings ref = samples(256);
        ref.dispatch_samples = per_dispatch;
        r.render_reference(renderer::from_scene_camera(s.cameras.at(0), 64.0f / 48.0f, s.bounds_min, s.bounds_max), settings, ref, *out);
        CHECK(r.reference_noise().samples == 256);
        *limit = r.reference_dispatch_limit();
        return test::read_image(*d, *r.hdr());
    };
    uint32_t limit_one = 0, limit_all = 0;
    const Image one = run(16, &limit_one), all = run(256, &limit_all);
    std::printf("[path trace] %s: 256 samples in one dispatch: dispatch limit learned %u (%s)\n", backend(), limit_all,
                limit_all == renderer::kNoDispatchLimit ? "the limiter never fired" : "the limiter fired and the dispatch was retried");
    CHECK(limit_one == renderer::kNoDispatchLimit);
    if (test::backend_under_test().family == "mesa") CHECK(limit_all < 256);
    // The same samples in the same order per pixel, however they were batched: equal within
    // 1e-6 (on lavapipe 4 channels of 9,216 differ by one ulp; cause not isolated).
    uint32_t differ = 0;
    float worst = 0.0f;
    for (uint32_t y = 0; y < one.height; ++y)
        for (uint32_t x = 0; x < one.width; ++x)
            for (uint32_t c = 0; c < 3; ++c) {
                const float a = one.channel(x, y, c), b = all.channel(x, y, c);
                differ += a != b;
                worst = std::max(worst, std::fabs(a - b) / std::max(std::fabs(a), 1e-6f));
            }
    std::printf("[path trace] %s: 16 samples per dispatch against 256: %u channels differ, worst relative %.2g\n", backend(), differ,
                double(worst));
    CHECK(worst <= 1e-6f);
    test::require_no_messages(*d, "loop limiter");
}
