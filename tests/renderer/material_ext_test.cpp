// Issue 17 (materials): spheres of KHR_materials_ior + _specular, _clearcoat, _sheen, _unlit,
// _iridescence and _anisotropy under one directional light, rendered on every backend (parity rule), each pixel compared
// with the extensions' equations in double precision (tests/support/material_ext_truth.h); and
// a scene without extensions builds no extension variant and allocates no extension buffer.
#include <catch2/catch.hpp>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <stb/stb_image_write.h>

#include "harness.h"
#include "material_ext_truth.h"
#include "render_scene.h"
#include "truth.h"
#include "hm/renderer/gpu_scene.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/gltf.h"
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

// The specification's layered BRDF times NdotL and lux (glTF Appendix B base with the
// iridescence text's film Fresnel at VdotH and the anisotropy text's GGX in `frame`, then
// sheen, then clearcoat on top; the clearcoat normal is `Nc`, by default the surface normal).
glm::dvec3 ext_radiance(const scene::Material& m, glm::dvec3 N, glm::dvec3 V, glm::dvec3 L, double lux, const AlbedoCurve* sheen_e,
                        const mx::AnisoFrame* frame = nullptr, const glm::dvec3* Nc = nullptr) {
    const double NdotL = glm::dot(N, L), NdotV = glm::dot(N, V);
    const glm::dvec3 base(m.base_color_factor);
    if (m.ext.used & scene::MaterialExtensions::kUnlit) return base;
    if (NdotL <= 0.0 || NdotV <= 0.0) return glm::dvec3(0.0);
    const glm::dvec3 H = glm::normalize(L + V);
    const double NdotH = glm::dot(N, H), VdotH = glm::dot(V, H), w = mx::schlick_w(VdotH);
    const scene::MaterialExtensions& e = m.ext;
    const double a = mx::ggx_alpha(m.roughness);
    double DV = mx::ggx_D(NdotH, a) * mx::ggx_V(NdotV, NdotL, a);
    if ((e.used & scene::MaterialExtensions::kAnisotropy) && frame) {
        // alpha_t = mix(alpha, 1, strength^2) along the anisotropy direction t, alpha_b = alpha.
        const double at = a + (1.0 - a) * double(e.anisotropy) * double(e.anisotropy);
        const glm::dvec3 t = frame->t, b = frame->b;
        DV = mx::aniso_D(glm::dot(t, H), glm::dot(b, H), NdotH, at, a) *
             mx::aniso_V(glm::dot(t, V), glm::dot(b, V), NdotV, glm::dot(t, L), glm::dot(b, L), NdotL, at, a);
    }
    // The film (no thickness texture: the maximum thickness); a film of thickness 0 is none.
    const double film = (e.used & scene::MaterialExtensions::kIridescence) && e.iridescence_thickness_max > 0.0f ? e.iridescence : 0.0;
    const bool spec = e.used & (scene::MaterialExtensions::kIor | scene::MaterialExtensions::kSpecular);
    glm::dvec3 f0d, Fd, out;
    for (int c = 0; c < 3; ++c) {
        f0d[c] = spec ? std::min(mx::ior_f0(e.ior) * double(e.specular_color[c]), 1.0) * e.specular : 0.04;
        const double f90 = spec ? double(e.specular) : 1.0;
        Fd[c] = f0d[c] + (f90 - f0d[c]) * w;
    }
    mx::Rgb film_d{}, film_m{};
    if (film > 0.0) {
        film_d = mx::film_fresnel(1.0, e.iridescence_ior, {f0d.x, f0d.y, f0d.z}, e.iridescence_thickness_max, VdotH);
        film_m = mx::film_fresnel(1.0, e.iridescence_ior, {base.x, base.y, base.z}, e.iridescence_thickness_max, VdotH);
        for (int c = 0; c < 3; ++c) Fd[c] = Fd[c] * (1.0 - film) + film_d[size_t(c)] * film;
    }
    const double Fd_max = std::max({Fd.x, Fd.y, Fd.z});
    for (int c = 0; c < 3; ++c) {
        const double dielectric = (1.0 - Fd_max) * base[c] / mx::kPi + Fd[c] * DV;
        const double metal = ((base[c] + (1.0 - base[c]) * w) * (1.0 - film) + film_m[size_t(c)] * film) * DV;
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
    double tangent_w = 1.0;  // the spheres' tangent handedness (generate_tangents)
};

// The uv sphere's tangent: along increasing u (longitude), (N.z, 0, -N.x) normalised.
glm::dvec4 sphere_tangent(glm::dvec3 N, double w) { return glm::dvec4(glm::normalize(glm::dvec3(N.z, 0.0, -N.x)), w); }

// Four spheres (IOR + specular; clearcoat over a half-metal; sheen; unlit), one light from
// the right, above and in front, so the coat and the sheen meet grazing angles. `with_unlit`
// false: the first three (for the path tracer, where the unlit sphere is an emitter that lights
// its neighbour, docs/material-extensions.md).
ExtScene ext_scene(bool with_unlit = true) {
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
    for (int i = 0; i < (with_unlit ? 4 : 3); ++i)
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
void check_spheres(const char* what, const ExtScene& e, const Image& hdr, const Camera& camera, uint32_t w, uint32_t h, const double* bound,
                   const std::vector<scene::Material>* truth_materials = nullptr) {
    double sheen_r = 0.0;
    for (const ExtCase& c : e.cases)
        if (c.m.ext.used & scene::MaterialExtensions::kSheen) sheen_r = c.m.ext.sheen_roughness;
    const AlbedoCurve sheen_e(sheen_r);
    const glm::dvec3 L = -glm::dvec3(e.light_dir);
    const int n = int(e.cases.size());
    for (int i = 0; i < n; ++i) {
        const scene::Material& m = truth_materials ? (*truth_materials)[size_t(i)] : e.cases[size_t(i)].m;
        const bool aniso = (m.ext.used & scene::MaterialExtensions::kAnisotropy) != 0;
        uint64_t checked = 0, off = 0;
        double worst = 0.0;
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                const Ray r = pixel_ray(camera, x, y, w, h);
                const glm::dvec3 c(double(i) - 0.5 * (n - 1), 0.0, 0.0);
                const double t = hit_sphere(r, c, 0.45);
                if (t < 0.0) continue;
                const glm::dvec3 N = glm::normalize(r.o + t * r.d - c), V = -r.d;
                const bool unlit = (m.ext.used & scene::MaterialExtensions::kUnlit) != 0;
                if (glm::dot(N, V) < 0.3 || (!unlit && glm::dot(N, L) < 0.1)) continue;
                if (aniso && std::fabs(N.y) > 0.8) continue;  // near the poles the mesh's tangents turn fast
                const mx::AnisoFrame frame = mx::aniso_frame(N, sphere_tangent(N, e.tangent_w),
                                                             {std::cos(m.ext.anisotropy_rotation), std::sin(m.ext.anisotropy_rotation)});
                const glm::dvec3 ex = ext_radiance(m, N, V, L, e.lux, &sheen_e, aniso ? &frame : nullptr);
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

struct TracedCheck {
    uint64_t checked = 0, off = 0;
    double worst_z = 0.0, sum_z2 = 0.0, worst_rel = 0.0;
    uint64_t channels = 0;
    // Over the channels whose standard error is below 2 % of their value: the mean signed
    // relative error (a wrong lobe weight shows as a bias the per-pixel bound hides).
    double smooth_bias = 0.0;
    uint64_t smooth = 0;
};

// The path tracer integrates each pixel over its area (jittered rays, a box filter), so its
// truth is the mean of the equations over kBox x kBox points of the pixel, not their value at
// the centre: a highlight narrower than a pixel (the coat's alpha is 0.0225) makes the two
// differ by more than 100 %. With one delta light, no environment and no emitter the jitter is
// the estimate's only randomness, so the variance of those points over the sample count is the
// estimate's variance: each channel must lie within 5 standard errors of the mean plus
// `systematic` (relative: the tessellated sphere against the analytic one) and 0.002 absolute.
TracedCheck check_traced(const ExtScene& e, int i, const Image& hdr, const Camera& camera, uint32_t w, uint32_t h, uint32_t samples,
                         double systematic) {
    constexpr int kBox = 32;
    const AlbedoCurve sheen_e(e.cases[2].m.ext.sheen_roughness);
    const glm::dvec3 L = -glm::dvec3(e.light_dir), c(double(i) - 1.5, 0.0, 0.0);
    TracedCheck r;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            glm::dvec3 sum(0.0), sum2(0.0);
            bool ok = true;
            for (int sy = 0; sy < kBox && ok; ++sy)
                for (int sx = 0; sx < kBox && ok; ++sx) {
                    const Ray ray = image_ray(camera, x + (sx + 0.5) / kBox, y + (sy + 0.5) / kBox, w, h);
                    const double t = hit_sphere(ray, c, 0.45);
                    if (t < 0.0) {
                        ok = false;
                        break;
                    }
                    const glm::dvec3 N = glm::normalize(ray.o + t * ray.d - c), V = -ray.d;
                    ok = glm::dot(N, V) >= 0.3 && (i == 3 || glm::dot(N, L) >= 0.1);
                    const glm::dvec3 v = ext_radiance(e.cases[size_t(i)].m, N, V, L, e.lux, &sheen_e);
                    sum += v;
                    sum2 += v * v;
                }
            if (!ok) continue;  // the whole pixel away from the silhouette and the terminator
            const double n = double(kBox * kBox);
            for (uint32_t ch = 0; ch < 3; ++ch) {
                const double mean = sum[ch] / n, var = std::max(0.0, sum2[ch] / n - mean * mean);
                const double se = std::sqrt(var / samples), err = std::fabs(hdr.channel(x, y, ch) - mean);
                const double allowed = 5.0 * se + systematic * mean + 0.002;
                if (err > allowed) ++r.off;
                const double z = err / std::sqrt(se * se + std::pow(systematic * mean + 0.002, 2.0));
                r.worst_z = std::max(r.worst_z, z);
                r.sum_z2 += z * z;
                r.worst_rel = std::max(r.worst_rel, err / std::max(mean, 0.02));
                if (se < 0.02 * mean && mean > 0.02) {
                    r.smooth_bias += (hdr.channel(x, y, ch) - mean) / mean;
                    ++r.smooth;
                }
                ++r.channels;
            }
            ++r.checked;
        }
    if (r.smooth) r.smooth_bias /= double(r.smooth);
    std::printf(
        "[material-ext] traced %s %s: %llu pixels, %llu channels outside 5 sigma + %.1f %%, worst z %.2f, mean z^2 %.3f, worst "
        "relative error %.4f; %llu smooth channels, mean relative error %+.4f\n",
        test::backend_under_test().name.c_str(), e.cases[size_t(i)].what, (unsigned long long)r.checked, (unsigned long long)r.off,
        systematic * 100.0, r.worst_z, r.channels ? r.sum_z2 / double(r.channels) : 0.0, r.worst_rel, (unsigned long long)r.smooth,
        r.smooth_bias);
    return r;
}

constexpr uint32_t kW = 160, kH = 48;

// The handedness generate_tangents gave the uv sphere's tangents, after checking that they run
// along (N.z, 0, -N.x), the direction the truth assumes.
double uv_sphere_tangent_w(const scene::Primitive& p) {
    double w = 0.0;
    uint64_t checked = 0, off = 0;
    for (const scene::Vertex& v : p.vertices) {
        const glm::dvec3 N = glm::normalize(glm::dvec3(v.normal));
        if (std::fabs(N.y) > 0.8) continue;
        if (w == 0.0) w = v.tangent.w;
        ++checked;
        if (glm::dot(glm::dvec3(v.tangent), glm::dvec3(sphere_tangent(N, w))) < 0.99 || double(v.tangent.w) != w) ++off;
    }
    CHECK(checked > 0);
    CHECK(off == 0);
    return w;
}

// Four spheres: an iridescent dielectric (film IOR 1.3, 400 nm), an iridescent metal (film 1.8,
// 250 nm, factor 0.8), an anisotropic metal (strength 0.7, rotation 0.6 rad) and a dielectric
// whose film is 0 nm thick. The light from the left, above and behind, as above.
ExtScene layer_scene() {
    using X = scene::MaterialExtensions;
    ExtScene e;
    e.cases.resize(4);
    e.cases[0] = {"iridescent dielectric", material(glm::vec3(0.1f, 0.1f, 0.15f), 0.0f, 0.35f)};
    e.cases[0].m.ext = {.used = X::kIridescence, .iridescence = 1.0f, .iridescence_ior = 1.3f, .iridescence_thickness_max = 400.0f};
    e.cases[1] = {"iridescent metal", material(glm::vec3(0.9f, 0.6f, 0.3f), 1.0f, 0.45f)};
    e.cases[1].m.ext = {.used = X::kIridescence, .iridescence = 0.8f, .iridescence_ior = 1.8f, .iridescence_thickness_max = 250.0f};
    e.cases[2] = {"anisotropic metal", material(glm::vec3(0.9f, 0.9f, 0.9f), 1.0f, 0.45f)};
    e.cases[2].m.ext = {.used = X::kAnisotropy, .anisotropy = 0.7f, .anisotropy_rotation = 0.6f};
    e.cases[3] = {"film of thickness 0", material(glm::vec3(0.1f, 0.1f, 0.15f), 0.0f, 0.35f)};
    e.cases[3].m.ext = {.used = X::kIridescence,
                        .iridescence = 1.0f,
                        .iridescence_ior = 1.3f,
                        .iridescence_thickness_min = 0.0f,
                        .iridescence_thickness_max = 0.0f};
    e.scene.name = "iridescence and anisotropy spheres";
    // 1 lux: the metals' highlights stay near 1, where the parity rule's 5/255 is ~2 % (at 3 lux
    // SwiftShader's interpolated normals moved 9 highlight pixels past it).
    e.lux = 1.0f;
    const scene::Primitive sphere = scene::make_uv_sphere(0.45f, 96, 48);
    e.tangent_w = uv_sphere_tangent_w(sphere);
    for (int i = 0; i < 4; ++i)
        add_instance(e.scene, sphere, e.cases[size_t(i)].m, glm::translate(glm::mat4(1.0f), glm::vec3(float(i) - 1.5f, 0.0f, 0.0f)));
    e.light_dir = glm::normalize(glm::vec3(-1.0f, -0.6f, -0.8f));
    e.scene.directional_lights.push_back({e.light_dir, glm::vec3(1.0f), e.lux, false});
    e.scene.cameras.push_back(camera_at({0.0f, 0.0f, 7.0f}, {0.0f, 0.0f, 0.0f}, 0.45f));
    scene::compute_bounds(e.scene);
    return e;
}

// The spread (standard deviation, pixels) along x and y of an image's highlight: pixels above a
// quarter of the peak, weighted by their luminance, around their centroid.
glm::dvec2 highlight_spread(const std::vector<double>& lum, uint32_t w, uint32_t h) {
    const double peak = *std::max_element(lum.begin(), lum.end());
    double sw = 0.0, mx_ = 0.0, my = 0.0, mxx = 0.0, myy = 0.0;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const double l = lum[y * w + x];
            if (!(peak > 0.0) || l < 0.25 * peak) continue;
            sw += l;
            mx_ += l * x;
            my += l * y;
            mxx += l * x * x;
            myy += l * y * y;
        }
    if (!(sw > 0.0)) return glm::dvec2(0.0);
    mx_ /= sw;
    my /= sw;
    return {std::sqrt(std::max(mxx / sw - mx_ * mx_, 0.0)), std::sqrt(std::max(myy / sw - my * my, 0.0))};
}

double luminance(glm::dvec3 c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

// The raster spheres' bound per device (issue 36), from the worst channel measured on
// 2026-12-23: lavapipe and llvmpipe (vulkan, gl-osmesa, gl-egl, identical) 0.59 % and 0.68 %
// (ior + specular, clearcoat), 0.39 .. 0.78 % (iridescence, anisotropy, 0 nm film), so 3 %;
// SwiftShader 4.24 % and 3.77 %, 3.30 .. 4.82 %: its interpolation puts a few pixels near the
// terminator that far off, so it alone is allowed 5 %, directly or under Dawn (the webgpu
// device: the same rasterizer; Dawn over SwiftShader measured the same worst channels, 4.24 % and
// 3.77 %, 3.30 .. 4.82 %, on 2026-12-24). A new device gets the tight bound.
double lit_sphere_bound() { return test::rasterizes_on_swiftshader() ? 0.05 : 0.03; }

// Renders `s` with direct light only on the backend under test and the parity one (parity
// rule; no stored reference: the truth is the equations) and returns the frame.
test::Frame render_direct(const std::string& name, const scene::Scene& s, uint32_t w, uint32_t h) {
    test::Frame f;
    test::render_parity(
        name,
        [&](rhi::Device& d) {
            f = test::render_frame(d, s, direct_only(), w, h, test::small_bake());
            return f.hdr;
        },
        0.0f, {}, test::StoredReference::None);
    return f;
}

}  // namespace

TEST_CASE("material extensions: spheres under a directional light equal the extensions' equations in double precision",
          "[correctness][material-ext]") {
    const ExtScene e = ext_scene();
    const test::Frame f = render_direct("material-ext-spheres", e.scene, kW, kH);
    CHECK(test::pass_reason(f.result, "forward").find("material extensions (ior, specular, unlit, clearcoat, sheen)") != std::string::npos);
    // The sheen's albedo comes from a 16 x 16 table in the shader (docs/material-extensions.md):
    // its interpolation error, not the lobes, sets that sphere's larger bound.
    const double lit = lit_sphere_bound();
    const double bound[4] = {lit, lit, 0.06, 0.01};
    check_spheres("raster", e, f.hdr, camera_of(e.scene, kW, kH), kW, kH, bound);
}

TEST_CASE("material extensions: iridescent and anisotropic spheres equal the equations in double precision, a 0 nm film is none",
          "[correctness][material-ext]") {
    const ExtScene e = layer_scene();
    const test::Frame f = render_direct("material-layers-spheres", e.scene, kW, kH);
    CHECK(test::pass_reason(f.result, "forward").find("material extensions (iridescence, anisotropy)") != std::string::npos);
    // The 0 nm film's truth is the core material: no iridescence term at all.
    std::vector<scene::Material> truth;
    for (const ExtCase& c : e.cases) truth.push_back(c.m);
    truth[3].ext = {};
    const double lit = lit_sphere_bound();
    const double bound[4] = {lit, lit, lit, lit};
    check_spheres("raster", e, f.hdr, camera_of(e.scene, kW, kH), kW, kH, bound, &truth);
}

// A white anisotropic metal sphere in the middle of the view, lit from the camera, with
// rotation 0 and pi / 2: the text's direction is "the direction in which highlights will be
// stretched", the tangent by default (here: along increasing longitude, horizontal on screen at
// the sphere's front). On a uv sphere the tangent field is not symmetric under a quarter turn
// about the view axis (longitudes are horizontal circles everywhere), so the extents swap
// only approximately: the truth's own spreads (the text's lobe on the analytic sphere) give
// the amounts, 11.6 px against 9.3 px along the long axis.
TEST_CASE("material extensions: the anisotropic highlight stretches along the tangent, and rotating by pi/2 swaps its extents",
          "[correctness][material-ext]") {
    using X = scene::MaterialExtensions;
    constexpr uint32_t w = 64, h = 64;
    const float rotation[2] = {0.0f, 1.5707964f};
    glm::dvec2 got[2], want[2];
    for (int i = 0; i < 2; ++i) {
        scene::Scene s;
        s.name = "anisotropic highlight";
        scene::Material m = material(glm::vec3(1.0f), 1.0f, 0.4f);
        m.ext = {.used = X::kAnisotropy, .anisotropy = 0.8f, .anisotropy_rotation = rotation[i]};
        const scene::Primitive sphere = scene::make_uv_sphere(0.45f, 64, 32);
        const double tangent_w = uv_sphere_tangent_w(sphere);
        add_instance(s, sphere, m, glm::mat4(1.0f));
        const glm::dvec3 L(0.0, 0.0, 1.0);
        s.directional_lights.push_back({-glm::vec3(L), glm::vec3(1.0f), 3.0f, false});
        s.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}, 0.45f));
        scene::compute_bounds(s);
        const test::Frame f = render_direct(std::string("material-anisotropic-highlight-") + (i == 0 ? "0" : "90"), s, w, h);
        std::vector<double> image(w * h), truth(w * h, 0.0);
        for (uint32_t y = 0; y < h; ++y)
            for (uint32_t x = 0; x < w; ++x) {
                image[y * w + x] = luminance({f.hdr.channel(x, y, 0), f.hdr.channel(x, y, 1), f.hdr.channel(x, y, 2)});
                const Ray r = pixel_ray(camera_of(s, w, h), x, y, w, h);
                const double t = hit_sphere(r, glm::dvec3(0.0), 0.45);
                if (t < 0.0) continue;
                const glm::dvec3 N = glm::normalize(r.o + t * r.d);
                const mx::AnisoFrame frame =
                    mx::aniso_frame(N, sphere_tangent(N, tangent_w), {std::cos(rotation[i]), std::sin(rotation[i])});
                truth[y * w + x] = luminance(ext_radiance(m, N, -r.d, L, 3.0, nullptr, &frame));
            }
        got[i] = highlight_spread(image, w, h);
        want[i] = highlight_spread(truth, w, h);
        std::printf("[material-ext] %s anisotropic highlight, rotation %.2f: spread x %.2f px, y %.2f px (truth %.2f, %.2f)\n",
                    test::backend_under_test().name.c_str(), double(rotation[i]), got[i].x, got[i].y, want[i].x, want[i].y);
        for (int k = 0; k < 2; ++k) CHECK(std::fabs(got[i][k] - want[i][k]) < 0.1 * want[i][k] + 0.15);
    }
    CHECK(got[0].x > 4.0 * got[0].y);  // rotation 0: stretched along the tangent (screen x)
    CHECK(got[1].y > 4.0 * got[1].x);  // rotation pi / 2: along the bitangent (screen y)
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

TEST_CASE("material extensions: the path-traced reference's spheres under a directional light equal the extensions' equations",
          "[correctness][material-ext][path-trace]") {
    // Direct light only (no bounce after the first hit; emitters seen from it count), as the
    // equations. The lit spheres without the unlit one: the tracer treats an unlit surface as an
    // emitter of its base colour, which lights the sheen sphere next to it by up to 11 %
    // (measured: 0.4 % worst without it, 11.3 % with it, 4096 samples).
    const char* spp = std::getenv("HM_MATEXT_SPP");  // the noise measurement in docs/material-extensions.md
    const uint32_t samples = spp ? uint32_t(std::atoi(spp)) : 64u;
    for (bool with_unlit : {false, true}) {
        const ExtScene e = ext_scene(with_unlit);
        renderer::ReferenceSettings ref;
        ref.samples = with_unlit ? 4u : samples;
        ref.max_bounces = 0;
        renderer::CameraView cam;
        renderer::FrameResult f;
        renderer::ReferenceNoise noise;
        const auto trace = [&](rhi::Device& d) {
            renderer::Renderer r(d);
            r.set_scene(e.scene, test::small_bake());
            auto out = d.create_texture(
                {.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "out"});
            cam = test::scene_camera(e.scene, kW, kH);
            f = r.render_reference(cam, direct_only(), ref, *out);
            noise = r.reference_noise();
            return test::read_image(d, *r.hdr());
        };
        Image hdr;
        if (!with_unlit) {
            hdr = test::render_parity(
                "material-ext-traced", trace, 1e-4f,
                {0.05f, 0.05f, "path tracer on an independent implementation: where a float result differs, a path takes another branch"},
                test::StoredReference::None);  // Monte Carlo output, checked against the equations below
        } else {
            auto d = test::make_device(test::backend_under_test());
            hdr = trace(*d);
            test::require_no_messages(*d, "material extensions: path-traced unlit sphere");
        }
        CHECK(test::pass_reason(f, "path_trace").find("variant: material extensions") != std::string::npos);
        CHECK(noise.rejected == 0);
        for (int i = with_unlit ? 3 : 0; i < (with_unlit ? 4 : 3); ++i) {
            const TracedCheck c = check_traced(e, i, hdr, camera_of(e.scene, kW, kH), kW, kH, ref.samples, 0.02);
            CHECK(c.checked > 50);
            CHECK(c.off == 0);
            CHECK(c.smooth > 50);
            CHECK(std::fabs(c.smooth_bias) < 0.005);
        }
    }
}

namespace {

// The layered BRDF's directional albedo A(mu) = integral of f cos over the light directions, per
// channel, by the midpoint rule in polar coordinates about the mirror direction (theta = pi u^2:
// fine steps where the coat's narrow lobe lies), for the view at NdotV = mu.
glm::dvec3 ext_albedo(const scene::Material& m, double mu, const AlbedoCurve* sheen_e) {
    constexpr int kU = 512, kPhi = 128;
    const glm::dvec3 N(0.0, 0.0, 1.0), V(std::sqrt(1.0 - mu * mu), 0.0, mu), R = 2.0 * mu * N - V;
    const glm::dvec3 X = glm::normalize(glm::cross(glm::dvec3(0.0, 1.0, 0.0), R)), Y = glm::cross(R, X);
    glm::dvec3 sum(0.0);
    for (int i = 0; i < kU; ++i) {
        const double u = (i + 0.5) / kU, th = mx::kPi * u * u, dth = 2.0 * mx::kPi * u / kU;
        for (int j = 0; j < kPhi; ++j) {
            const double ph = (j + 0.5) * 2.0 * mx::kPi / kPhi;
            const glm::dvec3 L = std::cos(th) * R + std::sin(th) * (std::cos(ph) * X + std::sin(ph) * Y);
            if (L.z <= 0.0) continue;
            sum += ext_radiance(m, N, V, L, 1.0, sheen_e) * (std::sin(th) * dth * 2.0 * mx::kPi / kPhi);
        }
    }
    return sum;
}

}  // namespace

TEST_CASE("material extensions: the path-traced clearcoat and sheen in a uniform environment equal the equations' albedo",
          "[correctness][material-ext][path-trace]") {
    // The environment half of the tracer's estimate (next-event samples of the environment and
    // BSDF samples, by MIS over the base VNDF, cosine and the coat's VNDF): one sphere in a
    // uniform environment of radiance Le, direct light only, is Le x A(NdotV) at every pixel.
    const ExtScene spheres = ext_scene();
    constexpr uint32_t kSize = 32;
    constexpr double kLe = 0.5;
    for (int i : {1, 2}) {
        const scene::Material& m = spheres.cases[size_t(i)].m;
        scene::Scene s;
        s.name = std::string("environment-lit ") + spheres.cases[size_t(i)].what;
        add_instance(s, scene::make_uv_sphere(0.45f, 96, 48), m, glm::mat4(1.0f));
        s.environment = uniform_environment(glm::vec3(float(kLe)));
        s.cameras.push_back(camera_at({0.0f, 0.0f, 3.0f}, {0.0f, 0.0f, 0.0f}, 0.35f));
        scene::compute_bounds(s);
        renderer::CameraView cam;
        renderer::ReferenceNoise noise;
        const Image hdr = test::render_parity(
            std::string("material-ext-environment-") + spheres.cases[size_t(i)].what,
            [&](rhi::Device& d) {
                renderer::Renderer r(d);
                r.set_scene(s, test::small_bake());
                auto out = d.create_texture({.format = rhi::Format::RGBA8_SRGB,
                                             .width = kSize,
                                             .height = kSize,
                                             .usage = rhi::kTextureRenderTarget,
                                             .name = "out"});
                cam = test::scene_camera(s, kSize, kSize);
                renderer::ReferenceSettings ref;
                ref.samples = 64;
                ref.max_bounces = 0;
                r.render_reference(cam, direct_only(), ref, *out);
                noise = r.reference_noise();
                return test::read_image(d, *r.hdr());
            },
            1e-4f,
            {0.05f, 0.05f, "path tracer on an independent implementation: where a float result differs, a path takes another branch"},
            test::StoredReference::None);  // Monte Carlo output, checked against the equations below
        {
            // A(mu) on a grid of mu, linear in between.
            const AlbedoCurve sheen_e(m.ext.sheen_roughness);
            std::vector<glm::dvec3> table;
            constexpr int kMu = 36;
            for (int k = 0; k <= kMu; ++k) table.push_back(ext_albedo(m, 0.3 + 0.7 * k / kMu, &sheen_e));
            uint64_t n = 0, off = 0;
            double bias = 0.0, worst = 0.0;
            for (uint32_t y = 0; y < kSize; ++y)
                for (uint32_t x = 0; x < kSize; ++x) {
                    const Ray ray = pixel_ray(camera_of(s, kSize, kSize), x, y, kSize, kSize);
                    const double t = hit_sphere(ray, glm::dvec3(0.0), 0.45);
                    if (t < 0.0) continue;
                    const double mu = glm::dot(glm::normalize(ray.o + t * ray.d), -ray.d);
                    if (mu < 0.35) continue;
                    const double p = (mu - 0.3) / 0.7 * kMu;
                    const int k = std::min(int(p), kMu - 1);
                    const glm::dvec3 want = kLe * (table[size_t(k)] + (table[size_t(k) + 1] - table[size_t(k)]) * (p - k));
                    const double lw = dot(want, glm::dvec3(0.2126, 0.7152, 0.0722));
                    const double lg = 0.2126 * hdr.channel(x, y, 0) + 0.7152 * hdr.channel(x, y, 1) + 0.0722 * hdr.channel(x, y, 2);
                    // Per pixel: 5 x the tracer's own 99th-percentile standard error + 2 % (the mesh).
                    if (std::fabs(lg - lw) > 5.0 * noise.p99_std_error + 0.02 * lw) ++off;
                    worst = std::max(worst, std::fabs(lg - lw) / lw);
                    bias += (lg - lw) / lw;
                    ++n;
                }
            bias /= double(std::max<uint64_t>(n, 1));
            std::printf(
                "[material-ext] environment %s %s: %llu pixels, mean relative error %+.4f, worst %.4f, %llu beyond 5 x p99 std "
                "error (%.4f) + 2 %%; relative std error %.4f\n",
                test::backend_under_test().name.c_str(), spheres.cases[size_t(i)].what, (unsigned long long)n, bias, worst,
                (unsigned long long)off, noise.p99_std_error, noise.relative_std_error);
            CHECK(n > 200);
            CHECK(off == 0);
            CHECK(std::fabs(bias) < 0.01);
            CHECK(noise.rejected == 0);
        }
    }
}

// ---- The extensions' textures (forward_ext_tex.frag, set 3) -------------------------------------
namespace {

// A 1 x 2 RGBA texture: row 0 (v < 0.5, the spheres' upper half) `top`, row 1 `bottom`.
struct Texel2 {
    std::array<uint8_t, 4> top, bottom;
};

// The spheres of the textured test: each material's extension textures are two-valued (upper /
// lower hemisphere, nearest filtering), so every pixel must shade like one of two factor-only
// materials. 0: clearcoat R + roughness G from one image; 1: sheen colour (sRGB) + roughness
// (A); 2: IOR + specular (A) + specular colour (sRGB); 3: sphere 0 with KHR_texture_transform
// (offset v by 0.5: the halves swap) on the clearcoat texture; 4: a clearcoat normal texture
// (tilted along the tangent above, flat below, scale 0.8).
constexpr int kTexSpheres = 5;
constexpr uint32_t kTexW = 200, kTexH = 64;
const Texel2 kCoat{{{255, 128, 0, 255}}, {{77, 230, 0, 255}}};
const Texel2 kSheenColor{{{255, 200, 128, 255}}, {{64, 128, 255, 255}}};
const Texel2 kSheenRough{{{0, 0, 0, 77}}, {{0, 0, 0, 230}}};
const Texel2 kSpec{{{0, 0, 0, 255}}, {{0, 0, 0, 102}}};
const Texel2 kSpecColor{{{255, 255, 255, 255}}, {{255, 128, 64, 255}}};
const Texel2 kCoatNormal{{{191, 128, 230, 255}}, {{128, 128, 255, 255}}};

double unorm(uint8_t b) { return b / 255.0; }
double srgb_to_linear(uint8_t b) {
    const double c = b / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// The glTF: five uv spheres (positions, normals, tangents, uvs of make_uv_sphere) in a row,
// their materials, six PNGs, one nearest sampler.
std::filesystem::path write_textured_gltf(const test::TempDir& dir) {
    const scene::Primitive sphere = scene::make_uv_sphere(0.45f, 96, 48);
    std::vector<uint8_t> bin;
    auto append = [&](const void* data, size_t bytes) {
        const size_t off = bin.size();
        bin.insert(bin.end(), static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
        while (bin.size() % 4) bin.push_back(0);
        return off;
    };
    std::vector<float> pos, nrm, tan, uv;
    for (const auto& v : sphere.vertices) {
        pos.insert(pos.end(), {v.position.x, v.position.y, v.position.z});
        nrm.insert(nrm.end(), {v.normal.x, v.normal.y, v.normal.z});
        tan.insert(tan.end(), {v.tangent.x, v.tangent.y, v.tangent.z, v.tangent.w});
        uv.insert(uv.end(), {v.uv0.x, v.uv0.y});
    }
    const size_t n = sphere.vertices.size();
    const size_t offs[5] = {append(pos.data(), pos.size() * 4), append(nrm.data(), nrm.size() * 4), append(tan.data(), tan.size() * 4),
                            append(uv.data(), uv.size() * 4), append(sphere.indices.data(), sphere.indices.size() * 4)};
    const size_t sizes[5] = {pos.size() * 4, nrm.size() * 4, tan.size() * 4, uv.size() * 4, sphere.indices.size() * 4};
    test::write_bytes(dir / "spheres.bin", bin);
    const Texel2* images[] = {&kCoat, &kSheenColor, &kSheenRough, &kSpec, &kSpecColor, &kCoatNormal};
    for (int i = 0; i < 6; ++i) {
        uint8_t px[8];
        std::copy(images[i]->top.begin(), images[i]->top.end(), px);
        std::copy(images[i]->bottom.begin(), images[i]->bottom.end(), px + 4);
        const std::string path = (dir / ("t" + std::to_string(i) + ".png")).string();
        REQUIRE(stbi_write_png(path.c_str(), 1, 2, 4, px, 4) != 0);
    }
    std::string views, meshes, nodes;
    for (int i = 0; i < 5; ++i)
        views += std::string(i ? "," : "") + "{\"buffer\":0,\"byteOffset\":" + std::to_string(offs[i]) +
                 ",\"byteLength\":" + std::to_string(sizes[i]) + "}";
    const std::string accessors =
        "{\"bufferView\":0,\"componentType\":5126,\"count\":" + std::to_string(n) +
        ",\"type\":\"VEC3\",\"min\":[-0.45,-0.45,-0.45],\"max\":[0.45,0.45,0.45]},"
        "{\"bufferView\":1,\"componentType\":5126,\"count\":" +
        std::to_string(n) + ",\"type\":\"VEC3\"}," + "{\"bufferView\":2,\"componentType\":5126,\"count\":" + std::to_string(n) +
        ",\"type\":\"VEC4\"}," + "{\"bufferView\":3,\"componentType\":5126,\"count\":" + std::to_string(n) + ",\"type\":\"VEC2\"}," +
        "{\"bufferView\":4,\"componentType\":5125,\"count\":" + std::to_string(sphere.indices.size()) + ",\"type\":\"SCALAR\"}";
    for (int i = 0; i < kTexSpheres; ++i) {
        meshes +=
            std::string(i ? "," : "") +
            "{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1,\"TANGENT\":2,\"TEXCOORD_0\":3},\"indices\":4,\"material\":" +
            std::to_string(i) + "}]}";
        nodes += std::string(i ? "," : "") + "{\"mesh\":" + std::to_string(i) + ",\"translation\":[" + std::to_string(i - 2) + ",0,0]}";
    }
    const std::string coat_base =
        R"("pbrMetallicRoughness":{"baseColorFactor":[0.2,0.4,0.8,1],"metallicFactor":0.5,"roughnessFactor":0.6})";
    const std::string materials =
        "{\"name\":\"coat\"," + coat_base +
        R"(,"extensions":{"KHR_materials_clearcoat":{"clearcoatFactor":1.0,"clearcoatTexture":{"index":0},
            "clearcoatRoughnessFactor":0.6,"clearcoatRoughnessTexture":{"index":0}}}},)"
        R"({"name":"sheen","pbrMetallicRoughness":{"baseColorFactor":[0.3,0.1,0.1,1],"metallicFactor":0,"roughnessFactor":0.8},
            "extensions":{"KHR_materials_sheen":{"sheenColorFactor":[0.9,0.8,0.7],"sheenColorTexture":{"index":1},
            "sheenRoughnessFactor":0.9,"sheenRoughnessTexture":{"index":2}}}},)"
        R"({"name":"specular","pbrMetallicRoughness":{"baseColorFactor":[0.8,0.3,0.2,1],"metallicFactor":0,"roughnessFactor":0.4},
            "extensions":{"KHR_materials_ior":{"ior":1.8},"KHR_materials_specular":{"specularFactor":0.8,"specularTexture":{"index":3},
            "specularColorFactor":[1.0,0.6,1.4],"specularColorTexture":{"index":4}}}},)"
        "{\"name\":\"coat transformed\"," +
        coat_base +
        R"(,"extensions":{"KHR_materials_clearcoat":{"clearcoatFactor":1.0,
            "clearcoatTexture":{"index":0,"extensions":{"KHR_texture_transform":{"offset":[0,0.5]}}},
            "clearcoatRoughnessFactor":0.6,"clearcoatRoughnessTexture":{"index":0}}}},)"
        "{\"name\":\"coat normal\"," +
        coat_base +
        R"(,"extensions":{"KHR_materials_clearcoat":{"clearcoatFactor":1.0,"clearcoatRoughnessFactor":0.3,
            "clearcoatNormalTexture":{"index":5,"scale":0.8}}}})";
    std::string textures, imgs;
    for (int i = 0; i < 6; ++i) {
        textures += std::string(i ? "," : "") + "{\"source\":" + std::to_string(i) + ",\"sampler\":0}";
        imgs += std::string(i ? "," : "") + "{\"uri\":\"t" + std::to_string(i) + ".png\"}";
    }
    const std::string gltf =
        R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_materials_clearcoat","KHR_materials_sheen","KHR_materials_ior",
        "KHR_materials_specular","KHR_texture_transform"],"buffers":[{"uri":"spheres.bin","byteLength":)" +
        std::to_string(bin.size()) + "}],\"bufferViews\":[" + views + "],\"accessors\":[" + accessors + "],\"meshes\":[" + meshes +
        "],\"nodes\":[" + nodes + "],\"scenes\":[{\"nodes\":[0,1,2,3,4]}],\"scene\":0,\"materials\":[" + materials + "],\"textures\":[" +
        textures + "],\"images\":[" + imgs + R"(],"samplers":[{"magFilter":9728,"minFilter":9728}]})";
    test::write_text(dir / "spheres.gltf", gltf);
    return dir / "spheres.gltf";
}

// Sphere i's material with its textures' values of one half (upper: top texels) multiplied into
// its factors, and the textures dropped: what a pixel of that half must shade like.
scene::Material factor_only(const scene::Material& textured, int i, bool upper) {
    scene::Material m = textured;
    scene::MaterialExtensions& e = m.ext;
    auto pick = [&](const Texel2& t) { return upper ? t.top : t.bottom; };
    if (i == 0 || i == 3) {
        // Sphere 3's clearcoat texture is shifted by half the texture: its halves swap.
        e.clearcoat *= float(unorm(i == 3 ? (upper ? kCoat.bottom[0] : kCoat.top[0]) : pick(kCoat)[0]));
        e.clearcoat_roughness *= float(unorm(pick(kCoat)[1]));
    } else if (i == 1) {
        for (int c = 0; c < 3; ++c) e.sheen_color[c] *= float(srgb_to_linear(pick(kSheenColor)[c]));
        e.sheen_roughness *= float(unorm(pick(kSheenRough)[3]));
    } else if (i == 2) {
        e.specular *= float(unorm(pick(kSpec)[3]));
        for (int c = 0; c < 3; ++c) e.specular_color[c] *= float(srgb_to_linear(pick(kSpecColor)[c]));
    }
    for (const scene::TextureRef* t : renderer::ext_texture_refs(e)) const_cast<scene::TextureRef&>(*t) = {};
    return m;
}

scene::Scene with_light_and_camera(scene::Scene s, glm::vec3 light_dir, float lux) {
    s.directional_lights = {{light_dir, glm::vec3(1.0f), lux, false}};
    s.cameras = {camera_at({0.0f, 0.0f, 7.0f}, {0.0f, 0.0f, 0.0f}, 0.3f)};
    scene::compute_bounds(s);
    return s;
}

}  // namespace

// Two-valued clearcoat, sheen and specular textures shade per pixel like the two factor-only
// materials and like the equations; a texture transform and the clearcoat normal are honoured.
TEST_CASE("material extension textures: each pixel shades like its half's factor-only material and the equations",
          "[correctness][material-ext]") {
    test::TempDir dir("ext-textures");
    const scene::Scene loaded = scene::load_gltf(write_textured_gltf(dir));
    REQUIRE(loaded.materials.size() == size_t(kTexSpheres));
    for (const std::string& w : loaded.warnings) CHECK(w.find("not supported") == std::string::npos);  // these textures are sampled
    const glm::vec3 light_dir = glm::normalize(glm::vec3(-1.0f, -0.6f, -0.8f));
    const float lux = 3.0f;
    const scene::Scene textured = with_light_and_camera(loaded, light_dir, lux);
    scene::Scene halves[2] = {textured, textured};  // [0]: upper-half values, [1]: lower
    for (int h = 0; h < 2; ++h)
        for (int i = 0; i < kTexSpheres; ++i) halves[h].materials[size_t(i)] = factor_only(textured.materials[size_t(i)], i, h == 0);

    test::Frame f;
    test::render_parity(
        "material-ext-textures",
        [&](rhi::Device& d) {
            f = test::render_frame(d, textured, direct_only(), kTexW, kTexH);
            return f.hdr;
        },
        0.0f, {}, test::StoredReference::None);  // checked against its own double-precision truth below
    const std::string report = test::pass_reason(f.result, "forward");
    INFO(report);
    CHECK(report.find("material extension textures (set 3: specularTexture, specularColorTexture, clearcoatTexture, "
                      "clearcoatRoughnessTexture, clearcoatNormalTexture, sheenColorTexture, sheenRoughnessTexture)") != std::string::npos);
    auto d = test::make_device(test::backend_under_test());
    const test::Frame half[2] = {test::render_frame(*d, halves[0], direct_only(), kTexW, kTexH),
                                 test::render_frame(*d, halves[1], direct_only(), kTexW, kTexH)};
    CHECK(test::pass_reason(half[0].result, "forward").find("extension textures") == std::string::npos);
    test::require_no_messages(*d, "material extension textures: factor-only halves");

    // The clearcoat normal of sphere 4 in the tangent frame (glTF: bitangent = cross(N, T) * w).
    const float w_sign = scene::make_uv_sphere(0.45f, 96, 48).vertices[70].tangent.w;
    const glm::dvec3 L = -glm::dvec3(light_dir);
    for (int i = 0; i < kTexSpheres; ++i) {
        std::vector<AlbedoCurve> sheen_e;  // the sheen sphere's albedo at each half's roughness
        if (i == 1)
            for (int h = 0; h < 2; ++h) sheen_e.emplace_back(halves[h].materials[size_t(i)].ext.sheen_roughness);
        uint64_t checked[2] = {0, 0}, off_half = 0, off_truth = 0;
        double worst_half = 0.0, worst_truth = 0.0;
        for (uint32_t y = 0; y < kTexH; ++y)
            for (uint32_t x = 0; x < kTexW; ++x) {
                const Ray r = pixel_ray(camera_of(textured, kTexW, kTexH), x, y, kTexW, kTexH);
                const glm::dvec3 c(double(i - 2), 0.0, 0.0);
                const double t = hit_sphere(r, c, 0.45);
                if (t < 0.0) continue;
                const glm::dvec3 N = glm::normalize(r.o + t * r.d - c), V = -r.d;
                // Away from the silhouette, the terminator and the equator (the texels' border).
                if (glm::dot(N, V) < 0.3 || glm::dot(N, L) < 0.1 || std::fabs(N.y) < 0.12) continue;
                const int h = N.y > 0.0 ? 0 : 1;
                glm::dvec3 Nc = N;
                if (i == 4) {
                    const glm::dvec3 T = glm::normalize(glm::dvec3(N.z, 0.0, -N.x)), B = glm::cross(N, T) * double(w_sign);
                    const auto& px = h == 0 ? kCoatNormal.top : kCoatNormal.bottom;
                    const glm::dvec3 tn(0.8 * (2.0 * unorm(px[0]) - 1.0), 0.8 * (2.0 * unorm(px[1]) - 1.0), 2.0 * unorm(px[2]) - 1.0);
                    Nc = glm::normalize(T * tn.x + B * tn.y + N * tn.z);
                }
                const glm::dvec3 ex = ext_radiance(halves[h].materials[size_t(i)], N, V, L, lux,
                                                   sheen_e.empty() ? nullptr : &sheen_e[size_t(h)], nullptr, &Nc);
                for (uint32_t ch = 0; ch < 3; ++ch) {
                    const double got = f.hdr.channel(x, y, ch);
                    // The factor-only render of this half: the same mesh and raster, the product
                    // of factor and texel computed on the CPU (sphere 4 has no factor form).
                    if (i != 4) {
                        const double want = half[h].hdr.channel(x, y, ch), err = std::fabs(got - want) / std::max(want, 0.01);
                        worst_half = std::max(worst_half, err);
                        if (err > 0.01) ++off_half;
                    }
                    const double err = std::fabs(got - ex[ch]) / std::max(ex[ch], 0.02);
                    worst_truth = std::max(worst_truth, err);
                    if (err > 0.06) ++off_truth;
                }
                ++checked[h];
            }
        std::printf(
            "[material-ext-textures] %s sphere %d (%s): %llu + %llu pixels; vs factor-only: %llu channels off by > 1 %%, worst %.4f; "
            "vs equations: %llu off by > 6 %%, worst %.4f\n",
            test::backend_under_test().name.c_str(), i, textured.materials[size_t(i)].name.c_str(), (unsigned long long)checked[0],
            (unsigned long long)checked[1], (unsigned long long)off_half, worst_half, (unsigned long long)off_truth, worst_truth);
        CHECK(checked[0] > 50);
        CHECK(checked[1] > 50);
        CHECK(off_half == 0);
        CHECK(off_truth == 0);
    }
    // The two halves differ, so a texture that was not sampled (or sampled in the wrong
    // channel or half) cannot pass: the upper and lower factor-only renders of every sphere.
    for (int i = 0; i < 4; ++i) {
        const scene::Material& a = halves[0].materials[size_t(i)];
        const scene::Material& b = halves[1].materials[size_t(i)];
        CHECK((a.ext.clearcoat != b.ext.clearcoat || a.ext.sheen_color != b.ext.sheen_color || a.ext.specular != b.ext.specular));
    }
}

TEST_CASE("material extension textures: only materials that sample one get a set-3 group, and none exists without them", "[material-ext]") {
    test::TempDir dir("ext-textures-groups");
    scene::Scene s = with_light_and_camera(scene::load_gltf(write_textured_gltf(dir)), glm::vec3(0.0f, -1.0f, 0.0f), 1.0f);
    auto d = test::make_device(test::backend_under_test());
    std::vector<rhi::BindingLayoutEntry> mat;
    for (uint32_t i = 0; i < 5; ++i) mat.push_back({.binding = i, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageFragment});
    auto material_layout = d->create_bind_group_layout({.entries = mat, .name = "test material layout"});
    s.materials[1] = factor_only(s.materials[1], 1, true);  // the sheen sphere without textures
    {
        const renderer::GpuScene g(*d, s, *material_layout);
        CHECK(g.ext_texture_transform_buffer() != nullptr);
        CHECK(g.material_ext_textures(0) == ((1u << renderer::kExtTexClearcoat) | (1u << renderer::kExtTexClearcoatRoughness)));
        CHECK(g.material_ext_texture_group(0) != nullptr);
        CHECK(g.material_ext_textures(1) == 0u);
        CHECK(g.material_ext_texture_group(1) == nullptr);
        CHECK(g.material_ext_texture_group(uint32_t(s.materials.size())) == nullptr);  // the default material
    }
    // With every forward input bound (shadows, GTAO, contact shadows, the light grid, the
    // stand-ins of the image light): the textured variant stays within the fragment stage's
    // texture units (llvmpipe GL: 32; the GL backend refuses a pipeline over its limit).
    scene::Scene lit = s;
    lit.directional_lights[0].casts_shadows = true;
    const test::Frame full = test::render_frame(*d, lit, renderer::RenderSettings{}, 32, 32);
    CHECK(test::pass_ran(full.result, "forward"));
    CHECK(test::pass_ran(full.result, "shadow"));
    CHECK(test::pass_reason(full.result, "forward").find("material extension textures (set 3: ") != std::string::npos);
    // A clearcoat texture of a disabled clearcoat (factor 0) is not sampled either.
    scene::Scene off = s;
    for (int i = 0; i < kTexSpheres; ++i) off.materials[size_t(i)] = factor_only(s.materials[size_t(i)], i, true);
    off.materials[0].ext.clearcoat_tex = s.materials[0].ext.clearcoat_tex;
    off.materials[0].ext.clearcoat = 0.0f;
    off.materials[0].ext.used &= ~scene::MaterialExtensions::kClearcoat;
    {
        const renderer::GpuScene g(*d, off, *material_layout);
        CHECK(g.material_ext_textures() == 0u);
        CHECK(g.ext_texture_transform_buffer() == nullptr);
        for (uint32_t m = 0; m <= off.materials.size(); ++m) CHECK(g.material_ext_texture_group(m) == nullptr);
    }
    const test::Frame plain = test::render_frame(*d, off, direct_only(), 32, 32);
    CHECK(test::pass_reason(plain.result, "forward").find("extension textures") == std::string::npos);

    test::require_no_messages(*d, "material extension textures: groups");
}

// The path tracer samples the same slots from its texel buffer (issue 32): direct light only,
// one delta light and no environment, so a pixel's samples differ only by their jitter, which
// the same seed repeats in every render; away from the equator every sample of a pixel meets
// one half, so each traced pixel equals the trace of its half's factor-only material (the
// products computed on the CPU), up to float rounding. The factor-only tracer is checked against
// the equations by "the path-traced reference's spheres ..." above.
TEST_CASE("material extension textures: the path tracer samples them and each traced pixel equals its half's factor-only trace",
          "[correctness][material-ext][path-trace]") {
    test::TempDir dir("ext-textures-traced");
    const glm::vec3 light_dir = glm::normalize(glm::vec3(-1.0f, -0.6f, -0.8f));
    const scene::Scene textured = with_light_and_camera(scene::load_gltf(write_textured_gltf(dir)), light_dir, 3.0f);
    scene::Scene halves[2] = {textured, textured};
    for (int h = 0; h < 2; ++h)
        for (int i = 0; i < kTexSpheres; ++i) halves[h].materials[size_t(i)] = factor_only(textured.materials[size_t(i)], i, h == 0);
    constexpr uint32_t kW = kTexW / 2, kH = kTexH / 2;
    auto trace = [&](rhi::Device& d, const scene::Scene& s, renderer::FrameResult* f) {
        renderer::Renderer r(d);
        r.set_scene(s, test::small_bake());
        auto out = d.create_texture(
            {.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "out"});
        renderer::ReferenceSettings ref;
        ref.samples = 4;
        ref.max_bounces = 0;
        const renderer::FrameResult fr = r.render_reference(test::scene_camera(s, kW, kH), direct_only(), ref, *out);
        if (f) *f = fr;
        return test::read_image(d, *r.hdr());
    };
    renderer::FrameResult f;
    const Image got = test::render_parity(
        "material-ext-textures-traced", [&](rhi::Device& d) { return trace(d, textured, &f); }, 1e-4f,
        {0.05f, 0.05f, "path tracer on an independent implementation: where a float result differs, a path takes another branch"},
        test::StoredReference::None);  // checked against the factor-only traces below
    CHECK(test::pass_reason(f, "path_trace").find("variant: material extensions") != std::string::npos);
    auto d = test::make_device(test::backend_under_test());
    const Image half[2] = {trace(*d, halves[0], nullptr), trace(*d, halves[1], nullptr)};
    const Camera cam = camera_of(textured, kW, kH);
    const glm::dvec3 L = -glm::dvec3(light_dir);
    for (int i = 0; i < kTexSpheres; ++i) {
        if (i == 4) continue;  // the clearcoat normal has no factor form (the raster case checks it against the equations)
        uint64_t checked = 0, off = 0;
        double worst = 0.0, differ = 0.0;
        for (uint32_t y = 0; y < kH; ++y)
            for (uint32_t x = 0; x < kW; ++x) {
                const Ray r = pixel_ray(cam, x, y, kW, kH);
                const glm::dvec3 c(double(i - 2), 0.0, 0.0);
                const double t = hit_sphere(r, c, 0.45);
                if (t < 0.0) continue;
                const glm::dvec3 N = glm::normalize(r.o + t * r.d - c), V = -r.d;
                if (glm::dot(N, V) < 0.3 || glm::dot(N, L) < 0.1 || std::fabs(N.y) < 0.2) continue;
                const int h = N.y > 0.0 ? 0 : 1;
                for (uint32_t ch = 0; ch < 3; ++ch) {
                    const double want = half[h].channel(x, y, ch), err = std::fabs(got.channel(x, y, ch) - want) / std::max(want, 0.01);
                    const double other = half[1 - h].channel(x, y, ch);
                    worst = std::max(worst, err);
                    differ = std::max(differ, std::fabs(other - want) / std::max(want, 0.01));
                    if (err > 0.002) ++off;
                }
                ++checked;
            }
        std::printf(
            "[material-ext-textures] traced %s sphere %d (%s): %llu pixels, %llu channels off by > 0.2 %%, worst %.6f "
            "(the other half's material: up to %.3f)\n",
            test::backend_under_test().name.c_str(), i, textured.materials[size_t(i)].name.c_str(), (unsigned long long)checked,
            (unsigned long long)off, worst, differ);
        CHECK(checked > 60);
        CHECK(off == 0);
        CHECK(differ > 0.05);  // the halves differ: an unsampled texture cannot pass
    }
    test::require_no_messages(*d, "material extension textures: traced");
}
