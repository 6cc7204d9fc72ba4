// Issue 17: the path-traced reference's KHR_materials_transmission, _volume and _dispersion
// against analytic answers in double precision: slabs between the camera and a uniform
// emitter, no lights, no environment, so every pixel's radiance is the emitter's times the
// throughput the extension texts give. A thin-walled slab (transmission t, base colour c,
// smooth): t c (1 - F); a volume slab of thickness d (refracting, attenuation colour a at
// distance d_a): (1 - F)^2 tau (1 + F^2 tau^2 + ...) with tau = exp(-sigma d / cos theta_t) and
// sigma = -ln(a) / d_a (the volume text), the internal reflections summed; the same slab with
// KHR_materials_dispersion seen at 60 degrees, where each channel's IOR from the dispersion
// text's Cauchy fit sets its own refraction angle and so its own path length.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "harness.h"
#include "render_scene.h"
#include "truth.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/geometry.h"

using namespace hm;
using namespace hm::test::truth;
using test::Image;

namespace {

constexpr double kEmission = 2.0;
constexpr float kSlabY = 1.0f;  // the slab's centre height; the emitter is the plane y = 0

// The dominant wavelengths the tracer gives its R, G, B channels (docs/material-extensions.md).
constexpr double kLambda[3] = {611.0, 549.0, 464.0};

// KHR_materials_dispersion: n(lambda) = A + B / lambda^2 with B = (n_d - 1) / (V_d (lambda_F^-2
// - lambda_C^-2)) and A = n_d - B / lambda_d^2 (Fraunhofer F, d, C lines), V_d = 20 / dispersion.
double cauchy_ior(double nd, double dispersion, double lambda) {
    if (dispersion <= 0.0) return nd;
    const double lf = 486.13, ld = 587.56, lc = 656.27, vd = 20.0 / dispersion;
    const double B = (nd - 1.0) / (vd * (1.0 / (lf * lf) - 1.0 / (lc * lc))), A = nd - B / (ld * ld);
    return std::max(A + B / (lambda * lambda), 1.0);
}

double schlick_f(double f0, double c) { return f0 + (1.0 - f0) * std::pow(1.0 - c, 5.0); }

struct Slab {
    const char* what;
    scene::Material m;
    bool volume = false;
    double thickness = 0.0;
    glm::vec3 eye;
    // Path vertices after the camera hit: thin-walled, 0 (the emitter is the next vertex); a
    // volume, 3 (the emitter at vertex 2, or 4 after one internal round trip: the truth sums
    // exactly those paths).
    uint32_t bounces = 0;
    uint32_t size = 32, samples = 32;
};

scene::Scene slab_scene(const Slab& slab) {
    scene::Scene s;
    s.name = std::string("transmission slab: ") + slab.what;
    scene::Material emitter = material(glm::vec3(0.0f), 1.0f, 1.0f);  // black metal: f0 = 0, no diffuse
    emitter.emissive = glm::vec3(float(kEmission));
    add_instance(s, scene::make_plane({60.0f, 60.0f}), emitter, glm::mat4(1.0f));
    const glm::mat4 at = glm::translate(glm::mat4(1.0f), {0.0f, kSlabY, 0.0f});
    if (slab.volume)
        add_instance(s, scene::make_box({4.0f, float(slab.thickness) * 0.5f, 4.0f}), slab.m, at);
    else
        add_instance(s, scene::make_plane({8.0f, 8.0f}), slab.m, at);
    s.cameras.push_back(camera_at(slab.eye, {0.0f, kSlabY, 0.0f}, 0.3f));
    scene::compute_bounds(s);
    return s;
}

// What the texts give per pixel and channel: the emitter's radiance times the slab's throughput.
glm::dvec3 slab_truth(const Slab& slab, const Ray& r) {
    const double c = -r.d.y, sin2 = 1.0 - c * c;  // the top's normal is +y
    const double F = schlick_f(0.04, c);          // IOR 1.5; leaving, the text's F uses the outer angle too
    glm::dvec3 out;
    const scene::MaterialExtensions& e = slab.m.ext;
    for (int ch = 0; ch < 3; ++ch) {
        if (!slab.volume) {
            out[ch] = kEmission * e.transmission * slab.m.base_color_factor[ch] * (1.0 - F);
            continue;
        }
        const double n = cauchy_ior(e.ior, e.dispersion, kLambda[ch]);
        const double cos_t = std::sqrt(1.0 - sin2 / (n * n));
        const double sigma = -std::log(double(e.attenuation_color[ch])) / e.attenuation_distance;
        const double tau = std::exp(-sigma * slab.thickness / cos_t);
        // k internal round trips put the emitter at vertex 2 + 2k: those within the bounce limit.
        double series = 0.0;
        for (uint32_t k = 0; 2 + 2 * k <= slab.bounces + 1; ++k) series += std::pow(F * F * tau * tau, double(k));
        out[ch] = kEmission * (1.0 - F) * (1.0 - F) * tau * series;
    }
    return out;
}

renderer::RenderSettings slab_settings() {
    renderer::RenderSettings s = direct_light_only();
    s.multiscatter = false;
    s.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    return s;
}

// Traced on the device under test and the parity device; per channel, the mean over the slab's
// pixels against the mean of the truths (the transmission sample is chosen with probability
// 0.9 per crossing and a dispersive path carries one channel, so single pixels are noisy; the
// means' standard error is printed and the bound is over 3.5 times it).
void check_slab(const Slab& slab, double bound) {
    const scene::Scene s = slab_scene(slab);
    renderer::CameraView cam;
    renderer::ReferenceNoise noise;
    renderer::FrameResult f;
    const Image hdr = test::render_parity(
        std::string("pt-transmission-") + slab.what,
        [&](rhi::Device& d) {
            renderer::Renderer r(d);
            r.set_scene(s, test::small_bake());
            auto out = d.create_texture({.format = rhi::Format::RGBA8_SRGB,
                                         .width = slab.size,
                                         .height = slab.size,
                                         .usage = rhi::kTextureRenderTarget,
                                         .name = "out"});
            cam = test::scene_camera(s, slab.size, slab.size);
            renderer::ReferenceSettings ref;
            ref.samples = slab.samples;
            ref.max_bounces = slab.bounces;
            f = r.render_reference(cam, slab_settings(), ref, *out);
            noise = r.reference_noise();
            return test::read_image(d, *r.hdr());
        },
        1e-4f, {0.05f, 0.05f, "path tracer on an independent implementation: where a float result differs, a path takes another branch"},
        test::StoredReference::None);  // Monte Carlo output, checked against the texts' equations below
    CHECK(test::pass_reason(f, "path_trace").find("variant: material extensions") != std::string::npos);
    CHECK(noise.rejected == 0);
    const Camera truth_cam = camera_of(s, slab.size, slab.size);  // the truth's own camera (truth.h)
    glm::dvec3 got(0.0), want(0.0), got2(0.0);
    uint64_t n = 0;
    const double top = kSlabY + slab.thickness * 0.5;
    for (uint32_t y = 0; y < slab.size; ++y)
        for (uint32_t x = 0; x < slab.size; ++x) {
            const Ray r = pixel_ray(truth_cam, x, y, slab.size, slab.size);
            const double t = (top - r.o.y) / r.d.y;
            const glm::dvec3 p = r.o + t * r.d;
            if (t <= 0.0 || std::abs(p.x) > 2.5 || std::abs(p.z) > 2.5) continue;
            const glm::dvec3 v(hdr.channel(x, y, 0), hdr.channel(x, y, 1), hdr.channel(x, y, 2));
            got += v;
            got2 += v * v;
            want += slab_truth(slab, r);
            ++n;
        }
    REQUIRE(n > slab.size * slab.size / 2);
    got /= double(n);
    want /= double(n);
    for (int ch = 0; ch < 3; ++ch) {
        // Standard error of the mean from the pixels' spread (each pixel: 64 samples).
        const double se = std::sqrt(std::max(0.0, got2[ch] / double(n) - got[ch] * got[ch]) / double(n));
        std::printf("[pt-transmission] %s %s channel %d: traced mean %.5f, texts %.5f (%+.2f %%), standard error %.2f %%\n",
                    test::backend_under_test().name.c_str(), slab.what, ch, got[ch], want[ch], 100.0 * (got[ch] / want[ch] - 1.0),
                    100.0 * se / want[ch]);
        CHECK(got[ch] == Approx(want[ch]).epsilon(bound));
    }
}

scene::Material glass(glm::vec3 base, float transmission) {
    scene::Material m = material(base, 0.0f, 0.0f);
    m.ext.used = scene::MaterialExtensions::kTransmission;
    m.ext.transmission = transmission;
    return m;
}

}  // namespace

TEST_CASE("path tracer: a thin-walled transmissive slab passes t x base colour x (1 - F) of the emitter behind it",
          "[path-trace][material-ext][correctness]") {
    Slab slab{"thin", glass(glm::vec3(0.9f, 0.6f, 0.3f), 0.8f)};
    slab.eye = {0.0f, 5.0f, 0.0f};
    check_slab(slab, 0.01);
}

TEST_CASE("path tracer: a volume slab attenuates by exp(-sigma d / cos theta_t) with sigma = -ln(colour) / distance",
          "[path-trace][material-ext][correctness]") {
    Slab slab{"volume", glass(glm::vec3(1.0f), 1.0f), true, 0.5};
    slab.bounces = 3;
    slab.m.ext.used |= scene::MaterialExtensions::kVolume;
    slab.m.ext.thickness = 0.5f;
    slab.m.ext.attenuation_color = glm::vec3(0.3f, 0.6f, 0.9f);
    slab.m.ext.attenuation_distance = 0.4f;
    slab.eye = {0.0f, 5.0f, 0.0f};
    check_slab(slab, 0.01);
}

TEST_CASE("path tracer: a dispersive volume slab at 60 degrees gives each channel the path length of its own IOR",
          "[path-trace][material-ext][correctness]") {
    Slab slab{"dispersion", glass(glm::vec3(1.0f), 1.0f), true, 0.5};
    slab.bounces = 3;
    slab.size = 48;
    slab.samples = 64;
    slab.m.ext.used |= scene::MaterialExtensions::kVolume | scene::MaterialExtensions::kDispersion;
    slab.m.ext.thickness = 0.5f;
    slab.m.ext.attenuation_color = glm::vec3(0.2f);
    slab.m.ext.attenuation_distance = 0.3f;
    slab.m.ext.dispersion = 5.0f;  // Abbe number 4: exaggerated, so the channels differ by ~10 %
    const float top = kSlabY + 0.25f;
    slab.eye = {0.0f, top + 4.0f * 0.5f, 4.0f * 0.8660254f};
    // Without dispersion the channels would be equal: the truth's red and blue differ by more
    // than the bound, so a tracer that ignored the wavelength would fail.
    const Ray centre{glm::dvec3(slab.eye), glm::normalize(glm::dvec3(0.0, top, 0.0) - glm::dvec3(slab.eye))};
    const glm::dvec3 t = slab_truth(slab, centre);
    std::printf("[pt-transmission] dispersion truth at the centre: %.5f %.5f %.5f\n", t.r, t.g, t.b);
    CHECK(t.b / t.r > 1.06);
    check_slab(slab, 0.02);
}
