// Correct images (issue 14): each defect a user saw, checked against a truth that does not come
// from the renderer. The expected values are analytic (a sphere in a white furnace returns its
// background, a blended quad keeps its colour over any sky, a magnified texture shows its
// texels) or the glTF 2.0 specification's BRDF (Appendix B) evaluated here in double precision
// per pixel, from a ray through the pixel centre intersected with the analytic shape.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "render_scene.h"
#include "truth.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/geometry.h"

using namespace hm;
using test::Image;
using namespace hm::test::truth;

namespace {

using test::Frame;

Frame render(rhi::Device& d, const scene::Scene& s, const renderer::RenderSettings& settings, uint32_t w, uint32_t h) {
    return test::render_frame(d, s, settings, w, h, test::small_bake());
}

// Renders on the parity device and on the device under test (test::render_parity: no
// validation message, agreement within the family or under `rule`) and returns the frame of
// the device under test, whose image is then checked against the truth.
Frame render_checked(const std::string& tag, const scene::Scene& s, const renderer::RenderSettings& settings, uint32_t w, uint32_t h,
                     const test::ImageRule& rule = {}, float tolerance = 0.0f) {
    Frame last;
    const Image under_test = test::render_parity(
        tag,
        [&](rhi::Device& d) {
            last = render(d, s, settings, w, h);
            return last.hdr;
        },
        tolerance, rule);
    REQUIRE(under_test.bytes == last.hdr.bytes);  // render_parity renders the device under test last
    return last;
}

// Only the term under test: no AO, no contact shadows, no ambient, small LUT.
renderer::RenderSettings clean_settings() {
    renderer::RenderSettings s;
    s.shadow.resolution = 1024;
    s.shadow.cascades = 2;
    s.ao.enabled = false;
    s.contact.enabled = false;
    s.ambient = glm::vec3(0.0f);
    s.ibl.lut_size = 64;
    s.ibl.lut_samples = 512;
    return s;
}

// Writes an image of a failed check to HM_TEST_OUTPUT/<tag>.png for diagnosis.
void dump(const std::string& tag, const Image& img) {
    const char* dir = std::getenv("HM_TEST_OUTPUT");
    test::write_png(std::string(dir ? dir : "test-output") + "/correctness/" + tag + "-" + test::backend_under_test().name + ".png", img);
}

// Mean absolute difference between horizontal neighbours (8-bit levels) in a box of an LDR image.
double neighbour_mad(const Image& ldr, uint32_t x0, uint32_t x1, uint32_t y0, uint32_t y1) {
    double sum = 0.0;
    uint64_t n = 0;
    for (uint32_t y = y0; y < y1; ++y)
        for (uint32_t x = x0; x + 1 < x1; ++x)
            for (uint32_t c = 0; c < 3; ++c, ++n) sum += std::fabs(ldr.channel(x + 1, y, c) - ldr.channel(x, y, c)) * 255.0;
    return n ? sum / double(n) : 0.0;
}

// ---- Defect 1: shadow acne ----

// A lit plane with nothing above it, at `offset` from the origin: its diffuse term must be
// E cos(theta) (1 - F) albedo / pi at every pixel, with the shadow pass running.
void check_unshadowed_plane(const std::string& tag, glm::vec3 light_dir, glm::vec3 offset, renderer::Quality quality) {
    scene::Scene s;
    s.name = "lit plane";
    const float kAlbedo = 0.8f, kLux = 3.0f;
    add_instance(s, scene::make_plane({40.0f, 40.0f}, 8), material(glm::vec3(kAlbedo), 0.0f, 1.0f),
                 glm::translate(glm::mat4(1.0f), offset));
    s.directional_lights.push_back({glm::normalize(light_dir), glm::vec3(1.0f), kLux, true});
    // Looking down enough that the plane fills the view: its far edge would be a row whose
    // coverage is rasterizer precision, not shading.
    s.cameras.push_back(camera_at(offset + glm::vec3(0.0f, 6.0f, 6.0f), offset));
    scene::compute_bounds(s);
    auto settings = clean_settings();
    renderer::apply_quality(settings, quality);
    settings.ao.enabled = false;
    settings.contact.enabled = false;
    settings.debug_mode = renderer::DebugMode::DiffuseOnly;
    constexpr uint32_t kW = 192, kH = 128;
    const Frame f = render_checked("plane-" + tag, s, settings, kW, kH);
    CHECK(test::pass_ran(f.result, "shadow"));
    const glm::dvec3 L = -glm::normalize(glm::dvec3(light_dir));
    uint64_t checked = 0, off = 0;
    double worst = 0.0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(camera_of(s, kW, kH), x, y, kW, kH);
            if (r.d.y >= -1e-3) continue;
            const double t = (double(offset.y) - r.o.y) / r.d.y;
            const glm::dvec3 p = r.o + t * r.d;
            if (std::abs(p.x - offset.x) > 18.0 || std::abs(p.z - offset.z) > 18.0 || t > 60.0) continue;
            const glm::dvec3 N(0, 1, 0), V = -r.d, H = glm::normalize(L + V);
            const double expected = kLux * glm::dot(N, L) * (1.0 - schlick(0.04, glm::dot(V, H))) * kAlbedo / kPi;
            const double got = f.hdr.channel(x, y, 0);
            const double rel = std::fabs(got - expected) / expected;
            worst = std::max(worst, rel);
            ++checked;
            if (rel > 0.01) ++off;
        }
    const double mad = neighbour_mad(f.ldr, 0, kW, kH / 2, kH);
    std::printf(
        "[acne] %s %s: %llu plane pixels, %llu off by > 1 %% of E cos(theta)(1-F) albedo/pi (worst %.4f), neighbour MAD %.3f levels\n",
        test::backend_under_test().name.c_str(), tag.c_str(), (unsigned long long)checked, (unsigned long long)off, worst, mad);
    CHECK(checked > kW * kH / 4);
    CHECK(off == 0);
    CHECK(mad < 0.5);
}

// A sphere of radius 0.8 seen from z = 3, lit by a sun alone or by a uniform sky of 0.5 alone.
scene::Scene sphere_under_sun_or_sky(std::string name, const scene::Material& m, bool sun) {
    scene::Scene s;
    s.name = std::move(name);
    add_instance(s, scene::make_uv_sphere(0.8f, 64, 32), m, glm::mat4(1.0f));
    if (sun)
        s.directional_lights.push_back({glm::normalize(glm::vec3(-0.3f, -0.5f, -1.0f)), glm::vec3(1.0f), 3.0f, false});
    else
        s.environment = uniform_environment(glm::vec3(0.5f));
    s.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}));
    scene::compute_bounds(s);
    return s;
}

}  // namespace

TEST_CASE("defect 1: a lit plane nothing shades equals E cos(theta)(1-F) albedo/pi at every pixel (no shadow acne)", "[correctness]") {
    check_unshadowed_plane("steep-high", {0.4f, -1.0f, 0.3f}, glm::vec3(0.0f), renderer::Quality::High);
    check_unshadowed_plane("grazing-high", {1.0f, -0.35f, 0.2f}, glm::vec3(0.0f), renderer::Quality::High);
    check_unshadowed_plane("steep-low", {0.4f, -1.0f, 0.3f}, glm::vec3(0.0f), renderer::Quality::Low);
    check_unshadowed_plane("grazing-low", {1.0f, -0.35f, 0.2f}, glm::vec3(0.0f), renderer::Quality::Low);
    check_unshadowed_plane("steep-1e5", {0.4f, -1.0f, 0.3f}, glm::vec3(1e5f, 0.0f, -1e5f), renderer::Quality::High);
}

TEST_CASE("defect 1: the demo's open ground is smooth (neighbour difference under 0.5 levels)", "[correctness]") {
    // The measure: hm_render --size 640x360 --no-ao --no-contact-shadows, box x 100-540,
    // y 300-360, where no object casts a shadow. Was 12.2 levels.
    const auto s = scene::make_demo_scene();
    renderer::RenderSettings settings;
    settings.ao.enabled = false;
    settings.contact.enabled = false;
    auto d = test::make_device(test::backend_under_test());
    renderer::Renderer r(*d);
    r.set_scene(s);
    auto out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = 640, .height = 360, .usage = rhi::kTextureRenderTarget, .name = "output"});
    r.render(renderer::from_scene_camera(s.cameras.at(0), 640.0f / 360.0f, s.bounds_min, s.bounds_max), settings, *out);
    const Image ldr = test::read_image(*d, *out);
    const double mad = neighbour_mad(ldr, 100, 540, 300, 360);
    std::printf("[acne] %s demo ground: neighbour MAD %.3f levels\n", test::backend_under_test().name.c_str(), mad);
    CHECK(mad < 0.5);
    test::require_no_messages(*d, "demo ground");
}

TEST_CASE("defect 2: a blended quad keeps its colour over the sky", "[correctness]") {
    // A black, red-emissive quad of alpha 0.5 in front of a uniform sky: the pixel is
    // 0.5 (red + its small reflection of the sky) + 0.5 sky, for two different skies.
    auto make = [](glm::vec3 sky) {
        scene::Scene s;
        s.name = "blend over sky";
        scene::Material m = material(glm::vec3(0.0f), 0.0f, 1.0f);
        m.base_color_factor.a = 0.5f;
        m.alpha_mode = scene::AlphaMode::Blend;
        m.double_sided = true;
        m.emissive = glm::vec3(1.0f, 0.0f, 0.0f);
        add_instance(s, scene::make_plane({1.0f, 1.0f}), m, glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(1, 0, 0)));
        s.environment = uniform_environment(sky);
        s.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}));
        scene::compute_bounds(s);
        return s;
    };
    constexpr uint32_t kW = 64, kH = 64;
    for (const auto& [name, sky] : {std::pair{"blue", glm::vec3(0.2f, 0.4f, 1.0f)}, std::pair{"orange", glm::vec3(1.0f, 0.5f, 0.1f)}}) {
        const auto s = make(sky);
        const Image hdr = test::render_parity(std::string("blend-over-sky-") + name,
                                              [&](rhi::Device& d) { return render(d, s, clean_settings(), kW, kH).hdr; });
        // Centre: the quad. Corner: sky only.
        const float r = hdr.channel(kW / 2, kH / 2, 0), g = hdr.channel(kW / 2, kH / 2, 1), b = hdr.channel(kW / 2, kH / 2, 2);
        INFO("sky " << sky.r << "," << sky.g << "," << sky.b << ": quad pixel " << r << "," << g << "," << b);
        // Reflection of a uniform sky by a rough black dielectric: at most 10 % of the sky.
        CHECK(r >= 0.5f + 0.5f * sky.r - 0.005f);
        CHECK(r <= 0.5f + 0.5f * sky.r * 1.1f + 0.005f);
        CHECK(g >= 0.5f * sky.g - 0.005f);
        CHECK(g <= 0.5f * sky.g * 1.1f + 0.005f);
        CHECK(b >= 0.5f * sky.b - 0.005f);
        CHECK(b <= 0.5f * sky.b * 1.1f + 0.005f);
        for (int c = 0; c < 3; ++c) CHECK(hdr.channel(1, 1, c) == Approx(sky[c]).epsilon(0.01));
    }
}

TEST_CASE("defect 3: a magnified texture on a finely tessellated plane shows its texels everywhere (level of detail)", "[correctness]") {
    // 32 one-texel stripes (black / white) seen head-on at 4 pixels per texel: the level of
    // detail is -2 everywhere, so the nearest magnification filter returns each texel exactly.
    // Along the 512 triangles' edges, a wrong LOD (Mesa's helper lanes) gave grey.
    scene::Scene s;
    s.name = "lod stripes";
    scene::Image img;
    img.width = img.height = 32;
    img.color_space = scene::ColorSpace::Srgb;
    img.rgba8.resize(32 * 32 * 4);
    for (uint32_t y = 0; y < 32; ++y)
        for (uint32_t x = 0; x < 32; ++x)
            for (int c = 0; c < 4; ++c) img.rgba8[(y * 32 + x) * 4 + c] = c == 3 || x % 2 ? 255 : 0;
    img.source = "stripes";
    s.images.push_back(img);
    s.samplers.push_back(
        {.mag_filter = scene::Filter::Nearest, .min_filter = scene::Filter::Linear, .mip_filter = scene::MipFilter::Linear});
    scene::Material m = material(glm::vec3(1.0f), 0.0f, 1.0f);
    m.base_color.image = 0;
    m.base_color.sampler = 0;
    add_instance(s, scene::make_plane({2.0f, 2.0f}, 16), m, glm::mat4(1.0f));
    const float fov = 0.6f;
    s.cameras.push_back(camera_at({0.0f, 1.0f / std::tan(fov / 2.0f), 0.0f}, {0.0f, 0.0f, 0.0f}, fov));
    scene::compute_bounds(s);
    auto settings = clean_settings();
    settings.debug_mode = renderer::DebugMode::BaseColor;
    constexpr uint32_t kW = 128, kH = 128;
    // Default scene options: anisotropic filtering is on, and must leave a NEAREST magnification
    // filter alone (gpu_scene.cpp).
    const Frame f = render_checked("lod-stripes", s, settings, kW, kH);
    uint64_t checked = 0, wrong = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(camera_of(s, kW, kH), x, y, kW, kH);
            const glm::dvec3 p = r.o + (-r.o.y / r.d.y) * r.d;
            const double u = (p.x + 1.0) / 2.0 * 32.0;                                // make_plane: u along +X over the plane
            if (u < 0.0 || u >= 32.0 || std::abs(u - std::round(u)) < 0.1) continue;  // off the plane / on a texel edge
            const float expected = int(std::floor(u)) % 2 ? 1.0f : 0.0f;
            ++checked;
            if (std::fabs(f.hdr.channel(x, y, 0) - expected) > 0.02f) ++wrong;
        }
    std::printf("[lod] %s: %llu of %llu pixels not their texel's value\n", test::backend_under_test().name.c_str(),
                (unsigned long long)wrong, (unsigned long long)checked);
    CHECK(checked > kW * kH / 2);
    CHECK(wrong == 0);
    if (wrong) dump("lod-stripes", f.hdr);
}

TEST_CASE("defect 4: direct light on spheres equals the glTF specification's BRDF in double precision", "[correctness]") {
    // Dielectric (white), metal (copper) and half-metal spheres lit from behind and above, so
    // much of the visible lit surface is at grazing angles where the diffuse lobe's 1 - F
    // weight matters. Single scattering (the specification's BRDF has no compensation).
    struct Case {
        glm::vec3 base;
        float metallic, roughness;
    };
    const Case cases[] = {
        {glm::vec3(1.0f), 0.0f, 0.5f}, {glm::vec3(0.95f, 0.64f, 0.54f), 1.0f, 0.4f}, {glm::vec3(0.8f, 0.3f, 0.2f), 0.5f, 0.7f}};
    scene::Scene s;
    s.name = "brdf spheres";
    for (int i = 0; i < 3; ++i)
        add_instance(s, scene::make_uv_sphere(0.45f, 128, 64), material(cases[i].base, cases[i].metallic, cases[i].roughness),
                     glm::translate(glm::mat4(1.0f), glm::vec3(float(i) - 1.0f, 0.0f, 0.0f)));
    const glm::vec3 light_dir = glm::normalize(glm::vec3(-1.0f, -0.4f, 0.5f));  // from the right and behind
    const float kLux = 3.0f;
    s.directional_lights.push_back({light_dir, glm::vec3(1.0f), kLux, true});
    s.cameras.push_back(camera_at({0.0f, 0.0f, 6.0f}, {0.0f, 0.0f, 0.0f}, 0.5f));
    scene::compute_bounds(s);
    auto settings = clean_settings();
    settings.shadow.enabled = false;
    settings.multiscatter = false;
    constexpr uint32_t kW = 360, kH = 144;
    const Frame f = render_checked("brdf-spheres", s, settings, kW, kH);
    const glm::dvec3 L = -glm::dvec3(light_dir);
    struct Counts {
        uint64_t checked[3] = {}, off[3] = {};
        double worst[3] = {};
    };
    // The image against the truth seen through `cam` (the truth's own camera, truth.h).
    const auto compare = [&](const Camera& cam) {
        Counts k;
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW; ++x) {
                const Ray r = pixel_ray(cam, x, y, kW, kH);
                for (int i = 0; i < 3; ++i) {
                    const glm::dvec3 c(double(i) - 1.0, 0.0, 0.0);
                    const double t = hit_sphere(r, c, 0.45);
                    if (t < 0.0) continue;
                    const glm::dvec3 N = glm::normalize(r.o + t * r.d - c), V = -r.d;
                    // Away from the silhouette and the terminator, where the tessellated mesh and
                    // the analytic sphere differ by more than the shading under test.
                    if (glm::dot(N, V) < 0.25 || glm::dot(N, L) < 0.1) continue;
                    const glm::dvec3 e = gltf_radiance(glm::dvec3(cases[i].base), cases[i].metallic, cases[i].roughness, N, V, L, kLux);
                    for (uint32_t ch = 0; ch < 3; ++ch) {
                        const double got = f.hdr.channel(x, y, ch);
                        const double err = std::fabs(got - e[ch]) / std::max(e[ch], 0.02);
                        k.worst[i] = std::max(k.worst[i], err);
                        if (err > 0.03) ++k.off[i];
                    }
                    ++k.checked[i];
                }
            }
        return k;
    };
    const Counts k = compare(camera_of(s, kW, kH));
    const uint64_t(&checked)[3] = k.checked;
    const uint64_t(&off)[3] = k.off;
    const double(&worst)[3] = k.worst;
    // The comparison resolves the camera: the same image against a truth whose field of view is
    // 1 % wider (issue 36) is off on the side spheres, so a renderer camera that far from the
    // scene's camera definition fails above.
    const Counts wide = compare(camera_of(s, kW, kH, 1.01));
    std::printf("[brdf] %s against a truth camera with 1 %% more field of view: %llu, %llu, %llu channels off by > 3 %%\n",
                test::backend_under_test().name.c_str(), (unsigned long long)wide.off[0], (unsigned long long)wide.off[1],
                (unsigned long long)wide.off[2]);
    CHECK(wide.off[0] + wide.off[1] + wide.off[2] > 0);
    for (int i = 0; i < 3; ++i) {
        std::printf("[brdf] %s sphere %d (metallic %.1f, roughness %.1f): %llu pixels, %llu channels off by > 3 %%, worst %.4f\n",
                    test::backend_under_test().name.c_str(), i, cases[i].metallic, cases[i].roughness, (unsigned long long)checked[i],
                    (unsigned long long)off[i], worst[i]);
        CHECK(checked[i] > 100);
        CHECK(off[i] == 0);
    }
}

namespace {

// Spheres of roughness 0, 0.25, .. 1 in a uniform radiance-1 environment: white metals (top
// row) and white dielectrics (bottom row). Returns, per sphere, the largest |pixel - 1|.
std::vector<double> furnace_errors(const renderer::RenderSettings& settings, const std::string& tag, std::vector<double>* means = nullptr) {
    scene::Scene s;
    s.name = "white furnace";
    s.environment = uniform_environment(glm::vec3(1.0f));
    for (int row = 0; row < 2; ++row)
        for (int i = 0; i < 5; ++i)
            add_instance(s, scene::make_uv_sphere(0.45f, 96, 48), material(glm::vec3(1.0f), row == 0 ? 1.0f : 0.0f, float(i) / 4.0f),
                         glm::translate(glm::mat4(1.0f), glm::vec3(float(i) - 2.0f, row == 0 ? 0.5f : -0.5f, 0.0f)));
    s.cameras.push_back(camera_at({0.0f, 0.0f, 9.0f}, {0.0f, 0.0f, 0.0f}, 0.45f));
    scene::compute_bounds(s);
    constexpr uint32_t kW = 256, kH = 112;
    // Named tolerance inside a family: the furnace's values sit within a half-float step of 1.
    const Frame f = render_checked(tag, s, settings, kW, kH, {}, 5e-4f);
    std::vector<double> worst(10, 0.0), sum(10, 0.0), n(10, 0.0);
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(camera_of(s, kW, kH), x, y, kW, kH);
            for (int k = 0; k < 10; ++k) {
                const glm::dvec3 c(double(k % 5) - 2.0, k < 5 ? 0.5 : -0.5, 0.0);
                const double t = hit_sphere(r, c, 0.45);
                if (t < 0.0) continue;
                const glm::dvec3 N = glm::normalize(r.o + t * r.d - c);
                if (glm::dot(N, -r.d) < 0.2) continue;  // the silhouette: tessellation, not shading
                for (uint32_t ch = 0; ch < 3; ++ch) {
                    const double v = f.hdr.channel(x, y, ch);
                    worst[k] = std::max(worst[k], std::fabs(v - 1.0));
                    sum[k] += v;
                    n[k] += 1.0;
                }
            }
        }
    if (*std::max_element(worst.begin(), worst.end()) > 0.01) dump(tag, f.hdr);
    if (means)
        for (int k = 0; k < 10; ++k) means->push_back(n[k] > 0 ? sum[k] / n[k] : 0.0);
    return worst;
}

}  // namespace

TEST_CASE("defect 5: spheres in a white furnace return their background within 1 % at every roughness", "[correctness]") {
    auto settings = clean_settings();
    std::vector<double> means;
    const auto worst = furnace_errors(settings, "furnace-render", &means);
    for (int k = 0; k < 10; ++k) {
        std::printf("[furnace] %s %s roughness %.2f: mean %.4f, worst |v - 1| %.4f\n", test::backend_under_test().name.c_str(),
                    k < 5 ? "metal     " : "dielectric", (k % 5) / 4.0, means[k], worst[k]);
        INFO((k < 5 ? "metal" : "dielectric") << " roughness " << (k % 5) / 4.0);
        CHECK(worst[k] <= 0.01);
    }
    // Without the compensation a rough white metal loses energy (single scattering): the test
    // would see it.
    settings.multiscatter = false;
    std::vector<double> single;
    furnace_errors(settings, "furnace-render-single", &single);
    std::printf("[furnace] %s single scattering, metal roughness 1: mean %.4f\n", test::backend_under_test().name.c_str(), single[4]);
    CHECK(single[4] < 0.9);
}

TEST_CASE("defect 6: mirror-smooth metal spheres have no black rims under image light, with AO on", "[correctness]") {
    // Convex spheres under uniform light see the whole sky: visibility is 1 everywhere, so a
    // white mirror returns 1; under the synthetic sky no pixel of a mirror sphere is black.
    for (auto so : {renderer::SpecularOcclusion::Gtso, renderer::SpecularOcclusion::Lagarde}) {
        auto settings = clean_settings();
        settings.ao.enabled = true;
        settings.ao.specular_occlusion = so;
        scene::Scene s;
        s.name = "mirror spheres";
        s.environment = scene::make_synthetic_sky();
        for (int i = 0; i < 3; ++i)
            add_instance(s, scene::make_uv_sphere(0.45f, 96, 48), material(glm::vec3(1.0f, 0.8f - 0.2f * i, 0.6f), 1.0f, 0.0f),
                         glm::translate(glm::mat4(1.0f), glm::vec3(float(i) - 1.0f, 0.0f, 0.0f)));
        s.cameras.push_back(camera_at({0.0f, 0.3f, 5.0f}, {0.0f, 0.0f, 0.0f}, 0.5f));
        scene::compute_bounds(s);
        constexpr uint32_t kW = 192, kH = 80;
        const std::string tag = so == renderer::SpecularOcclusion::Gtso ? "gtso" : "lagarde";
        // Named rule: mirror-sphere silhouettes against a bright sky are where the
        // implementations' coverage differs (a pixel is sphere on one, sky on the other).
        const Frame f = render_checked(
            "mirror-rims-" + tag, s, settings, kW, kH,
            {.channel = 5.0f / 255.0f, .max_fraction = 0.005, .why = "silhouette coverage of mirror spheres against the sky"});
        uint64_t sphere_pixels = 0, black = 0;
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW; ++x) {
                const Ray r = pixel_ray(camera_of(s, kW, kH), x, y, kW, kH);
                for (int i = 0; i < 3; ++i)
                    if (hit_sphere(r, glm::dvec3(double(i) - 1.0, 0.0, 0.0), 0.44) > 0.0) {
                        ++sphere_pixels;
                        if (f.hdr.channel(x, y, 0) + f.hdr.channel(x, y, 1) + f.hdr.channel(x, y, 2) < 1e-3f) ++black;
                    }
            }
        std::printf("[rims] %s %s: %llu black of %llu sphere pixels\n", test::backend_under_test().name.c_str(), tag.c_str(),
                    (unsigned long long)black, (unsigned long long)sphere_pixels);
        CHECK(sphere_pixels > 1000);
        CHECK(black == 0);
        if (black) dump("mirror-rims-" + tag, f.hdr);
    }
    // A lone white mirror sphere in a white furnace, AO on: it sees the whole sky, so every pixel
    // up to the silhouette returns the background; GTAO's estimate may darken it, never to black.
    auto settings = clean_settings();
    settings.ao.enabled = true;
    scene::Scene s;
    s.name = "lone mirror in a furnace";
    s.environment = uniform_environment(glm::vec3(1.0f));
    add_instance(s, scene::make_uv_sphere(0.45f, 96, 48), material(glm::vec3(1.0f), 1.0f, 0.0f), glm::mat4(1.0f));
    s.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}, 0.5f));
    scene::compute_bounds(s);
    constexpr uint32_t kW = 96, kH = 96;
    const Frame f = render_checked("mirror-furnace-ao", s, settings, kW, kH, {}, 5e-4f);
    double lowest = 1e9, sum = 0.0;
    uint64_t n = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x)
            if (hit_sphere(pixel_ray(camera_of(s, kW, kH), x, y, kW, kH), glm::dvec3(0.0), 0.44) > 0.0) {
                const double v = f.hdr.channel(x, y, 0);
                lowest = std::min(lowest, v);
                sum += v;
                ++n;
            }
    std::printf("[rims] %s lone mirror in a furnace with GTAO: %llu pixels, mean %.4f, lowest %.4f\n",
                test::backend_under_test().name.c_str(), (unsigned long long)n, sum / double(n), lowest);
    CHECK(n > 1000);
    CHECK(sum / double(n) >= 0.97);
    CHECK(lowest >= 0.5);
    if (lowest < 0.5) dump("mirror-furnace-ao", f.hdr);
}

TEST_CASE("a uniform environment stays uniform through the bake: every cube and prefiltered texel is its radiance", "[correctness]") {
    // The prefilter is a normalised weighted average, so a constant source must give the same
    // constant at every roughness: the old furnace test bounded the energy from above only, and
    // SwiftShader's zero cube-face borders (rhi_vulkan write_texture) went unseen.
    auto d = test::make_device(test::backend_under_test());
    renderer::ShaderLibrary shaders(*d);
    renderer::IblSettings st;
    st.prefilter_size = 32;
    st.prefilter_samples = 64;
    auto env = renderer::bake_environment(*d, shaders, uniform_environment(glm::vec3(0.5f)), st, {});
    for (auto* t : {env.cube.get(), env.prefiltered.get()})
        for (uint32_t m = 0; m < t->desc().mips; ++m) {
            float lo = 1e9f, hi = -1e9f;
            for (uint32_t f = 0; f < 6; ++f) {
                const Image img = test::read_image(*d, *t, m, f);
                for (uint32_t y = 0; y < img.height; ++y)
                    for (uint32_t x = 0; x < img.width; ++x)
                        for (uint32_t c = 0; c < 3; ++c) lo = std::min(lo, img.channel(x, y, c)), hi = std::max(hi, img.channel(x, y, c));
            }
            std::printf("[bake] %s %s mip %u (%ux%u): %.5f .. %.5f\n", test::backend_under_test().name.c_str(), t->name().c_str(), m,
                        t->width(m), t->height(m), lo, hi);
            INFO(t->name() << " mip " << m);
            CHECK(lo >= 0.5f * 0.999f);
            CHECK(hi <= 0.5f * 1.001f);
        }
    for (int c = 0; c < 3; ++c) CHECK(env.sh[0][c] > 0.0f);
    test::require_no_messages(*d, "uniform bake");
}

TEST_CASE("issue 33: --multiscatter image-only compensates image light only: direct light as with it off, image light as with both",
          "[correctness]") {
    // A white metal of roughness 1. Under a sun alone, image-only must equal off (the
    // compensation leaves direct light); under a uniform sky alone it must equal both (it keeps
    // image light). Each pair renders identical arithmetic, so the images are bit-identical. The
    // default differs from off under the sun: GGX at roughness 1 with F0 = 1 keeps well under 70 %
    // of the energy in one scattering (Kulla and Conty 2017, fig. 2), so the compensation
    // 1 + F0 (1 / E - 1) is above 1.4 wherever the sphere is lit.
    const auto make = [](bool sun) {
        return sphere_under_sun_or_sky(sun ? "white rough metal, sun" : "white rough metal, sky", material(glm::vec3(1.0f), 1.0f, 1.0f),
                                       sun);
    };
    constexpr uint32_t kW = 48, kH = 48;
    auto device = test::make_device(test::backend_under_test());
    const auto hdr = [&](const scene::Scene& s, bool on, bool direct) {
        auto settings = clean_settings();
        settings.shadow.enabled = false;
        settings.multiscatter = on;
        settings.multiscatter_direct = direct;
        return render(*device, s, settings, kW, kH).hdr;
    };
    const scene::Scene sun = make(true), sky = make(false);
    const Image sun_off = hdr(sun, false, false), sun_image = hdr(sun, true, false), sun_both = hdr(sun, true, true);
    CHECK(sun_image.bytes == sun_off.bytes);
    std::vector<double> ratios;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x)
            if (sun_off.channel(x, y, 1) > 0.02f) ratios.push_back(sun_both.channel(x, y, 1) / sun_off.channel(x, y, 1));
    REQUIRE(ratios.size() > kW * kH / 8);
    std::sort(ratios.begin(), ratios.end());
    INFO("lit pixels " << ratios.size() << ", both / off: min " << ratios.front() << ", median " << ratios[ratios.size() / 2]);
    CHECK(ratios[ratios.size() / 2] > 1.4);
    const Image sky_off = hdr(sky, false, false), sky_image = hdr(sky, true, false), sky_both = hdr(sky, true, true);
    CHECK(sky_image.bytes == sky_both.bytes);
    CHECK(sky_image.bytes != sky_off.bytes);
    test::require_no_messages(*device, "multiscatter image-only");
}

TEST_CASE("issue 33: --ibl-fresnel roughness and --iridescence-angle view change only what they name (the Sample Viewer's choices)",
          "[correctness]") {
    // A black dielectric of roughness 0.1 (specular only), and the same with a thin film, each
    // under a uniform sky alone and under a sun alone. --ibl-fresnel roughness replaces f0 by
    // f0 + (0.9 - f0) (1 - N.V)^5 in the image light's split sum: the sky's sphere keeps its
    // centre (N.V = 1: the same f0) and is brighter at the rim; the sun's image is bit-identical.
    // --iridescence-angle view moves the film's angle from each light's V.H to N.V: the sun's
    // filmed sphere changes; the sky's is bit-identical (image light already uses N.V).
    const auto make = [](bool sun, bool film) {
        scene::Material m = material(glm::vec3(0.0f), 0.0f, 0.1f);
        if (film)
            m.ext = {.used = scene::MaterialExtensions::kIridescence,
                     .iridescence = 1.0f,
                     .iridescence_ior = 1.3f,
                     .iridescence_thickness_max = 400.0f};
        return sphere_under_sun_or_sky(std::string(film ? "filmed" : "black") + " dielectric, " + (sun ? "sun" : "sky"), m, sun);
    };
    constexpr uint32_t kW = 48, kH = 48;
    auto device = test::make_device(test::backend_under_test());
    const auto hdr = [&](const scene::Scene& s, bool rough_fresnel, bool view_angle) {
        auto settings = clean_settings();
        settings.shadow.enabled = false;
        settings.ibl_rough_fresnel = rough_fresnel;
        settings.iridescence_view_angle = view_angle;
        // A uniform sky prefilters to itself: a small, cheap bake is exact.
        settings.ibl.prefilter_size = 16;
        settings.ibl.prefilter_samples = 16;
        return render(*device, s, settings, kW, kH).hdr;
    };
    const scene::Scene sky = make(false, false), sun = make(true, false);
    const Image sky_exact = hdr(sky, false, false), sky_rough = hdr(sky, true, false);
    CHECK(hdr(sun, true, false).bytes == hdr(sun, false, false).bytes);
    const float centre_exact = sky_exact.channel(kW / 2, kH / 2, 1), centre_rough = sky_rough.channel(kW / 2, kH / 2, 1);
    INFO("sky, centre: exact " << centre_exact << ", roughness " << centre_rough);
    REQUIRE(centre_exact > 0.0f);
    CHECK(std::abs(centre_rough - centre_exact) <= 1e-3f * centre_exact);
    // Towards the rim (the middle row) the term grows; the corner (sky or background) is untouched.
    float largest = 0.0f;
    for (uint32_t x = 0; x < kW; ++x)
        if (sky_exact.channel(x, kH / 2, 1) > 0.0f)
            largest = std::max(largest, sky_rough.channel(x, kH / 2, 1) / sky_exact.channel(x, kH / 2, 1));
    INFO("sky, largest roughness / exact on the middle row: " << largest);
    CHECK(largest > 1.1f);
    CHECK(sky_rough.channel(0, 0, 1) == sky_exact.channel(0, 0, 1));
    const scene::Scene filmed_sky = make(false, true), filmed_sun = make(true, true);
    CHECK(hdr(filmed_sky, false, true).bytes == hdr(filmed_sky, false, false).bytes);
    CHECK(hdr(filmed_sun, false, true).bytes != hdr(filmed_sun, false, false).bytes);
    test::require_no_messages(*device, "ibl-fresnel, iridescence-angle");
}

TEST_CASE("issue 33: --multiscatter-model fdez-aguera adds Fdez-Aguera's term to the single-scattering split sum", "[correctness]") {
    // Metals of roughness 1 under a uniform sky of 0.5 alone, at the sphere's centre (N.V = 1).
    // With the compensation off the image is the single-scattering split sum S = L (f0 A + B); a
    // white metal gives L E (E = A + B), and with Filament's compensation L itself, so E is their
    // ratio. Fdez-Aguera (2019) adds E_ms F_avg / (1 - F_avg E_ms) of S, E_ms = 1 - E,
    // F_avg = f0 + (1 - f0) / 21: the expected value per channel is computed here from the renders
    // with the compensation off, by that formula. The two models agree for a white metal; under a
    // sun with --multiscatter image-only (no compensation on direct light) the switch changes nothing.
    constexpr uint32_t kW = 48, kH = 48;
    auto device = test::make_device(test::backend_under_test());
    const auto hdr = [&](const scene::Scene& s, bool on, bool fdez, bool direct) {
        auto settings = clean_settings();
        settings.shadow.enabled = false;
        settings.multiscatter = on;
        settings.multiscatter_direct = direct;
        settings.multiscatter_fdez_aguera = fdez;
        settings.ibl.prefilter_size = 16;  // a uniform sky prefilters to itself
        settings.ibl.prefilter_samples = 16;
        return render(*device, s, settings, kW, kH).hdr;
    };
    const glm::vec3 f0(0.8f, 0.45f, 0.25f);
    const scene::Scene white = sphere_under_sun_or_sky("white rough metal, sky", material(glm::vec3(1.0f), 1.0f, 1.0f), false);
    const scene::Scene coloured = sphere_under_sun_or_sky("coloured rough metal, sky", material(f0, 1.0f, 1.0f), false);
    const auto centre = [&](const Image& img, int c) { return double(img.channel(kW / 2, kH / 2, c)); };
    const Image white_off = hdr(white, false, false, true), white_filament = hdr(white, true, false, true);
    const Image white_fdez = hdr(white, true, true, true);
    const double e = centre(white_off, 1) / centre(white_filament, 1);
    INFO("white metal at the centre: off " << centre(white_off, 1) << ", Filament " << centre(white_filament, 1) << ", Fdez-Aguera "
                                           << centre(white_fdez, 1) << "; E = " << e);
    REQUIRE(e > 0.3);
    REQUIRE(e < 0.95);  // roughness 1 loses energy in one scattering: the test's power
    CHECK(std::abs(centre(white_fdez, 1) - centre(white_filament, 1)) <= 3e-3 * centre(white_filament, 1));
    const Image off = hdr(coloured, false, false, true), fdez = hdr(coloured, true, true, true),
                filament = hdr(coloured, true, false, true);
    for (int c = 0; c < 3; ++c) {
        const double ems = 1.0 - e, favg = f0[c] + (1.0 - f0[c]) / 21.0;
        const double expected = centre(off, c) * (1.0 + ems * favg / (1.0 - favg * ems));
        INFO("channel " << c << ": off " << centre(off, c) << ", Fdez-Aguera " << centre(fdez, c) << " (expected " << expected
                        << "), Filament " << centre(filament, c));
        CHECK(std::abs(centre(fdez, c) - expected) <= 3e-3 * expected);
        CHECK(centre(fdez, c) < centre(filament, c));  // darker for a coloured metal
    }
    const scene::Scene sun = sphere_under_sun_or_sky("coloured rough metal, sun", material(f0, 1.0f, 1.0f), true);
    CHECK(hdr(sun, true, true, false).bytes == hdr(sun, true, false, false).bytes);
    test::require_no_messages(*device, "multiscatter-model");
}
