// Issue 32: KHR_materials_diffuse_transmission in the forward pass and the path-traced reference,
// on every backend, against the extension text's equations in double precision. Two thin quads
// facing the camera: one with specularFactor 0 (no Fresnel: the text's mix alone), one with the
// core dielectric's Fresnel. Lit from behind by a directional light of illuminance E at angle
// theta, the front's radiance is the diffuse BTDF's E cos(theta) x colour x factor / pi (x 1 - F
// at the mirrored light's half vector with the Fresnel); lit from the front, the diffuse
// reflection keeps 1 - factor of its share; under uniform light L_e from every side the
// Lambertian lobes give ((1 - factor) base + factor colour) L_e. Factor 0 renders the material's
// pixels exactly, and a back-lit quad does not shadow itself.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "material_ext_truth.h"
#include "render_scene.h"
#include "truth.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/geometry.h"

using namespace hm;
using test::Image;
using namespace hm::test::truth;
namespace mx = hm::test::matext;
using X = scene::MaterialExtensions;

namespace {

constexpr uint32_t kW = 96, kH = 48;
constexpr float kLux = 3.0f;

struct Quad {
    const char* what;
    scene::Material m;
    glm::dvec3 center;
};

struct Sheets {
    scene::Scene scene;
    std::vector<Quad> quads;
};

// The two quads at z = 0 facing +Z, the camera at z = 3; `factor` their
// diffuseTransmissionFactor (and whether the extension is on at all: `bit`).
Sheets sheets(float factor, bool bit, glm::vec3 light_travel, bool shadows = false) {
    Sheets t;
    t.scene.name = "diffuse transmission sheets";
    scene::Material bare = material(glm::vec3(0.2f, 0.5f, 0.3f), 0.0f, 0.5f);
    bare.ext.used = X::kSpecular | (bit ? X::kDiffuseTransmission : 0u);
    bare.ext.specular = 0.0f;  // f0 = f90 = 0: no Fresnel, the text's mix alone
    bare.ext.diffuse_transmission = factor;
    bare.ext.diffuse_transmission_color = glm::vec3(1.0f, 0.6f, 0.2f);
    scene::Material fresnel = material(glm::vec3(0.7f, 0.3f, 0.6f), 0.0f, 0.5f);
    fresnel.ext.used = bit ? X::kDiffuseTransmission : 0u;
    fresnel.ext.diffuse_transmission = factor;
    fresnel.ext.diffuse_transmission_color = glm::vec3(0.9f, 0.8f, 0.4f);
    // Double-sided, as leaves are: the shadow map then holds the sheet itself.
    bare.double_sided = fresnel.double_sided = true;
    t.quads = {{"no Fresnel", bare, {-0.6, 0.0, 0.0}}, {"Fresnel", fresnel, {0.6, 0.0, 0.0}}};
    for (const Quad& q : t.quads)
        add_instance(
            t.scene, scene::make_plane({0.9f, 0.9f}), q.m,
            glm::translate(glm::mat4(1.0f), glm::vec3(q.center)) * glm::rotate(glm::mat4(1.0f), glm::half_pi<float>(), glm::vec3(1, 0, 0)));
    t.scene.directional_lights.push_back({glm::normalize(light_travel), glm::vec3(1.0f), kLux, shadows});
    t.scene.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}, 0.5f));
    scene::compute_bounds(t.scene);
    return t;
}

renderer::RenderSettings settings_for() {
    renderer::RenderSettings s = direct_light_only();
    s.multiscatter = false;
    s.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    return s;
}

// The text's dielectric_brdf with the diffuse transmission (N = +Z, the light `travel`): the
// base mix(diffuse_brdf(base), diffuse_btdf(colour), factor) under fresnel_mix with the
// specular GGX layer. Behind: the BTDF, its Fresnel at H_T = normalize(V - 2 (N.L) N + L).
glm::dvec3 expected(const scene::Material& m, glm::dvec3 V, glm::dvec3 travel) {
    const glm::dvec3 N(0, 0, 1), L = -glm::normalize(travel);
    const double NdotL = glm::dot(N, L), NdotV = glm::dot(N, V);
    const double dt = (m.ext.used & X::kDiffuseTransmission) ? m.ext.diffuse_transmission : 0.0;
    const bool spec = (m.ext.used & X::kSpecular) != 0u;
    const double f0 = spec ? 0.04 * m.ext.specular : 0.04, f90 = spec ? m.ext.specular : 1.0;
    glm::dvec3 out(0.0);
    if (NdotL < 0.0) {
        const glm::dvec3 Ht = glm::normalize(V - 2.0 * NdotL * N + L);
        const double F = f0 + (f90 - f0) * mx::schlick_w(glm::dot(V, Ht));
        for (int c = 0; c < 3; ++c) out[c] = kLux * -NdotL * m.ext.diffuse_transmission_color[c] * dt * (1.0 - F) / mx::kPi;
        return out;
    }
    const glm::dvec3 H = glm::normalize(V + L);
    const double a = mx::ggx_alpha(m.roughness), F = f0 + (f90 - f0) * mx::schlick_w(glm::dot(V, H));
    const double specular = F * mx::ggx_D(glm::dot(N, H), a) * mx::ggx_V(NdotV, NdotL, a);
    for (int c = 0; c < 3; ++c) out[c] = kLux * NdotL * ((1.0 - dt) * (1.0 - F) * m.base_color_factor[c] / mx::kPi + specular);
    return out;
}

// Pixels whose ray meets a quad at least 0.05 inside its edge: each channel against `truth`
// (relative, floor 0.02). Returns the worst relative error.
template <class Truth>
double check_quads(const char* what, const Sheets& t, const Image& hdr, double bound, const Truth& truth) {
    const Camera camera = camera_of(t.scene, kW, kH);
    double worst_all = 0.0;
    for (const Quad& q : t.quads) {
        uint64_t checked = 0, off = 0;
        double worst = 0.0;
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW; ++x) {
                const Ray r = pixel_ray(camera, x, y, kW, kH);
                const double s = -r.o.z / r.d.z;
                const glm::dvec3 p = r.o + s * r.d - q.center;
                if (std::fabs(p.x) > 0.4 || std::fabs(p.y) > 0.4) continue;
                const glm::dvec3 ex = truth(q.m, -r.d);
                for (uint32_t c = 0; c < 3; ++c) {
                    const double err = std::fabs(hdr.channel(x, y, c) - ex[c]) / std::max(ex[c], 0.02);
                    worst = std::max(worst, err);
                    if (err > bound) ++off;
                }
                ++checked;
            }
        std::printf("[diffuse-transmission] %s %s %s: %llu pixels, %llu channels off by > %.1f %%, worst %.5f\n", what,
                    test::backend_under_test().name.c_str(), q.what, (unsigned long long)checked, (unsigned long long)off, bound * 100.0,
                    worst);
        CHECK(checked > 200);
        CHECK(off == 0);
        worst_all = std::max(worst_all, worst);
    }
    return worst_all;
}

const glm::vec3 kFromBehind(0.4f, 0.3f, 1.0f);    // travels toward +Z: lights the quads' backs
const glm::vec3 kFromFront(-0.3f, -0.2f, -1.0f);  // from the camera's side

// One Renderer per case (its pipelines are compiled once; SwiftShader's JIT is most of a case's
// time): a raster frame of `s`, and the path-traced reference (direct light only: max_bounces 0).
struct Views {
    rhi::Device& d;
    renderer::Renderer r{d};
    std::unique_ptr<rhi::Texture> out =
        d.create_texture({.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "out"});

    explicit Views(rhi::Device& device) : d(device) {}
    Image raster(const scene::Scene& s, const renderer::RenderSettings& settings, renderer::FrameResult* result = nullptr) {
        r.set_scene(s, test::small_bake());
        const renderer::FrameResult f = r.render(test::scene_camera(s, kW, kH), settings, *out);
        if (result) *result = f;
        return test::read_image(d, *r.hdr());
    }
    Image trace(const scene::Scene& s, const renderer::RenderSettings& settings, uint32_t samples,
                renderer::FrameResult* result = nullptr) {
        r.set_scene(s, test::small_bake());
        renderer::ReferenceSettings ref;
        ref.samples = samples;
        ref.max_bounces = 0;
        const renderer::FrameResult f = r.render_reference(test::scene_camera(s, kW, kH), settings, ref, *out);
        if (result) *result = f;
        return test::read_image(d, *r.hdr());
    }
};

// The textured sheets lit from behind and their truth (issue 32): diffuseTransmissionTexture's A
// of 153 / 255 under factor 1 and diffuseTransmissionColorTexture's sRGB texel (255, 128, 64)
// under the colour factor; the truth is the factor-only material with those products.
struct TexturedSheets {
    Sheets textured, truth;
};
TexturedSheets textured_sheets() {
    TexturedSheets t{sheets(1.0f, true, kFromBehind), sheets(1.0f, true, kFromBehind)};
    auto texel = [](std::vector<uint8_t> rgba, scene::ColorSpace cs, const char* what) {
        scene::Image i;
        i.width = i.height = 1;
        i.rgba8 = std::move(rgba);
        i.color_space = cs;
        i.source = what;
        return i;
    };
    t.textured.scene.images = {texel({0, 0, 0, 153}, scene::ColorSpace::Linear, "diffuse transmission texel"),
                               texel({255, 128, 64, 255}, scene::ColorSpace::Srgb, "diffuse transmission colour texel")};
    const auto srgb = [](double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); };
    const glm::dvec3 colour_texel(srgb(1.0), srgb(128.0 / 255.0), srgb(64.0 / 255.0));
    for (size_t i = 0; i < t.textured.scene.materials.size(); ++i) {
        scene::MaterialExtensions& e = t.textured.scene.materials[i].ext;
        e.diffuse_transmission_tex.image = 0;
        e.diffuse_transmission_color_tex.image = 1;
        scene::MaterialExtensions& te = t.truth.quads[i].m.ext;
        te.diffuse_transmission = float(153.0 / 255.0);
        te.diffuse_transmission_color = glm::vec3(glm::dvec3(te.diffuse_transmission_color) * colour_texel);
    }
    return t;
}

}  // namespace

TEST_CASE("diffuse transmission: lit from behind E cos x colour x factor / pi, from the front 1 - factor of the diffuse, factor 0 exact",
          "[correctness][material-ext][diffuse-transmission]") {
    const Sheets back = sheets(0.6f, true, kFromBehind);
    renderer::FrameResult fr;
    const Image hdr = test::render_parity(
        "diffuse-transmission-back",
        [&](rhi::Device& d) {
            Views v(d);
            return v.raster(back.scene, settings_for(), &fr);
        },
        0.0f, {}, test::StoredReference::None);  // numbers checked against their own truth below
    CHECK(test::pass_reason(fr, "forward").find("material extensions (specular, diffuse transmission)") != std::string::npos);
    CHECK_FALSE(test::pass_ran(fr, "transmission_copy"));  // diffuse transmission needs no copy of the scene behind
    const auto truth_back = [](const scene::Material& m, glm::dvec3 V) { return expected(m, V, kFromBehind); };
    // The "no Fresnel" quad is exactly E cos colour factor / pi: only the RGBA16F target rounds.
    check_quads("lit from behind", back, hdr, 0.005, truth_back);

    auto d = test::make_device(test::backend_under_test());
    Views v(*d);
    const Sheets front = sheets(0.6f, true, kFromFront);
    check_quads("lit from the front", front, v.raster(front.scene, settings_for()), 0.01,
                [](const scene::Material& m, glm::dvec3 V) { return expected(m, V, kFromFront); });

    // The same back light casting shadows: the sheet does not shadow itself (the receiver is
    // pushed to the light's side), so the image keeps its values.
    renderer::RenderSettings shadowed = settings_for();
    shadowed.shadow.enabled = true;
    const Sheets back_shadowed = sheets(0.6f, true, kFromBehind, true);
    renderer::FrameResult fs;
    const Image hs = v.raster(back_shadowed.scene, shadowed, &fs);
    CHECK(test::pass_ran(fs, "shadow"));
    check_quads("lit from behind, shadow-casting light", back_shadowed, hs, 0.005, truth_back);

    // Factor 0, lit from both sides, with shadows and uniform ambient light: the extension's bit
    // set with factor 0 (and a colour) against the same material without it, through the same
    // variant: pixel for pixel.
    renderer::RenderSettings s = shadowed;
    s.ambient = glm::vec3(0.3f, 0.2f, 0.1f);
    auto both_sides = [](Sheets t) {
        t.scene.directional_lights.push_back({glm::normalize(kFromFront), glm::vec3(1.0f, 0.9f, 0.8f), 2.0f, true});
        return t;
    };
    renderer::FrameResult fa, fb;
    const Image a = v.raster(both_sides(sheets(0.0f, true, kFromBehind, true)).scene, s, &fa);
    const Image b = v.raster(both_sides(sheets(0.0f, false, kFromBehind, true)).scene, s, &fb);
    CHECK(test::pass_reason(fa, "forward").find("diffuse transmission") != std::string::npos);
    CHECK(test::pass_reason(fb, "forward").find("diffuse transmission") == std::string::npos);
    const frontend::Comparison c = frontend::compare(a, b);
    std::printf("[diffuse-transmission] factor 0 %s: %s\n", test::backend_under_test().name.c_str(), c.summary().c_str());
    CHECK(c.changed_pixels == 0);

    // The textures multiply the factors (forward_ext_tex.frag, set 3): textured_sheets().
    const auto [textured, truth] = textured_sheets();
    renderer::FrameResult ft;
    const Image ht = v.raster(textured.scene, settings_for(), &ft);
    CHECK(test::pass_reason(ft, "forward").find("set 3: diffuseTransmissionTexture, diffuseTransmissionColorTexture") != std::string::npos);
    check_quads("textured, lit from behind", truth, ht, 0.01, truth_back);
    test::require_no_messages(*d, "diffuse transmission");
}

TEST_CASE("diffuse transmission: the path tracer's sheets lit from behind and in uniform light equal the text and the raster",
          "[material-ext][diffuse-transmission][path-trace]") {
    auto d = test::make_device(test::backend_under_test());
    Views v(*d);
    // One delta light and no environment: next-event estimation through the BTDF is the whole
    // estimate, so every sample of a pixel is the text's value at its jittered point.
    const Sheets back = sheets(0.6f, true, kFromBehind);
    renderer::FrameResult pt;
    const Image traced = v.trace(back.scene, settings_for(), 4, &pt);
    CHECK(test::pass_reason(pt, "path_trace").find("variant: material extensions") != std::string::npos);
    const double worst_pt = check_quads("path tracer, lit from behind", back, traced, 0.01,
                                        [](const scene::Material& m, glm::dvec3 V) { return expected(m, V, kFromBehind); });
    const Image raster = v.raster(back.scene, settings_for());
    // Raster against the tracer inside the quads (their edges are box-filtered in the tracer only).
    const Camera camera = camera_of(back.scene, kW, kH);
    double worst = 0.0;
    uint64_t n = 0;
    for (const Quad& q : back.quads)
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW; ++x) {
                const Ray r = pixel_ray(camera, x, y, kW, kH);
                const glm::dvec3 p = r.o + (-r.o.z / r.d.z) * r.d - q.center;
                if (std::fabs(p.x) > 0.4 || std::fabs(p.y) > 0.4) continue;
                for (uint32_t c = 0; c < 3; ++c) {
                    const double a = raster.channel(x, y, c), b = traced.channel(x, y, c);
                    worst = std::max(worst, std::fabs(a - b) / std::max(b, 0.02));
                }
                ++n;
            }
    std::printf(
        "[diffuse-transmission] raster vs path tracer %s: %llu pixels, worst relative difference %.5f (tracer against the text: %.5f)\n",
        test::backend_under_test().name.c_str(), (unsigned long long)n, worst, worst_pt);
    CHECK(n > 400);
    CHECK(worst < 0.01);

    // Its two textures, sampled from the tracer's texel buffer (issue 32): the factor-only truth
    // of their products, as for the raster above.
    const auto [tex, tex_truth] = textured_sheets();
    check_quads("path tracer, textured, lit from behind", tex_truth, v.trace(tex.scene, settings_for(), 4), 0.01,
                [](const scene::Material& m, glm::dvec3 V) { return expected(m, V, kFromBehind); });

    // Ambient light L_e = 1 and no lights: the Lambertian BRDF and BTDF each integrate to their
    // colour over their hemisphere. The "no Fresnel" quad (specularFactor 0) has no other term.
    Sheets t = sheets(0.6f, true, kFromBehind);
    t.scene.directional_lights.clear();
    t.quads.resize(1);
    renderer::RenderSettings s = settings_for();
    s.ambient = glm::vec3(1.0f);
    const auto truth = [](const scene::Material& m, glm::dvec3) {
        const double dt = m.ext.diffuse_transmission;
        glm::dvec3 out;
        for (int c = 0; c < 3; ++c) out[c] = (1.0 - dt) * m.base_color_factor[c] + dt * m.ext.diffuse_transmission_color[c];
        return out;
    };
    check_quads("uniform light, raster", t, v.raster(t.scene, s), 0.005, truth);
    // The tracer samples the BTDF's cosine lobe behind the surface; 64 samples: the mean over
    // the quad against the truth within 1.5 % (its standard error is printed).
    const Image hdr = v.trace(t.scene, s, 64);
    glm::dvec3 got(0.0), got2(0.0);
    n = 0;
    for (uint32_t y = 0; y < kH; ++y)
        for (uint32_t x = 0; x < kW; ++x) {
            const Ray r = pixel_ray(camera, x, y, kW, kH);
            const glm::dvec3 p = r.o + (-r.o.z / r.d.z) * r.d - t.quads[0].center;
            if (std::fabs(p.x) > 0.4 || std::fabs(p.y) > 0.4) continue;
            const glm::dvec3 px(hdr.channel(x, y, 0), hdr.channel(x, y, 1), hdr.channel(x, y, 2));
            got += px;
            got2 += px * px;
            ++n;
        }
    REQUIRE(n > 200);
    got /= double(n);
    const glm::dvec3 want = truth(t.quads[0].m, {});
    for (int c = 0; c < 3; ++c) {
        const double se = std::sqrt(std::max(0.0, got2[c] / double(n) - got[c] * got[c]) / double(n));
        std::printf(
            "[diffuse-transmission] uniform light, path tracer %s channel %d: mean %.5f, text %.5f (%+.2f %%), standard error %.2f %%\n",
            test::backend_under_test().name.c_str(), c, got[c], want[c], 100.0 * (got[c] / want[c] - 1.0), 100.0 * se / want[c]);
        CHECK(got[c] == Approx(want[c]).epsilon(0.015));
    }
    test::require_no_messages(*d, "diffuse transmission, path tracer");
}
