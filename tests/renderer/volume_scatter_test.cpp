// Issue 32: KHR_materials_volume_scatter against the extension's text in double precision.
// The path tracer: a slab of scattering medium (index-matched, no Fresnel: IOR 1 and
// specularFactor 0, so the boundary only lets light in and out) seen straight down by an
// orthographic camera in a uniform environment of radiance Le. With the bounce limit at one
// scattering event, every pixel is exactly
//   Le [exp(-sigma_t d) + rho_ss int_0^d sigma_t exp(-sigma_t s) int_{-1}^{1} 2 pi p_HG(mu)
//        exp(-sigma_t l(s, mu)) dmu ds],
// l the distance to the slab's face along the scattered direction, p_HG the text's
// Henyey-Greenstein phase function, rho_ss the text's mapping from the multi-scatter albedo
// and sigma_t = -ln(attenuationColor) / attenuationDistance (the volume text). With
// multi-scatter albedo 1 (rho_ss = 1) and many bounces the medium absorbs nothing and every
// pixel is Le (the furnace: scattering moves light, never adds or removes it).
// The raster: the documented approximation (docs/material-extensions.md) per pixel.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "render_scene.h"
#include "truth.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/geometry.h"

using namespace hm;
using namespace hm::test::truth;
using test::Image;
using X = scene::MaterialExtensions;

namespace {

constexpr double kLe = 0.75;    // the environment's radiance
constexpr double kDepth = 1.0;  // the slab's thickness (world units)
constexpr float kSlabY = 1.0f;  // the slab's centre height
constexpr uint32_t kSize = 24;  // image side (pixels)

// The text: rho_ss = 1 - (4.09712 + 4.20863 rho_ms - sqrt(9.59217 + 41.6808 rho_ms + 17.7126 rho_ms^2))^2.
double single_scatter_albedo(double ms) {
    const double r = 4.09712 + 4.20863 * ms - std::sqrt(9.59217 + 41.6808 * ms + 17.7126 * ms * ms);
    return 1.0 - r * r;
}

// The text's phase function, integrated over the azimuth: 2 pi p(mu), mu the cosine between
// the travel directions before and after (v = -before, so v.l = -mu).
double hg_azimuthal(double g, double mu) { return 0.5 * (1.0 - g * g) / std::pow(1.0 + g * g - 2.0 * g * mu, 1.5); }

// Le x (no scattering + exactly one scattering event) for one channel, by midpoint quadrature.
double once_scattered(double sigma, double rho, double g) {
    constexpr int kS = 400, kMu = 4000;
    double sum = 0.0;
    for (int i = 0; i < kS; ++i) {
        const double s = (i + 0.5) * kDepth / kS;
        double inner = 0.0;
        for (int j = 0; j < kMu; ++j) {
            const double mu = -1.0 + (j + 0.5) * 2.0 / kMu;
            const double l = mu > 0.0 ? (kDepth - s) / mu : s / -mu;
            inner += hg_azimuthal(g, mu) * std::exp(-sigma * l) * (2.0 / kMu);
        }
        sum += sigma * std::exp(-sigma * s) * inner * (kDepth / kS);
    }
    return kLe * (std::exp(-sigma * kDepth) + rho * sum);
}

// A 1 x 1 sRGB image of one texel, and its linear value (the sRGB transfer function).
scene::Image srgb_texel(std::array<uint8_t, 3> c) {
    scene::Image i;
    i.width = i.height = 1;
    i.rgba8 = {c[0], c[1], c[2], 255};
    i.color_space = scene::ColorSpace::Srgb;
    i.source = "multiscatter texel";
    return i;
}
double srgb_to_linear(uint8_t b) {
    const double c = b / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// An index-matched slab: transmission 1, IOR 1, specularFactor 0 (no Fresnel at all), smooth.
scene::Material medium(glm::vec3 attenuation, glm::vec3 multiscatter, float g) {
    scene::Material m = material(glm::vec3(1.0f), 0.0f, 0.0f);
    m.ext.used = X::kIor | X::kSpecular | X::kTransmission | X::kVolume | X::kVolumeScatter;
    m.ext.ior = 1.0f;
    m.ext.specular = 0.0f;
    m.ext.transmission = 1.0f;
    m.ext.thickness = float(kDepth);
    m.ext.attenuation_color = attenuation;
    m.ext.attenuation_distance = 1.0f;
    m.ext.multiscatter_color = multiscatter;
    m.ext.scatter_anisotropy = g;
    return m;
}

scene::Scene slab_scene(const scene::Material& m, const char* what) {
    scene::Scene s;
    s.name = std::string("scattering slab: ") + what;
    add_instance(s, scene::make_box({20.0f, float(kDepth) * 0.5f, 20.0f}), m, glm::translate(glm::mat4(1.0f), {0.0f, kSlabY, 0.0f}));
    s.environment = uniform_environment(glm::vec3(float(kLe)));
    scene::Camera c = camera_at({0.0f, kSlabY + 4.0f, 0.0f}, {0.0f, kSlabY, 0.0f});
    c.perspective = false;
    c.xmag = c.ymag = 1.0f;
    c.zfar = 50.0f;
    s.cameras = {c};
    scene::compute_bounds(s);
    return s;
}

// The traced image's per-channel mean over all pixels (every pixel sees the slab's middle) and
// its standard error from the pixels' spread.
void traced_mean(const scene::Scene& s, const char* what, uint32_t samples, uint32_t bounces, glm::dvec3& mean, glm::dvec3& se) {
    renderer::ReferenceNoise noise;
    renderer::FrameResult f;
    const Image hdr = test::render_parity(
        std::string("pt-volume-scatter-") + what,
        [&](rhi::Device& d) {
            renderer::Renderer r(d);
            r.set_scene(s, test::small_bake());
            auto out = d.create_texture(
                {.format = rhi::Format::RGBA8_SRGB, .width = kSize, .height = kSize, .usage = rhi::kTextureRenderTarget, .name = "out"});
            const renderer::CameraView cam = test::scene_camera(s, kSize, kSize);
            renderer::ReferenceSettings ref;
            ref.samples = samples;
            ref.max_bounces = bounces;
            renderer::RenderSettings rs = direct_light_only();
            rs.multiscatter = false;
            f = r.render_reference(cam, rs, ref, *out);
            noise = r.reference_noise();
            return test::read_image(d, *r.hdr());
        },
        1e-4f, {0.05f, 0.05f, "path tracer on an independent implementation: where a float result differs, a path takes another branch"},
        test::StoredReference::None);  // Monte Carlo output, checked against the text's integrals
    CHECK(test::pass_reason(f, "path_trace").find("variant: material extensions") != std::string::npos);
    CHECK(noise.rejected == 0);
    glm::dvec3 sum(0.0), sq(0.0);
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x) {
            const glm::dvec3 v(hdr.channel(x, y, 0), hdr.channel(x, y, 1), hdr.channel(x, y, 2));
            sum += v;
            sq += v * v;
        }
    const double n = double(kSize * kSize);
    mean = sum / n;
    for (int c = 0; c < 3; ++c) se[c] = std::sqrt(std::max(0.0, sq[c] / n - mean[c] * mean[c]) / n);
}

}  // namespace

TEST_CASE("path tracer: light scattered once in a KHR_materials_volume_scatter slab equals the text's single-scattering integral",
          "[path-trace][material-ext][volume-scatter][correctness]") {
    const glm::vec3 attenuation(0.2f, 0.45f, 0.7f), multiscatter(0.9f, 0.6f, 0.3f);
    constexpr float kG = 0.6f;
    const scene::Material m = medium(attenuation, multiscatter, kG);
    glm::dvec3 want, isotropic, absorbing;
    for (int c = 0; c < 3; ++c) {
        const double sigma = -std::log(double(attenuation[c])), rho = single_scatter_albedo(multiscatter[c]);
        want[c] = once_scattered(sigma, rho, kG);
        isotropic[c] = once_scattered(sigma, rho, 0.0);
        absorbing[c] = kLe * std::exp(-sigma * kDepth);  // KHR_materials_volume alone
    }
    glm::dvec3 got, se;
    // Bounce limit 2: camera -> top face (0) -> a scattering event (1) -> a face (2) -> sky.
    traced_mean(slab_scene(m, "once"), "once", 128, 2, got, se);
    for (int c = 0; c < 3; ++c) {
        std::printf(
            "[volume-scatter] %s once-scattered channel %d: traced %.5f, text %.5f (%+.2f %%, standard error %.2f %%); "
            "g = 0 would be %.5f, no scattering %.5f\n",
            test::backend_under_test().name.c_str(), c, got[c], want[c], 100.0 * (got[c] / want[c] - 1.0), 100.0 * se[c] / want[c],
            isotropic[c], absorbing[c]);
        CHECK(got[c] == Approx(want[c]).epsilon(0.015));  // ~4 standard errors at 128 samples
        // The bound separates the text from a tracer that ignored scattering or the anisotropy.
        CHECK(std::fabs(absorbing[c] / want[c] - 1.0) > 0.15);
    }
    CHECK(std::fabs(isotropic.g / want.g - 1.0) > 0.05);

    // multiscatterColorTexture (the path tracer's texel buffer): the text's factor x texel.
    const std::array<uint8_t, 3> texel{255, 200, 120};
    scene::Material tm = medium(attenuation, glm::vec3(0.9f, 0.75f, 0.7f), kG);
    tm.ext.multiscatter_color_tex.image = 0;
    scene::Scene ts = slab_scene(tm, "textured");
    ts.images = {srgb_texel(texel)};
    traced_mean(ts, "textured", 128, 2, got, se);
    for (int c = 0; c < 3; ++c) {
        const double sigma = -std::log(double(attenuation[c]));
        const double ms = double(tm.ext.multiscatter_color[c]) * srgb_to_linear(texel[size_t(c)]);
        const double w = once_scattered(sigma, single_scatter_albedo(ms), kG);
        std::printf("[volume-scatter] %s textured channel %d: traced %.5f, text %.5f (%+.2f %%)\n", test::backend_under_test().name.c_str(),
                    c, got[c], w, 100.0 * (got[c] / w - 1.0));
        CHECK(got[c] == Approx(w).epsilon(0.015));
    }
}

TEST_CASE("path tracer: a non-absorbing KHR_materials_volume_scatter slab (multi-scatter albedo 1) returns the uniform environment",
          "[path-trace][material-ext][volume-scatter][correctness]") {
    const scene::Material m = medium(glm::vec3(0.2f, 0.45f, 0.7f), glm::vec3(1.0f), -0.4f);
    glm::dvec3 got, se;
    traced_mean(slab_scene(m, "furnace"), "furnace", 128, 64, got, se);
    for (int c = 0; c < 3; ++c) {
        std::printf("[volume-scatter] %s furnace channel %d: traced %.5f, environment %.5f (%+.2f %%, standard error %.2f %%)\n",
                    test::backend_under_test().name.c_str(), c, got[c], kLe, 100.0 * (got[c] / kLe - 1.0), 100.0 * se[c] / kLe);
        CHECK(got[c] == Approx(kLe).epsilon(0.015));
    }
}

TEST_CASE("raster: a KHR_materials_volume_scatter quad adds the multi-scatter albedo's share 1 - T of the light, as documented",
          "[material-ext][volume-scatter][transmission][correctness]") {
    // A volume quad (index-matched, no Fresnel, thickness 0.5) before an unlit background, one
    // light from the camera's side and a constant ambient: per pixel
    //   background T + rho_ms (1 - T) (E |N.L| / pi + ambient),  T = attenuationColor^(0.5 / distance).
    constexpr uint32_t kW = 64, kH = 48;
    constexpr double kLux = 2.0, kAmbient = 0.3;
    const glm::vec3 background(0.2f, 0.6f, 0.9f);
    scene::Scene s;
    s.name = "scattering quad";
    scene::Material wall = material(background, 0.0f, 1.0f);
    wall.ext.used = X::kUnlit;
    const glm::mat4 face_z = glm::rotate(glm::mat4(1.0f), glm::half_pi<float>(), glm::vec3(1, 0, 0));  // make_plane faces +Y
    add_instance(s, scene::make_plane({6.0f, 4.0f}), wall, glm::translate(glm::mat4(1.0f), {0.0f, 0.0f, -1.0f}) * face_z);
    scene::Material m = medium(glm::vec3(0.3f, 0.6f, 0.9f), glm::vec3(0.8f, 0.5f, 0.2f), 0.3f);
    m.ext.thickness = 0.5f;
    add_instance(s, scene::make_plane({0.9f, 0.9f}), m, face_z);
    // The light comes from the camera's side at 30 degrees: E |N.L| differs from E.
    s.directional_lights.push_back({glm::normalize(glm::vec3(0.5f, 0.0f, -0.8660254f)), glm::vec3(1.0f), float(kLux), false});
    s.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}, 0.5f));
    scene::compute_bounds(s);
    renderer::RenderSettings rs = direct_light_only();
    rs.multiscatter = false;
    rs.ambient = glm::vec3(float(kAmbient));
    test::Frame f;
    const Image hdr = test::render_parity(
        "volume-scatter-raster",
        [&](rhi::Device& d) {
            f = test::render_frame(d, s, rs, kW, kH, test::small_bake());
            return f.hdr;
        },
        1e-3f, {}, test::StoredReference::None);  // checked against the documented equation below
    const Camera cam = camera_of(s, kW, kH);
    uint64_t checked = 0, off = 0;
    double worst = 0.0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(cam, x, y, kW, kH);
            const glm::dvec3 p = r.o + (-r.o.z / r.d.z) * r.d;
            if (std::fabs(p.x) > 0.4 || std::fabs(p.y) > 0.4) continue;
            const double cos_l = 0.8660254;
            for (int c = 0; c < 3; ++c) {
                const double T = std::pow(double(m.ext.attenuation_color[c]), 0.5 / double(m.ext.attenuation_distance));
                const double want = background[c] * T + m.ext.multiscatter_color[c] * (1.0 - T) * (kLux * cos_l / kPi + kAmbient);
                const double err = std::fabs(hdr.channel(x, y, uint32_t(c)) - want) / want;
                worst = std::max(worst, err);
                if (err > 0.01) ++off;
            }
            ++checked;
        }
    std::printf("[volume-scatter] raster %s: %llu pixels, %llu channels off by > 1 %%, worst %.5f\n",
                test::backend_under_test().name.c_str(), (unsigned long long)checked, (unsigned long long)off, worst);
    CHECK(checked > 150);
    CHECK(off == 0);

    // multiscatterColorTexture (set 3 of forward_transmission_tex.frag): the text's factor x texel.
    const std::array<uint8_t, 3> texel{255, 160, 64};
    scene::Scene ts = s;
    ts.images = {srgb_texel(texel)};
    ts.materials[1].ext.multiscatter_color_tex.image = 0;
    auto d = test::make_device(test::backend_under_test());
    const test::Frame tf = test::render_frame(*d, ts, rs, kW, kH, test::small_bake());
    CHECK(test::pass_reason(tf.result, "forward").find("multiscatterColorTexture") != std::string::npos);
    uint64_t tex_off = 0, tex_checked = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(cam, x, y, kW, kH);
            const glm::dvec3 p = r.o + (-r.o.z / r.d.z) * r.d;
            if (std::fabs(p.x) > 0.4 || std::fabs(p.y) > 0.4) continue;
            for (int c = 0; c < 3; ++c) {
                const double T = std::pow(double(m.ext.attenuation_color[c]), 0.5 / double(m.ext.attenuation_distance));
                const double ms = double(m.ext.multiscatter_color[c]) * srgb_to_linear(texel[size_t(c)]);
                const double want = background[c] * T + ms * (1.0 - T) * (kLux * 0.8660254 / kPi + kAmbient);
                if (std::fabs(tf.hdr.channel(x, y, uint32_t(c)) - want) / want > 0.01) ++tex_off;
            }
            ++tex_checked;
        }
    std::printf("[volume-scatter] raster %s textured: %llu pixels, %llu channels off by > 1 %%\n", test::backend_under_test().name.c_str(),
                (unsigned long long)tex_checked, (unsigned long long)tex_off);
    CHECK(tex_checked > 150);
    CHECK(tex_off == 0);
    test::require_no_messages(*d, "volume scatter, textured");
}

// KHR_materials_volume entered through KHR_materials_diffuse_transmission (issue 32; the
// diffuse-transmission text's pairing for thick translucent bodies): the slab with diffuse
// transmission 1, no Fresnel (IOR 1, specularFactor 0) and attenuation sigma = -ln(c) / 1. The
// top face's BTDF sends straight up L = int_{lower hemisphere} L_in cos / pi, and L_in from the
// bottom face (itself the BTDF of the uniform environment below: Le) is attenuated along
// d / mu (Beer-Lambert), so every pixel is Le 2 int_0^1 mu exp(-sigma d / mu) dmu = 2 Le E3(sigma d),
// integrated here in double. Without the volume the slab would return Le.
TEST_CASE("path tracer: a KHR_materials_volume slab entered through diffuse transmission attenuates as 2 Le E3(sigma d)",
          "[path-trace][material-ext][volume-scatter][correctness]") {
    const glm::vec3 attenuation(0.2f, 0.45f, 0.7f);
    scene::Material m = material(glm::vec3(1.0f), 0.0f, 0.0f);
    m.ext.used = X::kIor | X::kSpecular | X::kDiffuseTransmission | X::kVolume;
    m.ext.ior = 1.0f;
    m.ext.specular = 0.0f;
    m.ext.diffuse_transmission = 1.0f;
    m.ext.diffuse_transmission_color = glm::vec3(1.0f);
    m.ext.thickness = float(kDepth);
    m.ext.attenuation_color = attenuation;
    m.ext.attenuation_distance = 1.0f;
    glm::dvec3 got, se;
    // Camera -> top face (0) -> bottom face from inside (1) -> sky.
    traced_mean(slab_scene(m, "diffuse entry"), "diffuse-entry", 64, 2, got, se);
    for (int c = 0; c < 3; ++c) {
        const double tau = -std::log(double(attenuation[c])) * kDepth;
        constexpr int kMu = 200000;
        double e3 = 0.0;  // int_0^1 mu exp(-tau / mu) dmu, midpoint rule
        for (int j = 0; j < kMu; ++j) {
            const double mu = (j + 0.5) / kMu;
            e3 += mu * std::exp(-tau / mu) / kMu;
        }
        const double want = kLe * 2.0 * e3;
        std::printf("[volume-diffuse-entry] %s channel %d: traced %.5f, text %.5f (%+.2f %%, standard error %.2f %%); no volume %.5f\n",
                    test::backend_under_test().name.c_str(), c, got[c], want, 100.0 * (got[c] / want - 1.0), 100.0 * se[c] / want, kLe);
        CHECK(got[c] == Approx(want).epsilon(0.015));  // ~3 standard errors at 64 samples
        CHECK(std::fabs(kLe / want - 1.0) > 0.3);      // the bound separates it from an unattenuated slab
    }
}
