// Issue 17 (materials): spheres of KHR_materials_ior + _specular, _clearcoat, _sheen and _unlit
// under one directional light, rendered on every backend (parity rule), each pixel compared
// with the extensions' equations in double precision (tests/support/material_ext_truth.h); and
// a scene without extensions builds no extension variant and allocates no extension buffer.
#include <catch2/catch.hpp>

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

namespace {

// Only direct light: no AO, no contact shadows, no ambient, no shadows, single scattering.
renderer::RenderSettings direct_only() {
    renderer::RenderSettings s = direct_light_only();
    s.multiscatter = false;
    return s;
}

// The sheen albedo E(mu) of one roughness, tabulated from the quadrature (64 steps, linear).
struct AlbedoCurve {
    std::vector<double> e;
    explicit AlbedoCurve(double r) {
        for (int i = 0; i <= 64; ++i) e.push_back(mx::sheen_albedo(i / 64.0, r));
    }
    double operator()(double mu) const {
        const double p = std::clamp(mu, 0.0, 1.0) * 64.0;
        const int i = std::min(int(p), 63);
        return e[size_t(i)] + (e[size_t(i) + 1] - e[size_t(i)]) * (p - i);
    }
};

struct ExtCase {
    const char* what;
    scene::Material m;
};

// The specification's layered BRDF times NdotL and lux (glTF Appendix B base, then sheen,
// then clearcoat on top; the clearcoat normal is `Nc`, by default the surface normal).
glm::dvec3 ext_radiance(const scene::Material& m, glm::dvec3 N, glm::dvec3 V, glm::dvec3 L, double lux, const AlbedoCurve* sheen_e,
                        const glm::dvec3* Nc = nullptr) {
    const double NdotL = glm::dot(N, L), NdotV = glm::dot(N, V);
    const glm::dvec3 base(m.base_color_factor);
    if (m.ext.used & scene::MaterialExtensions::kUnlit) return base;
    if (NdotL <= 0.0 || NdotV <= 0.0) return glm::dvec3(0.0);
    const glm::dvec3 H = glm::normalize(L + V);
    const double NdotH = glm::dot(N, H), VdotH = glm::dot(V, H), w = mx::schlick_w(VdotH);
    const double a = mx::ggx_alpha(m.roughness), DV = mx::ggx_D(NdotH, a) * mx::ggx_V(NdotV, NdotL, a);
    const scene::MaterialExtensions& e = m.ext;
    const bool spec = e.used & (scene::MaterialExtensions::kIor | scene::MaterialExtensions::kSpecular);
    glm::dvec3 f0d, Fd, out;
    for (int c = 0; c < 3; ++c) {
        f0d[c] = spec ? std::min(mx::ior_f0(e.ior) * double(e.specular_color[c]), 1.0) * e.specular : 0.04;
        const double f90 = spec ? double(e.specular) : 1.0;
        Fd[c] = f0d[c] + (f90 - f0d[c]) * w;
    }
    const double Fd_max = std::max({Fd.x, Fd.y, Fd.z});
    for (int c = 0; c < 3; ++c) {
        const double dielectric = (1.0 - Fd_max) * base[c] / mx::kPi + Fd[c] * DV;
        const double metal = (base[c] + (1.0 - base[c]) * w) * DV;
        out[c] = (1.0 - m.metallic) * dielectric + m.metallic * metal;
    }
    if (e.used & scene::MaterialExtensions::kSheen) {
        const double ag = mx::sheen_alpha(e.sheen_roughness), mc = std::max({e.sheen_color.x, e.sheen_color.y, e.sheen_color.z});
        const double scale = std::min(1.0 - mc * (*sheen_e)(NdotV), 1.0 - mc * (*sheen_e)(NdotL));
        out = out * scale + glm::dvec3(e.sheen_color) * (mx::charlie_D(NdotH, ag) * mx::charlie_V(NdotV, NdotL, ag));
    }
    if (e.used & scene::MaterialExtensions::kClearcoat) {
        // The coat's own dot products and cosine (the text's clearcoat_brdf with its normal).
        const glm::dvec3 C = Nc ? *Nc : N;
        const double CdotV = std::max(glm::dot(C, V), 1e-4), CdotL = glm::dot(C, L), CdotH = std::clamp(glm::dot(C, H), 0.0, 1.0);
        const double wc = e.clearcoat * (0.04 + 0.96 * mx::schlick_w(CdotV));
        const double ac = mx::ggx_alpha(e.clearcoat_roughness);
        const double coat = CdotL > 0.0 ? wc * mx::ggx_D(CdotH, ac) * mx::ggx_V(CdotV, CdotL, ac) * CdotL : 0.0;
        return (out * ((1.0 - wc) * NdotL) + glm::dvec3(coat)) * lux;
    }
    return out * (lux * NdotL);
}

struct ExtScene {
    std::vector<ExtCase> cases;
    scene::Scene scene;
    glm::vec3 light_dir;
    float lux = 3.0f;
};

// Four spheres (IOR + specular; clearcoat over a half-metal; sheen; unlit), one light from
// the left, above and behind, so the coat and the sheen meet grazing angles.
ExtScene ext_scene() {
    using X = scene::MaterialExtensions;
    ExtScene e;
    e.cases.resize(4);
    e.cases[0] = {"ior + specular", material(glm::vec3(0.8f, 0.3f, 0.2f), 0.0f, 0.4f)};
    e.cases[0].m.ext = {.used = X::kIor | X::kSpecular, .ior = 1.8f, .specular = 0.7f, .specular_color = glm::vec3(1.0f, 0.6f, 1.4f)};
    e.cases[1] = {"clearcoat", material(glm::vec3(0.2f, 0.4f, 0.8f), 0.5f, 0.6f)};
    e.cases[1].m.ext = {.used = X::kClearcoat, .clearcoat = 1.0f, .clearcoat_roughness = 0.15f};
    e.cases[2] = {"sheen", material(glm::vec3(0.3f, 0.1f, 0.1f), 0.0f, 0.8f)};
    e.cases[2].m.ext = {.used = X::kSheen, .sheen_color = glm::vec3(0.9f, 0.7f, 0.5f), .sheen_roughness = 0.5f};
    e.cases[3] = {"unlit", material(glm::vec3(0.25f, 0.5f, 0.75f), 0.0f, 0.5f)};
    e.cases[3].m.ext = {.used = X::kUnlit};
    e.scene.name = "material extension spheres";
    for (int i = 0; i < 4; ++i)
        add_instance(e.scene, scene::make_uv_sphere(0.45f, 96, 48), e.cases[size_t(i)].m,
                     glm::translate(glm::mat4(1.0f), glm::vec3(float(i) - 1.5f, 0.0f, 0.0f)));
    e.light_dir = glm::normalize(glm::vec3(-1.0f, -0.6f, -0.8f));
    e.scene.directional_lights.push_back({e.light_dir, glm::vec3(1.0f), e.lux, false});
    e.scene.cameras.push_back(camera_at({0.0f, 0.0f, 7.0f}, {0.0f, 0.0f, 0.0f}, 0.45f));
    scene::compute_bounds(e.scene);
    return e;
}

// Every sphere's pixels (away from the silhouette and the terminator, where the tessellated
// mesh and the analytic sphere differ more than the shading under test) against the truth;
// `bound[i]`: the largest relative error (floor 0.02 absolute) of sphere i.
void check_spheres(const char* what, const ExtScene& e, const Image& hdr, const renderer::CameraView& camera, uint32_t w, uint32_t h,
                   const double bound[4]) {
    const AlbedoCurve sheen_e(e.cases[2].m.ext.sheen_roughness);
    const glm::dvec3 L = -glm::dvec3(e.light_dir);
    for (int i = 0; i < 4; ++i) {
        uint64_t checked = 0, off = 0;
        double worst = 0.0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const Ray r = pixel_ray(camera, x, y, w, h);
                const glm::dvec3 c(double(i) - 1.5, 0.0, 0.0);
                const double t = hit_sphere(r, c, 0.45);
                if (t < 0.0) continue;
                const glm::dvec3 N = glm::normalize(r.o + t * r.d - c), V = -r.d;
                if (glm::dot(N, V) < 0.3 || (i != 3 && glm::dot(N, L) < 0.1)) continue;
                const glm::dvec3 ex = ext_radiance(e.cases[size_t(i)].m, N, V, L, e.lux, &sheen_e);
                for (uint32_t ch = 0; ch < 3; ++ch) {
                    const double err = std::fabs(hdr.channel(x, y, ch) - ex[ch]) / std::max(ex[ch], 0.02);
                    worst = std::max(worst, err);
                    if (err > bound[i]) ++off;
                }
                ++checked;
            }
        std::printf("[material-ext] %s %s %s: %llu pixels, %llu channels off by > %.0f %%, worst %.4f\n", what,
                    test::backend_under_test().name.c_str(), e.cases[size_t(i)].what, (unsigned long long)checked, (unsigned long long)off,
                    bound[i] * 100.0, worst);
        CHECK(checked > 50);
        CHECK(off == 0);
    }
}

constexpr uint32_t kW = 160, kH = 48;

}  // namespace

TEST_CASE("material extensions: spheres under a directional light equal the extensions' equations in double precision",
          "[correctness][material-ext]") {
    const ExtScene e = ext_scene();
    test::Frame f;
    test::render_parity(
        "material-ext-spheres",
        [&](rhi::Device& d) {
            f = test::render_frame(d, e.scene, direct_only(), kW, kH, test::small_bake());
            return f.hdr;
        },
        0.0f, {}, test::StoredReference::None);
    CHECK(test::pass_reason(f.result, "forward").find("material extensions (ior, specular, unlit, clearcoat, sheen)") != std::string::npos);
    // The sheen's albedo comes from a 16 x 16 table in the shader (docs/material-extensions.md):
    // its interpolation error, not the lobes, sets that sphere's larger bound.
    // SwiftShader's interpolation puts a few pixels near the terminator 4.2 % off (lavapipe: 0.6 %).
    const double bound[4] = {0.05, 0.05, 0.06, 0.01};
    check_spheres("raster", e, f.hdr, f.camera, kW, kH, bound);
}

TEST_CASE("material extensions: a scene without them builds no extension variant and allocates no extension buffer", "[material-ext]") {
    scene::Scene s;
    s.name = "plain sphere";
    add_instance(s, scene::make_uv_sphere(0.45f, 24, 12), material(glm::vec3(0.5f), 0.0f, 0.5f), glm::mat4(1.0f));
    s.directional_lights.push_back({glm::vec3(0.0f, -1.0f, 0.0f), glm::vec3(1.0f), 1.0f, false});
    s.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}));
    scene::compute_bounds(s);
    auto d = test::make_device(test::backend_under_test());
    const test::Frame plain = test::render_frame(*d, s, direct_only(), 32, 32);
    CHECK(test::pass_reason(plain.result, "forward") == "shades every visible surface");
    // The scene's GPU data: no extension buffer, no extension bits.
    std::vector<rhi::BindingLayoutEntry> mat;
    for (uint32_t i = 0; i < 5; ++i) mat.push_back({.binding = i, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageFragment});
    auto material_layout = d->create_bind_group_layout({.entries = mat, .name = "test material layout"});
    {
        const renderer::GpuScene g(*d, s, *material_layout);
        CHECK(g.material_ext_buffer() == nullptr);
        CHECK(g.material_extensions() == 0u);
    }

    // The same sphere with a clearcoat: the buffer exists and the report names the variant.
    s.materials[0].ext = {.used = scene::MaterialExtensions::kClearcoat, .clearcoat = 1.0f};
    {
        const renderer::GpuScene g(*d, s, *material_layout);
        CHECK(g.material_ext_buffer() != nullptr);
        CHECK(g.material_extensions(0) == scene::MaterialExtensions::kClearcoat);
    }
    const test::Frame coated = test::render_frame(*d, s, direct_only(), 32, 32);
    CHECK(test::pass_reason(coated.result, "forward").find("material extensions (clearcoat)") != std::string::npos);
    test::require_no_messages(*d, "material extensions: variants");
}

TEST_CASE("material extensions: the path-traced reference refuses them with a clear error, and the raster view goes on", "[material-ext]") {
    scene::Scene s;
    s.name = "coated sphere";
    scene::Material m = material(glm::vec3(0.5f), 0.0f, 0.5f);
    m.ext = {.used = scene::MaterialExtensions::kClearcoat | scene::MaterialExtensions::kSheen, .clearcoat = 1.0f};
    add_instance(s, scene::make_uv_sphere(0.45f, 24, 12), m, glm::mat4(1.0f));
    s.directional_lights.push_back({glm::vec3(0.0f, -1.0f, 0.0f), glm::vec3(1.0f), 1.0f, false});
    s.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}));
    scene::compute_bounds(s);
    auto d = test::make_device(test::backend_under_test());
    renderer::Renderer r(*d);
    r.set_scene(s);
    auto out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = 32, .height = 32, .usage = rhi::kTextureRenderTarget, .name = "out"});
    const auto cam = test::scene_camera(s, 32, 32);
    try {
        r.render_reference(cam, direct_only(), {}, *out);
        FAIL("render_reference accepted a scene with material extensions");
    } catch (const rhi::Error& e) {
        const std::string what = e.what();
        INFO(what);
        CHECK(what.find("coated sphere") != std::string::npos);
        CHECK(what.find("clearcoat, sheen") != std::string::npos);
        CHECK(what.find("not verified") != std::string::npos);
    }
    CHECK_FALSE(r.reference_allocated());
    // The raster view of the same renderer still works.
    const auto f = r.render(cam, direct_only(), *out);
    CHECK(test::pass_ran(f, "forward"));
    test::require_no_messages(*d, "material extensions: reference refused");
}
