// KHR_lights_punctual point and spot lights (issue 16) against the extension's own equations,
// evaluated here in double precision per pixel: irradiance I cos(theta) / d^2 under the
// recommended range window clamp(1 - (d / range)^4, 0, 1), the spot's smooth cone
// saturate(cos * scale + offset)^2, and the Lambertian plane's diffuse term (glTF Appendix B:
// (1 - F) albedo / pi). The per-tile light lists of the light-cull pass must give the analytic
// sum too, with 1,024 lights and with a tile past its list's capacity.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "files.h"
#include "harness.h"
#include "render_scene.h"
#include "truth.h"
#include "hm/renderer/gpu_data.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/geometry.h"
#include "hm/scene/gltf.h"

using namespace hm;
using test::Frame;
using test::Image;
using namespace hm::test::truth;

namespace {

constexpr float kAlbedo = 0.8f;

// A white Lambertian (roughness 1, dielectric) plane of `half_size` at y = 0, seen by `cam`.
scene::Scene plane_scene(float half_size, const scene::Camera& cam) {
    scene::Scene s;
    s.name = "punctual plane";
    add_instance(s, scene::make_plane({2.0f * half_size, 2.0f * half_size}, 8), material(glm::vec3(kAlbedo), 0.0f, 1.0f), glm::mat4(1.0f));
    s.cameras.push_back(cam);
    return s;
}

scene::PunctualLight point_light(glm::vec3 p, float candela, float range) {
    scene::PunctualLight l;
    l.type = scene::PunctualLightType::Point;
    l.position = p;
    l.intensity = candela;
    l.range = range;
    return l;
}

// The direct diffuse term only (DebugMode::DiffuseOnly with no ambient and no environment).
renderer::RenderSettings diffuse_settings(bool culling = true) {
    renderer::RenderSettings s;
    s.debug_mode = renderer::DebugMode::DiffuseOnly;
    s.ao.enabled = false;
    s.contact.enabled = false;
    s.ambient = glm::vec3(0.0f);
    s.ibl.lut_size = 32;
    s.ibl.lut_samples = 64;
    s.light_culling = culling;
    return s;
}

// KHR_lights_punctual in double precision: the irradiance per unit cos(theta) at p.
double range_window(double d, double range) {
    if (range <= 0.0) return 1.0;
    const double r = d / range;
    return std::clamp(1.0 - r * r * r * r, 0.0, 1.0);
}
double cone(const scene::PunctualLight& l, glm::dvec3 to_surface) {
    if (l.type != scene::PunctualLightType::Spot) return 1.0;
    const double cos_outer = std::cos(double(l.outer_cone)), cos_inner = std::cos(double(l.inner_cone));
    const double scale = 1.0 / std::max(0.001, cos_inner - cos_outer), offset = -cos_outer * scale;
    const double a = std::clamp(glm::dot(glm::dvec3(l.direction), to_surface) * scale + offset, 0.0, 1.0);
    return a * a;
}
// Diffuse radiance (red channel) the plane point p (normal +Y) sends toward the eye, from all the lights.
double expected_diffuse(const std::vector<scene::PunctualLight>& lights, glm::dvec3 p, glm::dvec3 V) {
    double sum = 0.0;
    for (const auto& l : lights) {
        const glm::dvec3 d = glm::dvec3(l.position) - p;
        const double dist = glm::length(d);
        const glm::dvec3 L = d / dist;
        const double cos_theta = L.y;
        if (cos_theta <= 0.0) continue;
        const double E = double(l.color.r) * double(l.intensity) * range_window(dist, l.range) * cone(l, -L) * cos_theta / (dist * dist);
        const glm::dvec3 H = glm::normalize(L + V);
        sum += E * (1.0 - schlick(0.04, glm::dot(V, H))) * kAlbedo / kPi;
    }
    return sum;
}

Frame render_checked(const std::string& tag, const scene::Scene& s, const renderer::RenderSettings& settings, uint32_t w, uint32_t h) {
    Frame last;
    test::render_parity(
        tag,
        [&](rhi::Device& d) {
            last = test::render_frame(d, s, settings, w, h);
            return last.hdr;
        },
        // The HDR buffer is numbers checked against their double-precision truth below.
        0.0f, {}, test::StoredReference::None);
    return last;
}

struct PlaneCheck {
    uint64_t checked = 0, off = 0, zero_expected = 0, zero_wrong = 0;
    double worst = 0.0;
};
std::ostream& operator<<(std::ostream& os, const PlaneCheck& c) {
    return os << "checked " << c.checked << ", off " << c.off << ", worst " << c.worst << " of the peak; expected 0: " << c.zero_expected
              << " (" << c.zero_wrong << " not 0)";
}

// Every pixel whose ray meets the plane inside `half_size`: got = expected within 1 % of the
// expected value plus 0.2 % of `peak` (RGBA16F rounding, and the rasterizer's interpolated
// position against the exact hit); where the truth is exactly 0 (past the range, outside the
// outer cone) the image is exactly 0.
PlaneCheck check_plane(const Camera& cam, const Frame& f, const std::vector<scene::PunctualLight>& lights, uint32_t w, uint32_t h,
                       float half_size, double peak) {
    PlaneCheck c;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const Ray r = pixel_ray(cam, x, y, w, h);
            if (r.d.y >= -1e-3) continue;
            const double t = -r.o.y / r.d.y;
            const glm::dvec3 p = r.o + t * r.d;
            if (std::abs(p.x) > half_size - 0.05 || std::abs(p.z) > half_size - 0.05) continue;
            const double expected = expected_diffuse(lights, p, -r.d);
            const double got = f.hdr.channel(x, y, 0);
            if (expected == 0.0) {
                ++c.zero_expected;
                if (got != 0.0) ++c.zero_wrong;
                continue;
            }
            const double err = std::fabs(got - expected);
            c.worst = std::max(c.worst, err / peak);
            ++c.checked;
            if (err > 0.01 * expected + 0.002 * peak) ++c.off;
        }
    return c;
}

// Renders `s` (a plane_scene of `half_size` with its lights) through the parity check and
// compares it with the lights' analytic diffuse sum.
PlaneCheck render_plane(const std::string& tag, const scene::Scene& s, uint32_t w, uint32_t h, float half_size, double peak,
                        Frame* frame = nullptr) {
    const Frame f = render_checked(tag, s, diffuse_settings(), w, h);
    CHECK(test::pass_ran(f.result, "light_cull"));
    const PlaneCheck c = check_plane(camera_of(s, w, h), f, s.punctual_lights, w, h, half_size, peak);
    if (frame) *frame = f;
    return c;
}

}  // namespace

TEST_CASE("a point light on a Lambertian plane gives I cos(theta) / d^2 inside its range window", "[punctual]") {
    constexpr uint32_t kW = 128, kH = 96;
    constexpr float kHalf = 6.0f;
    scene::Scene s = plane_scene(kHalf, camera_at({0.0f, 7.0f, 5.0f}, {0.0f, 0.0f, 0.0f}, 0.9f));
    // Range 3.5 at height 1.5: the window reaches 0 on the plane at sqrt(3.5^2 - 1.5^2) = 3.16
    // from the foot of the light, inside the view.
    s.punctual_lights.push_back(point_light({0.4f, 1.5f, -0.3f}, 12.0f, 3.5f));
    s.punctual_lights.back().color = glm::vec3(1.0f, 0.5f, 0.25f);
    scene::compute_bounds(s);
    const double peak = 12.0 / (1.5 * 1.5) * kAlbedo / kPi;
    Frame f;
    const PlaneCheck c = render_plane("punctual-point-plane", s, kW, kH, kHalf, peak, &f);
    INFO(c);
    CHECK(c.checked > kW * kH / 4);
    CHECK(c.zero_expected > kW * kH / 8);  // the window's edge lies inside the view
    CHECK(c.off == 0);
    CHECK(c.zero_wrong == 0);
    // The colour scales the channels: green is half of red, blue a quarter, everywhere lit.
    uint64_t colour_off = 0, lit = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const double r = f.hdr.channel(x, y, 0);
            if (r < 0.05 * peak) continue;
            ++lit;
            if (std::fabs(f.hdr.channel(x, y, 1) - 0.5 * r) > 2e-3 * r + 1e-3 ||
                std::fabs(f.hdr.channel(x, y, 2) - 0.25 * r) > 2e-3 * r + 1e-3)
                ++colour_off;
        }
    CHECK(lit > 0);
    CHECK(colour_off == 0);
}

TEST_CASE("a spot light's cone is full inside the inner angle, zero past the outer, smooth between", "[punctual]") {
    constexpr uint32_t kW = 128, kH = 128;
    constexpr float kHalf = 4.0f;
    constexpr float kHeight = 2.0f, kInner = 0.3f, kOuter = 0.55f;
    scene::Scene s = plane_scene(kHalf, camera_at({0.0f, 6.0f, 0.01f}, {0.0f, 0.0f, 0.0f}, 0.9f));
    scene::PunctualLight l = point_light({0.0f, kHeight, 0.0f}, 10.0f, 0.0f);
    l.type = scene::PunctualLightType::Spot;
    l.direction = glm::vec3(0.0f, -1.0f, 0.0f);
    l.inner_cone = kInner;
    l.outer_cone = kOuter;
    s.punctual_lights.push_back(l);
    scene::compute_bounds(s);
    const Frame f = render_checked("punctual-spot-cone", s, diffuse_settings(), kW, kH);
    const double peak = 10.0 / (kHeight * kHeight) * kAlbedo / kPi;
    const PlaneCheck c = check_plane(camera_of(s, kW, kH), f, s.punctual_lights, kW, kH, kHalf, peak);
    INFO(c);
    CHECK(c.off == 0);
    CHECK(c.zero_wrong == 0);
    // The edges by angle from the axis: inside the inner cone the spot equals the point light
    // it would be without a cone; past the outer cone it is exactly 0; between them the
    // factor falls monotonically with the angle.
    scene::PunctualLight unconed = l;
    unconed.type = scene::PunctualLightType::Point;
    uint64_t inner = 0, inner_off = 0, outer = 0, outer_off = 0, between = 0;
    std::vector<std::pair<double, double>> ramp;  // (angle, factor)
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(camera_of(s, kW, kH), x, y, kW, kH);
            const glm::dvec3 p = r.o + (-r.o.y / r.d.y) * r.d;
            if (std::abs(p.x) > kHalf - 0.05 || std::abs(p.z) > kHalf - 0.05) continue;
            const double angle = std::atan2(std::hypot(p.x, p.z), double(kHeight));
            const double got = f.hdr.channel(x, y, 0);
            const double full = expected_diffuse({unconed}, p, -r.d);
            if (angle < kInner - 0.01) {
                ++inner;
                if (std::fabs(got - full) > 0.01 * full) ++inner_off;
            } else if (angle > kOuter + 0.01) {
                ++outer;
                if (got != 0.0) ++outer_off;
            } else if (angle > kInner + 0.01 && angle < kOuter - 0.01) {
                ++between;
                ramp.emplace_back(angle, got / full);
            }
        }
    INFO("inner " << inner << " (" << inner_off << " off), outer " << outer << " (" << outer_off << " lit), between " << between);
    CHECK(inner > 500);
    CHECK(outer > 500);
    CHECK(between > 500);
    CHECK(inner_off == 0);
    CHECK(outer_off == 0);
    std::sort(ramp.begin(), ramp.end());
    uint64_t rises = 0;
    for (size_t i = 1; i < ramp.size(); ++i)
        if (ramp[i].second > ramp[i - 1].second + 0.01) ++rises;
    CHECK(rises == 0);
    CHECK(ramp.front().second > 0.9);
    CHECK(ramp.back().second < 0.1);
}

TEST_CASE("a scene without point or spot lights runs no light culling and allocates nothing for it", "[punctual]") {
    scene::Scene s = plane_scene(4.0f, camera_at({0.0f, 6.0f, 4.0f}, {0.0f, 0.0f, 0.0f}));
    s.directional_lights.push_back({glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f)), glm::vec3(1.0f), 2.0f, false});
    scene::compute_bounds(s);
    {
        auto device = test::make_device(test::backend_under_test());
        rhi::Device& d = *device;
        const Frame f = test::render_frame(d, s, diffuse_settings(), 64, 64);
        CHECK_FALSE(test::pass_ran(f.result, "light_cull"));
        CHECK(test::pass_reason(f.result, "light_cull").find("no point or spot lights") != std::string::npos);
        CHECK(std::find(f.allocated.begin(), f.allocated.end(), "light_grid") == f.allocated.end());
        scene::Scene lit = s;
        lit.punctual_lights.push_back(point_light({0.0f, 1.0f, 0.0f}, 1.0f, 2.0f));
        const Frame g = test::render_frame(d, lit, diffuse_settings(), 64, 64);
        CHECK(test::pass_ran(g.result, "light_cull"));
        CHECK(std::find(g.allocated.begin(), g.allocated.end(), "light_grid") != g.allocated.end());
        const Frame h = test::render_frame(d, lit, diffuse_settings(false), 64, 64);
        CHECK_FALSE(test::pass_ran(h.result, "light_cull"));
        CHECK(test::pass_reason(h.result, "light_cull").find("light culling is off") != std::string::npos);
        test::require_no_messages(d, "light-cull allocation");
    }
}

TEST_CASE("1,024 small-range point lights through the per-tile lists give the analytic sum", "[punctual]") {
    constexpr uint32_t kW = 128, kH = 128;
    constexpr float kHalf = 6.0f;
    scene::Scene s = plane_scene(kHalf, camera_at({0.0f, 9.0f, 0.01f}, {0.0f, 0.0f, 0.0f}, 0.9f));
    for (int i = 0; i < 32; ++i)
        for (int j = 0; j < 32; ++j)
            s.punctual_lights.push_back(point_light(
                {-5.425f + 0.35f * float(i), 0.25f + 0.01f * float((i * 7 + j * 3) % 5), -5.425f + 0.35f * float(j)}, 0.05f, 0.45f));
    REQUIRE(s.punctual_lights.size() == 1024);
    scene::compute_bounds(s);
    const PlaneCheck c = render_plane("punctual-1024-lights", s, kW, kH, kHalf, 0.05 / (0.25 * 0.25) * kAlbedo / kPi);
    INFO(c);
    CHECK(c.checked > kW * kH / 2);
    CHECK(c.off == 0);
    CHECK(c.zero_wrong == 0);
}

TEST_CASE("a tile with more lights than its list holds is shaded from every light, not truncated", "[punctual]") {
    constexpr uint32_t kW = 64, kH = 64;
    constexpr float kHalf = 3.0f;
    scene::Scene s = plane_scene(kHalf, camera_at({0.0f, 5.0f, 0.01f}, {0.0f, 0.0f, 0.0f}, 0.9f));
    const uint32_t n = renderer::kLightTileCapacity + 45;  // every tile sees all of them
    for (uint32_t i = 0; i < n; ++i)
        s.punctual_lights.push_back(point_light(
            {-1.0f + 2.0f * float(i % 17) / 16.0f, 1.0f + 0.002f * float(i), -1.0f + 2.0f * float(i / 17) / 18.0f}, 0.01f, 50.0f));
    scene::compute_bounds(s);
    const PlaneCheck c = render_plane("punctual-tile-overflow", s, kW, kH, kHalf, double(n) * 0.01 * kAlbedo / kPi);
    INFO(c);
    CHECK(c.checked > kW * kH / 2);
    CHECK(c.off == 0);
}

TEST_CASE("the culled light lists shade exactly what every light at every pixel shades", "[punctual]") {
    // Same 1,024-light scene through both paths, on the device under test: the culled path sums
    // the lights in the same order and skips only exact zeros.
    scene::Scene s = plane_scene(6.0f, camera_at({0.0f, 8.0f, 5.0f}, {0.0f, 0.0f, 0.0f}, 0.9f));
    for (int i = 0; i < 1024; ++i)
        s.punctual_lights.push_back(point_light({-5.5f + 0.34f * float(i % 32), 0.3f, -5.5f + 0.34f * float(i / 32)}, 0.05f, 0.6f));
    scene::compute_bounds(s);
    renderer::RenderSettings full = diffuse_settings();
    full.debug_mode = renderer::DebugMode::None;
    full.tonemap = renderer::Tonemap::None;
    renderer::RenderSettings brute = full;
    brute.light_culling = false;
    {
        auto device = test::make_device(test::backend_under_test());
        rhi::Device& d = *device;
        const Frame culled = test::render_frame(d, s, full, 96, 64);
        const Frame all = test::render_frame(d, s, brute, 96, 64);
        CHECK(test::pass_ran(culled.result, "light_cull"));
        CHECK_FALSE(test::pass_ran(all.result, "light_cull"));
        REQUIRE(culled.hdr.bytes.size() == all.hdr.bytes.size());
        uint64_t lit = 0;
        for (uint32_t y = 0; y < 64; ++y)
            for (uint32_t x = 0; x < 96; ++x) lit += all.hdr.channel(x, y, 0) > 0.0f ? 1 : 0;
        CHECK(lit > 96 * 64 / 4);
        CHECK(culled.hdr.bytes == all.hdr.bytes);
        test::require_no_messages(d, "culled against unculled lights");
    }
}

namespace {

// Whether the segment from plane point p to the light crosses the box [lo, hi] (slab test).
bool segment_hits_box(glm::dvec3 p, glm::dvec3 light, glm::dvec3 lo, glm::dvec3 hi) {
    const glm::dvec3 d = light - p;
    double t0 = 0.0, t1 = 1.0;
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) {
            if (p[a] < lo[a] || p[a] > hi[a]) return false;
            continue;
        }
        double ta = (lo[a] - p[a]) / d[a], tb = (hi[a] - p[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) return false;
    }
    return true;
}

struct ShadowCheck {
    uint64_t shadowed = 0, shadowed_lit = 0, lit = 0, lit_dark = 0;
};
std::ostream& operator<<(std::ostream& os, const ShadowCheck& c) {
    return os << "shadowed " << c.shadowed << " (" << c.shadowed_lit << " lit), lit " << c.lit << " (" << c.lit_dark << " dark)";
}

// A box floating over the plane, lit by one light: on the plane, every pixel whose point (and
// its neighbours a margin away: four shadow-map texels, `texel_angle` radians each at the
// point's distance and stretched by 1 / cos(theta) on the plane, for the texels, PCF and the
// normal offset that blur the edge, plus 0.02 for the pixel)
// sees the box between it and the light must be dark (under 10 % of the unshadowed value),
// every pixel whose neighbourhood is clear of the box must be lit (within 2 % + 0.2 % of the peak).
// At least `min_shadowed` pixels must be robustly in the shadow and 1,000 robustly lit.
void check_box_shadow(const std::string& tag, const scene::PunctualLight& light, glm::vec3 box_center, glm::vec3 box_half,
                      double texel_angle, uint64_t min_shadowed) {
    constexpr uint32_t kW = 128, kH = 128;
    constexpr float kHalf = 5.0f;
    scene::Scene s = plane_scene(kHalf, camera_at({0.0f, 9.0f, 0.01f}, {0.0f, 0.0f, 0.0f}, 0.9f));
    add_instance(s, scene::make_box(box_half), material(glm::vec3(kAlbedo), 0.0f, 1.0f), glm::translate(glm::mat4(1.0f), box_center));
    s.punctual_lights.push_back(light);
    scene::compute_bounds(s);
    const Frame f = render_checked(tag, s, diffuse_settings(), kW, kH);
    CHECK(test::pass_ran(f.result, "punctual_shadow"));
    const glm::dvec3 lo = glm::dvec3(box_center - box_half), hi = glm::dvec3(box_center + box_half), lp(light.position);
    // The brightest the plane gets (under the light): the scale of the absolute part of the
    // tolerance, which covers the steep outer edge of a spot's cone.
    const double peak = double(light.intensity) / (lp.y * lp.y) * kAlbedo / kPi;
    ShadowCheck c;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(camera_of(s, kW, kH), x, y, kW, kH);
            const glm::dvec3 p = r.o + (-r.o.y / r.d.y) * r.d;
            if (std::abs(p.x) > kHalf - 0.1 || std::abs(p.z) > kHalf - 0.1) continue;
            if (segment_hits_box(r.o, p, lo - 0.05, hi + 0.05)) continue;  // the box hides this point from the camera
            const glm::dvec3 to_light = lp - p;
            const double dist = glm::length(to_light);
            const double margin = 0.02 + 4.0 * texel_angle * dist / std::max(to_light.y / dist, 0.1);
            int hits = 0;
            const glm::dvec3 offsets[5] = {{0, 0, 0}, {margin, 0, 0}, {-margin, 0, 0}, {0, 0, margin}, {0, 0, -margin}};
            for (const auto& o : offsets) hits += segment_hits_box(p + o, lp, lo, hi) ? 1 : 0;
            const double full = expected_diffuse({light}, p, -r.d);
            if (full < 1e-4) continue;  // outside the cone or range: nothing to shadow
            const double got = f.hdr.channel(x, y, 0);
            if (hits == 5) {
                ++c.shadowed;
                if (got > 0.1 * full) ++c.shadowed_lit;
            } else if (hits == 0) {
                ++c.lit;
                if (std::fabs(got - full) > 0.02 * full + 0.002 * peak) ++c.lit_dark;
            }
        }
    INFO(c);
    CHECK(c.shadowed > min_shadowed);
    CHECK(c.lit > 1000);
    CHECK(c.shadowed_lit == 0);
    CHECK(c.lit_dark == 0);
}

}  // namespace

TEST_CASE("a spot light's shadow of a box lands where the geometry puts it", "[punctual]") {
    scene::PunctualLight l = point_light({0.3f, 3.0f, -0.2f}, 20.0f, 0.0f);
    l.type = scene::PunctualLightType::Spot;
    l.direction = glm::vec3(0.0f, -1.0f, 0.0f);
    l.inner_cone = 0.6f;
    l.outer_cone = 0.9f;
    // The default 512-texel layer over the outer cone's (widened) field of view.
    check_box_shadow("punctual-spot-shadow", l, {0.0f, 1.2f, 0.0f}, {0.5f, 0.3f, 0.4f}, 2.0 * std::tan(0.95) / 512.0, 150);
}

TEST_CASE("a point light's cube-map shadow of a box lands where the geometry puts it, across faces", "[punctual]") {
    // The light is low beside the box: the shadow falls outward along +X, seen through the +X
    // and -Y faces of the cube.
    const scene::PunctualLight l = point_light({-0.6f, 1.4f, 0.1f}, 8.0f, 0.0f);
    check_box_shadow("punctual-point-shadow", l, {0.5f, 0.8f, 0.0f}, {0.3f, 0.3f, 0.5f}, 2.0 * 1.05 / 512.0, 300);
}

TEST_CASE("punctual shadow layers exist only for lights that reach a visible receiver, within the budget", "[punctual]") {
    scene::Scene s = plane_scene(4.0f, camera_at({0.0f, 6.0f, 0.01f}, {0.0f, 0.0f, 0.0f}, 0.9f));
    add_instance(s, scene::make_box({0.3f, 0.3f, 0.3f}), material(glm::vec3(kAlbedo), 0.0f, 1.0f),
                 glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.3f, 0.0f)));
    s.punctual_lights.push_back(point_light({40.0f, 1.0f, 40.0f}, 5.0f, 2.0f));  // far outside the view and the scene
    scene::compute_bounds(s);
    auto device = test::make_device(test::backend_under_test());
    const auto allocated = [](const Frame& f) {
        return std::find(f.allocated.begin(), f.allocated.end(), "punctual_shadow_map") != f.allocated.end();
    };
    const Frame away = test::render_frame(*device, s, diffuse_settings(), 64, 64);
    CHECK_FALSE(test::pass_ran(away.result, "punctual_shadow"));
    CHECK(test::pass_reason(away.result, "punctual_shadow").find("no visible receiver") != std::string::npos);
    CHECK_FALSE(allocated(away));
    s.punctual_lights.push_back(point_light({0.0f, 2.0f, 0.0f}, 5.0f, 6.0f));  // over the box: a point light, six layers
    const Frame near = test::render_frame(*device, s, diffuse_settings(), 64, 64);
    CHECK(test::pass_ran(near.result, "punctual_shadow"));
    CHECK(test::pass_reason(near.result, "punctual_shadow").find("1 of 1") != std::string::npos);
    CHECK(allocated(near));
    auto small = diffuse_settings();
    small.punctual_shadow.budget = 5;  // fewer layers than a point light needs
    const Frame over = test::render_frame(*device, s, small, 64, 64);
    CHECK_FALSE(test::pass_ran(over.result, "punctual_shadow"));
    CHECK(test::pass_reason(over.result, "punctual_shadow").find("budget") != std::string::npos);
    CHECK_FALSE(allocated(over));
    test::require_no_messages(*device, "punctual shadow allocation");
}

TEST_CASE("KHR_lights_punctual from a glTF file: node transforms place the lights and aim the spot down its -Z", "[punctual]") {
    // A parent node moves its child; the child turns -90 degrees about X, so its -Z points down.
    const std::string gltf = R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_lights_punctual"],
        "extensions":{"KHR_lights_punctual":{"lights":[
            {"type":"spot","intensity":10.0,"spot":{"innerConeAngle":0.3,"outerConeAngle":0.55}},
            {"type":"point","intensity":2.0,"range":3.0,"color":[0.5,1.0,1.0]}]}},
        "nodes":[{"translation":[1.0,0.0,0.0],"children":[1,2]},
                 {"translation":[-0.8,2.0,0.1],"rotation":[-0.70710678,0.0,0.0,0.70710678],
                  "extensions":{"KHR_lights_punctual":{"light":0}}},
                 {"translation":[-2.5,1.0,1.0],"extensions":{"KHR_lights_punctual":{"light":1}}}],
        "scenes":[{"nodes":[0]}],"scene":0})";
    test::TempDir dir("punctual-gltf");
    test::write_text(dir / "lights.gltf", gltf);
    const scene::Scene loaded = scene::load_gltf(dir / "lights.gltf");
    REQUIRE(loaded.punctual_lights.size() == 2);
    // The truth, written from the file by hand.
    scene::PunctualLight spot = point_light({0.2f, 2.0f, 0.1f}, 10.0f, 0.0f);
    spot.type = scene::PunctualLightType::Spot;
    spot.direction = glm::vec3(0.0f, -1.0f, 0.0f);
    spot.inner_cone = 0.3f;
    spot.outer_cone = 0.55f;
    scene::PunctualLight point = point_light({-1.5f, 1.0f, 1.0f}, 2.0f, 3.0f);
    point.color = glm::vec3(0.5f, 1.0f, 1.0f);
    for (int i = 0; i < 2; ++i) {
        const scene::PunctualLight& got = loaded.punctual_lights[i];
        const scene::PunctualLight& want = i == 0 ? spot : point;
        CHECK(got.type == want.type);
        CHECK(glm::length(got.position - want.position) < 1e-5f);
        if (want.type == scene::PunctualLightType::Spot) CHECK(glm::length(got.direction - want.direction) < 1e-5f);
    }
    constexpr uint32_t kW = 96, kH = 96;
    constexpr float kHalf = 4.0f;
    scene::Scene s = plane_scene(kHalf, camera_at({0.0f, 7.0f, 0.01f}, {0.0f, 0.0f, 0.0f}, 0.9f));
    s.punctual_lights = loaded.punctual_lights;
    scene::compute_bounds(s);
    const Frame f = render_checked("punctual-gltf-lights", s, diffuse_settings(), kW, kH);
    const double peak = 10.0 / 4.0 * kAlbedo / kPi;
    const PlaneCheck c = check_plane(camera_of(s, kW, kH), f, {spot, point}, kW, kH, kHalf, peak);
    INFO(c);
    CHECK(c.checked > kW * kH / 4);
    CHECK(c.zero_expected > kW * kH / 8);
    CHECK(c.off == 0);
    CHECK(c.zero_wrong == 0);
}
