// Image-based lighting: the split-sum LUT against an independent double-precision integration,
// the white furnace (energy per roughness), environment scenes identical on both backends,
// scenes without an environment allocating nothing for IBL, and the bake cache.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "render_scene.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/geometry.h"

using namespace hm;
using test::Image;

namespace {

// Split-sum DFG in double precision, written independently of the shader: stratified
// uniform-in-(phi, cos theta_h^2-inverse-CDF) samples of the GGX half vector, the
// height-correlated Smith G2 of Heitz 2014 (not the visibility form), Schlick Fresnel split.
std::pair<double, double> dfg_reference(double NdotV, double roughness, int n) {
    const double r = std::clamp(roughness, 0.045, 1.0);  // the renderer's documented clamp
    const double a = r * r, a2 = a * a;
    NdotV = std::max(NdotV, 1e-4);
    const double vx = std::sqrt(1.0 - NdotV * NdotV), vz = NdotV;
    auto lambda = [&](double c) { return 0.5 * (-1.0 + std::sqrt(1.0 + a2 * (1.0 - c * c) / (c * c))); };
    double A = 0, B = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const double u = (i + 0.5) / n, w = (j + 0.5) / n;
            const double phi = 2.0 * M_PI * u;
            const double ct = std::sqrt((1.0 - w) / (1.0 + (a2 - 1.0) * w)), st = std::sqrt(1.0 - ct * ct);
            const double hx = st * std::cos(phi), hz = ct;  // V has no y component: H.y drops out
            const double VdotH = vx * hx + vz * hz;
            const double lz = 2.0 * VdotH * hz - vz;
            if (lz <= 0.0 || VdotH <= 0.0) continue;
            const double G2 = 1.0 / (1.0 + lambda(NdotV) + lambda(lz));
            // estimator of f cos / pdf for D-sampling: G2 VdotH / (NdotV NdotH)
            const double g = G2 * VdotH / (NdotV * hz);
            const double fc = std::pow(1.0 - VdotH, 5.0);
            A += g * (1.0 - fc);
            B += g * fc;
        }
    return {A / (n * n), B / (n * n)};
}

std::vector<glm::vec2> read_lut(rhi::Device& d, const rhi::Texture& lut) {
    const auto bytes = d.read_texture(lut);
    std::vector<glm::vec2> out(size_t(lut.width()) * lut.height());
    for (size_t i = 0; i < out.size(); ++i) {
        uint16_t h[2];
        std::memcpy(h, bytes.data() + 4 * i, 4);
        out[i] = {rhi::half_to_float(h[0]), rhi::half_to_float(h[1])};
    }
    return out;
}

renderer::RenderSettings fast_settings() {
    renderer::RenderSettings s;
    s.shadow.resolution = 256;
    s.shadow.cascades = 2;
    s.ibl.lut_size = 32;
    s.ibl.lut_samples = 128;
    return s;
}

constexpr uint32_t kW = 160, kH = 96;

test::Frame render(rhi::Device& d, const scene::Scene& s, const renderer::RenderSettings& settings) {
    return test::render_frame(d, s, settings, kW, kH, test::small_bake());
}

// Metallic spheres with f0 = 1 (white base colour, metallic 1), roughness 0 .. 1, no lights.
scene::Scene furnace_scene() {
    scene::Scene s;
    s.name = "white furnace";
    s.environment = scene::make_synthetic_sky(1.0f);
    scene::Primitive sphere = scene::make_uv_sphere(0.45f, 48, 24);
    for (int i = 0; i < 5; ++i) {
        scene::Material m;
        m.name = "f0=1 roughness " + std::to_string(i);
        m.metallic = 1.0f;
        m.roughness = float(i) / 4.0f;
        s.materials.push_back(m);
        scene::Primitive p = sphere;
        p.material = i;
        s.meshes.push_back({m.name, {p}});
        s.instances.push_back({i, glm::translate(glm::mat4(1.0f), glm::vec3(float(i) - 2.0f, 0.0f, 0.0f))});
    }
    scene::Camera cam;
    cam.name = "front";
    cam.yfov = 0.5f;
    cam.znear = 0.1f;
    cam.world = glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 7.0f));
    s.cameras.push_back(cam);
    scene::compute_bounds(s);
    return s;
}

}  // namespace

TEST_CASE("split-sum BRDF LUT matches a double-precision integration", "[ibl]") {
    auto d = test::make_device(test::backend_under_test());
    renderer::Renderer r(*d);
    auto s = scene::make_demo_scene();
    s.environment = scene::make_synthetic_sky();
    r.set_scene(s, test::small_bake());
    auto out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = 16, .height = 16, .usage = rhi::kTextureRenderTarget, .name = "output"});
    renderer::RenderSettings settings;  // default LUT: 64 x 64, 512 samples
    r.render(renderer::frame_bounds(s.bounds_min, s.bounds_max, 1.0f), settings, *out);
    REQUIRE(r.brdf_lut());
    const auto lut = read_lut(*d, *r.brdf_lut());
    const uint32_t n = r.brdf_lut()->width();
    double worst = 0, sum = 0;
    int count = 0;
    for (uint32_t y = 0; y < n; y += 3)
        for (uint32_t x = 0; x < n; x += 3) {
            const auto [A, B] = dfg_reference(double(x) / (n - 1), double(y) / (n - 1), 96);  // texels edge to edge
            const glm::vec2 g = lut[size_t(y) * n + x];
            const double e = std::max(std::abs(g.x - A), std::abs(g.y - B));
            worst = std::max(worst, e);
            sum += e;
            ++count;
        }
    std::printf("[lut] %s: %ux%u, max |error| %.5f, mean %.5f vs double-precision reference\n", test::backend_under_test().name.c_str(), n,
                n, worst, sum / count);
    // 512 Hammersley samples against 96^2 stratified samples, stored as half floats: the
    // error budget is Monte Carlo noise, largest at grazing NdotV and high roughness, plus
    // half-float rounding (measured 0.020 max, 0.003 mean on lavapipe and llvmpipe).
    CHECK(worst < 0.03);
    CHECK(sum / count < 0.004);
    test::require_no_messages(*d, "lut");
}

TEST_CASE("white furnace: energy per roughness, never above 1", "[ibl]") {
    auto d = test::make_device(test::backend_under_test());
    renderer::Renderer r(*d);
    const auto s = furnace_scene();
    r.set_scene(s, test::small_bake());
    auto out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "output"});
    auto settings = fast_settings();
    settings.ibl = renderer::IblSettings{};  // the shipping LUT
    settings.ao.enabled = false;             // the furnace measures the BRDF alone
    r.render(renderer::from_scene_camera(s.cameras[0], float(kW) / kH, s.bounds_min, s.bounds_max), settings, *out);
    const auto lut = read_lut(*d, *r.brdf_lut());
    const uint32_t n = r.brdf_lut()->width();
    // Directional albedo for f0 = 1 is A + B; its cosine-weighted hemispherical average is the
    // energy a furnace returns. 1 - that is the single-scattering energy loss.
    double previous_loss = -1;
    std::printf("[furnace] roughness | energy loss (f0 = 1, single scattering)\n");
    for (uint32_t y = 0; y < n; ++y) {
        double e = 0;
        for (uint32_t x = 0; x < n; ++x) {
            const glm::vec2 g = lut[size_t(y) * n + x];
            CHECK(g.x + g.y <= 1.0 + 0.01);  // energy conservation, up to noise and half rounding
            // Trapezoid rule over NdotV = x / (n - 1) (texels edge to edge).
            e += (g.x + g.y) * 2.0 * (double(x) / (n - 1)) / (n - 1) * (x == 0 || x == n - 1 ? 0.5 : 1.0);
        }
        const double loss = 1.0 - e;
        if (y % 8 == 0 || y == n - 1) std::printf("[furnace] %.3f | %.4f\n", double(y) / (n - 1), loss);
        if (y == 0) CHECK(loss < 0.03);
        CHECK(loss > previous_loss - 0.005);  // rougher loses more
        previous_loss = loss;
    }
    CHECK(previous_loss < 0.7);
    // The rendered spheres never reflect more than the uniform white environment sends.
    const Image hdr = test::read_image(*d, *r.hdr());
    float brightest = 0;
    for (uint32_t y = 0; y < hdr.height; ++y)
        for (uint32_t x = 0; x < hdr.width; ++x) brightest = std::max(brightest, hdr.channel(x, y, 0));
    CHECK(brightest <= 1.0f + 2e-3f);  // half-float rounding of 1.0 and prefilter averaging
    test::require_no_messages(*d, "furnace");
}

TEST_CASE("environment scene with IBL renders identically on both backends", "[ibl]") {
    auto s = scene::make_demo_scene();
    s.environment = scene::make_synthetic_sky();
    test::Frame mine;
    test::render_parity(
        "ibl-demo",
        [&](rhi::Device& d) {
            mine = render(d, s, fast_settings());
            return mine.hdr;
        },
        0.0f, test::demo_scene_rule("ibl-demo"));
    bool skybox = false;
    for (const auto& p : mine.result.passes) skybox |= p.name == "skybox" && p.ran;
    CHECK(skybox);
    auto furnace = fast_settings();
    furnace.ao.enabled = false;  // the furnace measures the BRDF alone
    // Named tolerance: in the uniform furnace every prefiltered value sits within an ulp of 1.0,
    // where a last-bit difference somewhere in the specular IBL path flips the half-float
    // rounding of ~20 pixels by one half-float ulp (4.9e-4). The source is not isolated yet
    // (the same path is bit-identical in the demo scene above); the bound is that one ulp.
    test::render_parity(
        "ibl-furnace", [&](rhi::Device& d) { return render(d, furnace_scene(), furnace).hdr; }, 5e-4f);
    for (auto mode : {renderer::DebugMode::DiffuseOnly, renderer::DebugMode::SpecularOnly, renderer::DebugMode::SpecularOcclusion}) {
        auto settings = fast_settings();
        settings.debug_mode = mode;
        const std::string name = std::string("ibl-") + renderer::to_string(mode);
        test::render_parity(
            name, [&](rhi::Device& d) { return render(d, s, settings).ldr; }, 0.0f, test::demo_scene_rule(name));
    }
}

TEST_CASE("a scene without an environment bakes and binds nothing for IBL, the BRDF LUT only for lit frames", "[ibl]") {
    auto d = test::make_device(test::backend_under_test());
    renderer::Renderer r(*d);
    const auto s = scene::make_demo_scene();
    r.set_scene(s);
    auto out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = 32, .height = 32, .usage = rhi::kTextureRenderTarget, .name = "output"});
    const auto frame = r.render(renderer::frame_bounds(s.bounds_min, s.bounds_max, 1.0f), fast_settings(), *out);
    CHECK(r.environment() == nullptr);
    for (const auto& p : frame.passes)
        if (p.name == "skybox") CHECK_FALSE(p.ran);
    // The split-sum LUT is the multiple-scattering compensation of direct light too (issue 14,
    // defect 5), so a lit frame has it; a view that shows no light does not.
    CHECK(r.brdf_lut() != nullptr);
    renderer::Renderer unlit(*d);
    unlit.set_scene(s);
    auto settings = fast_settings();
    settings.debug_mode = renderer::DebugMode::BaseColor;
    unlit.render(renderer::frame_bounds(s.bounds_min, s.bounds_max, 1.0f), settings, *out);
    CHECK(unlit.brdf_lut() == nullptr);
}

TEST_CASE("environment bakes are cached on disk by content", "[ibl]") {
    const test::TempDir cache("ibl-cache");
    const auto& dir = cache.path();
    auto d = test::make_device(test::backend_under_test());
    renderer::ShaderLibrary shaders(*d);
    const auto env = scene::make_synthetic_sky();
    const auto opts = test::small_bake();
    auto first = renderer::bake_environment(*d, shaders, env, opts.ibl, dir);
    CHECK_FALSE(first.from_cache);
    auto second = renderer::bake_environment(*d, shaders, env, opts.ibl, dir);
    CHECK(second.from_cache);
    for (uint32_t m = 0; m < first.prefiltered_mips; ++m)
        for (uint32_t f = 0; f < 6; ++f) CHECK(d->read_texture(*first.prefiltered, m, f) == d->read_texture(*second.prefiltered, m, f));
    auto changed = env;
    changed.equirect.rgba32f[0] += 1.0f;  // other content: other key
    CHECK_FALSE(renderer::bake_environment(*d, shaders, changed, opts.ibl, dir).from_cache);
    std::printf("[ibl] bake %.1f ms, cached load %.1f ms (%s)\n", first.bake_ms, second.bake_ms, test::backend_under_test().name.c_str());
    test::require_no_messages(*d, "cache");
}

// Issue 32: a scene with no lights is lit by the built-in neutral environment. The truth is the
// environment's own irradiance, integrated here in double over its texels: E(n) = sum L max(0,
// n.w) dOmega. For the normals straight up and straight down it needs only each texel's
// elevation (row 0 = up, scene.h), so no azimuth convention enters. A rough white-ish
// dielectric sphere is seen from above and from below; in the diffuse-only view the centre
// pixel is albedo * (1 - F) * E(n) / pi, and (1 - F) is the same at normal incidence in both.
TEST_CASE("the built-in neutral environment lights a light-less scene by its irradiance and is not seen", "[ibl]") {
    const scene::Environment env = scene::make_neutral_environment();
    CHECK_FALSE(env.visible);
    const auto& img = env.equirect;
    double e_up = 0, e_down = 0;
    const double pi = 3.14159265358979323846, dphi = 2 * pi / img.width, dtheta = pi / img.height;
    for (uint32_t y = 0; y < img.height; ++y) {
        const double el = pi / 2 - pi * (y + 0.5) / img.height;
        const double d_omega = std::cos(el) * dphi * dtheta;
        for (uint32_t x = 0; x < img.width; ++x) {
            const double L = img.rgba32f[(size_t(y) * img.width + x) * 4];
            CHECK(img.rgba32f[(size_t(y) * img.width + x) * 4 + 1] == float(L));  // colourless
            (el > 0 ? e_up : e_down) += L * std::abs(std::sin(el)) * d_omega;
        }
    }
    INFO("irradiance up " << e_up << ", down " << e_down);
    REQUIRE(e_up > 2.0 * e_down);  // the room is lit from above

    auto d = test::make_device(test::backend_under_test());
    const float albedo = 0.8f;
    auto centre = [&](bool from_above, test::Frame* keep) {
        scene::Scene s;
        s.name = "neutral";
        scene::Material m;
        m.name = "rough white";
        m.base_color_factor = glm::vec4(albedo, albedo, albedo, 1.0f);
        m.metallic = 0.0f;
        m.roughness = 1.0f;
        s.materials.push_back(m);
        scene::Primitive p = scene::make_uv_sphere(0.5f, 48, 24);
        p.material = 0;
        s.meshes.push_back({m.name, {p}});
        s.instances.push_back({0, glm::mat4(1.0f)});
        s.environment = env;
        scene::Camera cam;
        cam.name = from_above ? "above" : "below";
        cam.yfov = 0.5f;
        cam.znear = 0.1f;
        cam.world = glm::translate(glm::mat4(1.0f), glm::vec3(0, from_above ? 5.0f : -5.0f, 0)) *
                    glm::rotate(glm::mat4(1.0f), from_above ? -glm::half_pi<float>() : glm::half_pi<float>(), glm::vec3(1, 0, 0));
        s.cameras.push_back(cam);
        scene::compute_bounds(s);
        auto settings = fast_settings();
        settings.ao.enabled = false;
        settings.debug_mode = renderer::DebugMode::DiffuseOnly;
        const test::Frame f = render(*d, s, settings);
        double sum = 0;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) sum += f.hdr.channel(kW / 2 + dx, kH / 2 + dy, 0);
        if (keep) *keep = f;
        return sum / 9.0;
    };
    test::Frame above;
    const double up = centre(true, &above), down = centre(false, nullptr);
    INFO("raster: up " << up << ", down " << down << "; truth albedo E / pi: up " << albedo * e_up / pi << ", down "
                       << albedo * e_down / pi);
    // (1 - F) at normal incidence is 0.96 for f0 = 0.04. The raster's irradiance is order-2
    // spherical harmonics, which ring below bright panels: measured on every device, the up
    // value is 0.968 of albedo E / pi and the dim down value 0.815, an error of 0.031 there,
    // 2 % of the up value. Bounds: up within [0.92, 1.0], down within 3 % of the up value.
    const double truth_up = albedo * e_up / pi, truth_down = albedo * e_down / pi;
    CHECK(up / truth_up > 0.92);
    CHECK(up / truth_up < 1.0);
    CHECK(std::abs(down - 0.96 * truth_down) < 0.03 * truth_up);
    CHECK(down > 0.0);
    // Not seen: the skybox does not run, and the corner shows the background colour.
    CHECK_FALSE(test::pass_ran(above.result, "skybox"));
    CHECK(test::pass_reason(above.result, "skybox").find("built-in neutral environment") != std::string::npos);
    CHECK(above.hdr.channel(0, 0, 0) == Approx(fast_settings().background.r).epsilon(1e-3));
    test::require_no_messages(*d, "neutral environment");
}
