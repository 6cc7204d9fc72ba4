// Issue 17 (materials): the KHR_materials_* functions of shaders/common/material_ext.glsl on a
// grid, on every backend, against the extensions' equations (KhronosGroup/glTF,
// extensions/2.0/Khronos/KHR_materials_{ior,specular,clearcoat,sheen}) written here in double
// precision, and the sheen's directional albedo against a hemisphere quadrature of its own lobe.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include <glm/glm.hpp>

#include "material_ext_truth.h"
#include "numerics_common.h"
#include "../../renderer/foundations/src/sheen_albedo_table.h"

using namespace hm;
using namespace hm::test::matext;

namespace {

struct Bound {
    const char* name;
    double rel, abs;
    double max_err = 0.0;
    uint64_t checked = 0, failures = 0;
    std::string first;
    void check(double gpu, double ref, const std::string& ctx) {
        ++checked;
        const double err = std::fabs(gpu - ref);
        max_err = std::max(max_err, err / (rel * std::fabs(ref) + abs));
        if (!(std::isfinite(gpu) && err <= rel * std::fabs(ref) + abs) && failures++ == 0) {
            std::ostringstream s;
            s.precision(9);
            s << name << ": gpu " << gpu << " ref " << ref << " (" << ctx << ")";
            first = s.str();
        }
    }
    void report() const {
        std::printf("[numerics] %-22s %6llu values, largest error %.3g of the bound (%.3g rel + %.3g abs), %llu outside\n", name,
                    (unsigned long long)checked, max_err, rel, abs, (unsigned long long)failures);
        INFO(first);
        CHECK(checked > 0);
        CHECK(failures == 0);
    }
};

}  // namespace

TEST_CASE("numerics: KHR_materials ior, specular, clearcoat and sheen functions against the extensions' equations", "[numerics]") {
    const std::vector<float> dots = {0.02f, 0.1f, 0.3f, 0.5f, 0.7f, 0.9f, 1.0f};
    const std::vector<float> nh = {0.0f, 0.3f, 0.6f, 0.9f, 0.99f, 1.0f};
    const float iors[] = {0.0f, 1.0f, 1.33f, 1.5f, 2.4f};
    const float rough[] = {0.0f, 0.2f, 0.5f, 0.8f, 1.0f};
    const float colors[3][3] = {{1.0f, 1.0f, 1.0f}, {2.0f, 0.5f, 0.0f}, {0.3f, 0.9f, 0.6f}};
    // The table the renderer uploads ahead of its records (renderer/foundations/src/sheen_albedo_table.h).
    std::vector<float> in(std::begin(renderer::kSheenAlbedoTable), std::end(renderer::kSheenAlbedoTable));
    uint32_t cases = 0;
    for (float v : dots)
        for (float l : dots)
            for (float h : nh) {
                const float vh = dots[(cases * 5u + 1u) % dots.size()];
                const float ior = iors[cases % 5], spec = float((cases * 3u) % 5) / 4.0f;
                const float sr = rough[(cases / 5u) % 5], cr = rough[(cases / 3u) % 5];
                const float* c = colors[cases % 3];
                in.insert(in.end(), {v, l, h, vh, ior, spec, sr, cr, c[0], c[1], c[2], float(cases % 4) / 3.0f});
                ++cases;
            }
    const test::Image out = test::render_parity(
        "numerics-material-ext", [&](rhi::Device& d) { return numerics::run_numerics(d, "numerics_material_ext.comp", in, cases, 4); },
        // Within a family, not bit for bit: these functions are not written in parity.glsl's
        // fma chains; lavapipe and llvmpipe differ by an ulp in 35 of 1176 values (1.2e-7).
        1e-4f, {}, test::StoredReference::None);
    auto o = [&](uint32_t i, uint32_t k, int c) { return double(out.channel(4 * i + k, 0, c)); };

    // Bounds: float formulas of a few operations (pow / exp of O(20) arguments lose ~1e-6 rel).
    Bound b_ior{"ior f0", 1e-6, 1e-7}, b_f0{"specular f0", 1e-6, 1e-7}, b_f{"fresnel f0..f90", 2e-6, 1e-7},
        b_cw{"clearcoat weight", 2e-6, 1e-7}, b_cb{"clearcoat D*V", 2e-4, 1e-30}, b_D{"Charlie D", 2e-5, 1e-7},
        b_V{"Charlie V", 2e-5, 1e-9}, b_sb{"sheen D*V", 4e-5, 1e-7}, b_E{"sheen albedo E", 0.0, 0.0}, b_sc{"sheen scaling", 0.0, 0.0};
    // The albedo table (16 x 16, bilinear) against the quadrature: its interpolation error is
    // largest toward grazing view angles.
    b_E.rel = 0.08;
    b_E.abs = 0.1;  // measured 0.086 at NdotV 0.1, sheen roughness 0.07: the low-roughness rows bend most
    b_sc.rel = 0.08;
    b_sc.abs = 0.06;
    std::map<std::pair<float, float>, double> albedo;
    auto E = [&](float mu, float r) {
        auto [it, fresh] = albedo.try_emplace({mu, r}, 0.0);
        if (fresh) it->second = sheen_albedo(mu, r);
        return it->second;
    };
    for (uint32_t i = 0; i < cases; ++i) {
        const float* p = &in[256 + 12 * i];
        const double v = p[0], l = p[1], h = p[2], vh = p[3], ior = p[4], spec = p[5], sr = p[6], cr = p[7], cc = p[11];
        std::ostringstream ctx;
        ctx << "NdotV " << v << " NdotL " << l << " NdotH " << h << " VdotH " << vh << " ior " << ior << " specular " << spec
            << " sheenRoughness " << sr << " clearcoatRoughness " << cr;
        b_ior.check(o(i, 0, 0), ior_f0(ior), ctx.str());
        for (int c = 0; c < 3; ++c) {
            // KHR_materials_specular: f0 = min(f0(ior) * specularColor, 1) * specular, f90 = specular.
            const double f0 = std::min(ior_f0(ior) * double(p[8 + c]), 1.0) * spec;
            b_f0.check(o(i, 0, 1 + c), f0, ctx.str());
            b_f.check(o(i, 1, c), f0 + (spec - f0) * schlick_w(vh), ctx.str());
        }
        // KHR_materials_clearcoat: weight clearcoat * (0.04 + 0.96 (1 - |NcdotV|)^5); layer D V.
        b_cw.check(o(i, 1, 3), cc * (0.04 + 0.96 * schlick_w(v)), ctx.str());
        const double ac = ggx_alpha(cr);
        b_cb.check(o(i, 2, 3), ggx_D(h, ac) * ggx_V(v, l, ac), ctx.str());
        // KHR_materials_sheen: Charlie D and V, alpha_g = roughness^2.
        const double ag = sheen_alpha(sr);
        b_D.check(o(i, 2, 0), charlie_D(h, ag), ctx.str());
        b_V.check(o(i, 2, 1), charlie_V(v, l, ag), ctx.str());
        b_sb.check(o(i, 2, 2), charlie_D(h, ag) * charlie_V(v, l, ag), ctx.str());
        // The table is checked where NdotV and NdotL >= 1/15: in the first interval E falls
        // from 2.7 to 0.8 at low roughness and bilinear interpolation errs by up to ~25 %
        // (measured; a known limit, docs/material-extensions.md).
        if (i % 3 == 0 && v >= 1.0 / 15.0 &&
            l >= 1.0 / 15.0) {  // the quadrature is the costly part: a seventh of the grid covers every (NdotV, r)
            b_E.check(o(i, 3, 0), E(p[0], p[6]), ctx.str());
            const double m = std::max({double(p[8]), double(p[9]), double(p[10])});
            b_sc.check(o(i, 3, 1), std::min(1.0 - m * E(p[0], p[6]), 1.0 - m * E(p[1], p[6])), ctx.str());
        }
    }
    for (const Bound* b : {&b_ior, &b_f0, &b_f, &b_cw, &b_cb, &b_D, &b_V, &b_sb, &b_E, &b_sc}) b->report();
}

namespace {

glm::dvec3 dir(double theta, double phi) { return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)}; }

}  // namespace

TEST_CASE("numerics: KHR_materials iridescence and anisotropy functions against the extensions' equations", "[numerics]") {
    const double cos1s[] = {0.05, 0.2, 0.5, 0.8, 1.0};
    const float films[] = {1.0f, 1.2f, 1.33f, 1.8f, 2.2f};
    const float thick[] = {0.0f, 10.0f, 100.0f, 250.0f, 400.0f, 700.0f, 1200.0f};
    const float bases[5][3] = {{0.04f, 0.04f, 0.04f}, {1.0f, 0.78f, 0.34f}, {0.95f, 0.64f, 0.54f}, {0.0f, 0.0f, 0.0f}, {1.0f, 1.0f, 1.0f}};
    const float metal[] = {0.0f, 0.5f, 1.0f}, rough[] = {0.05f, 0.3f, 0.6f, 1.0f}, strength[] = {0.0f, 0.3f, 0.7f, 1.0f};
    const float rot[] = {0.0f, 0.8f, 1.5707964f, 2.5f};
    const float texels[3][3] = {{1.0f, 0.5f, 1.0f}, {0.8f, 0.9f, 0.6f}, {0.2f, 0.5f, 1.0f}};
    std::vector<float> in;
    std::vector<glm::dvec3> Vs, Ls;
    uint32_t cases = 0;
    for (double c1 : cos1s)
        for (float film : films)
            for (float d : thick) {
                const uint32_t k = cases;
                // View and light above the surface (N = +Z), the tangent not perpendicular to N.
                const glm::vec3 V = dir(0.1 + 1.4 * double((k * 7u) % 11u) / 10.0, 0.9 * k),
                                L = dir(0.05 + 1.45 * double((k * 5u) % 13u) / 12.0, 2.3 + 1.7 * k);
                const float* b = bases[k % 5];
                const float ts = float(k % 7) / 6.0f;  // the thickness texel
                const float r = rot[(k / 3u) % 4];
                const glm::vec3 tan = glm::normalize(glm::vec3(std::cos(0.7f * k), std::sin(0.7f * k), 0.4f));
                const float* tx = texels[(k / 2u) % 3];
                in.insert(in.end(), {V.x,
                                     V.y,
                                     V.z,
                                     float(c1),
                                     L.x,
                                     L.y,
                                     L.z,
                                     rough[k % 4],
                                     film,
                                     d * 0.5f,
                                     d,
                                     ts,
                                     b[0],
                                     b[1],
                                     b[2],
                                     metal[(k / 5u) % 3],
                                     strength[(k / 4u) % 4],
                                     std::cos(r),
                                     std::sin(r),
                                     (k % 6u) == 0u ? 0.0f : 0.8f,
                                     tan.x,
                                     tan.y,
                                     tan.z,
                                     (k % 2u) ? 1.0f : -1.0f,
                                     tx[0],
                                     tx[1],
                                     tx[2],
                                     0.0f});
                Vs.push_back(V);
                Ls.push_back(L);
                ++cases;
            }
    const test::Image out = test::render_parity(
        "numerics-material-layers",
        [&](rhi::Device& d) { return numerics::run_numerics(d, "numerics_material_layers.comp", in, cases, 7); },
        // Within a family, not bit for bit (as above).
        1e-4f, {}, test::StoredReference::None);
    auto o = [&](uint32_t i, uint32_t k, int c) { return double(out.channel(7 * i + k, 0, c)); };

    // Bounds: ~10x the largest error measured on lavapipe, llvmpipe and SwiftShader (float
    // chains of a few dozen operations; the film's cosine is a polynomial, not the GPU's cos).
    Bound b_film{"film fresnel", 2e-5, 4e-6}, b_w{"film weight", 0.0, 0.0}, b_sens{"film sensitivity", 3e-5, 6e-6},
        b_f0{"film schlick f0", 2e-5, 1e-5}, b_at{"alpha_t", 1e-6, 1e-7}, b_s{"anisotropy strength", 1e-6, 1e-7},
        b_D{"anisotropic D", 2e-5, 1e-7}, b_V{"anisotropic V", 2e-5, 1e-7}, b_Di{"aniso D = isotropic", 2e-5, 1e-7},
        b_Vi{"aniso V = isotropic", 2e-5, 1e-7}, b_t{"anisotropy direction", 0.0, 1e-6}, b_dv{"specular D*V", 1e-4, 1e-6},
        b_ls{"ext light specular", 3e-5, 3e-6}, b_ld{"ext light diffuse", 3e-5, 1e-7};
    uint32_t skipped = 0;
    const glm::dvec3 N(0.0, 0.0, 1.0);
    for (uint32_t i = 0; i < cases; ++i) {
        const float* p = &in[28 * i];
        const double c1 = p[3], film = p[8], dmin = p[9], dmax = p[10], tg = p[11], metallic = p[15], str0 = p[16], factor = p[19];
        const Rgb base = {p[12], p[13], p[14]};
        const double d = dmin + (dmax - dmin) * tg, a = ggx_alpha(p[7]);
        std::ostringstream ctx;
        ctx << "case " << i << " cos " << c1 << " film " << film << " thickness " << d << " base " << base[0] << "," << base[1] << ","
            << base[2] << " metallic " << metallic << " roughness " << p[7] << " strength " << str0;
        // A base whose IOR equals the film's flips the second interface's phase between 0 and pi
        // on a rounding: those channels are not compared.
        auto near_film = [&](double f0) { return std::fabs(f0_to_ior(f0) - film) < 1e-3; };
        const Rgb F = film_fresnel(1.0, film, base, d, c1);
        for (int c = 0; c < 3; ++c) {
            if (near_film(base[size_t(c)])) {
                ++skipped;
                continue;
            }
            b_film.check(o(i, 0, c), F[size_t(c)], ctx.str());
            // Schlick's f0 that gives F at this angle with f90 = 0.7 (held at 0 from below).
            const double x5 = std::min(schlick_w(c1), 0.9999);
            b_f0.check(o(i, 2, c), std::max((F[size_t(c)] - 0.7 * x5) / (1.0 - x5), 0.0), ctx.str());
        }
        b_w.check(o(i, 0, 3), d > 0.0 ? factor : 0.0, ctx.str());
        const Rgb S = film_sensitivity(2.0 * d, {0.0, kPi, 4.0 * kPi});
        for (int c = 0; c < 3; ++c) b_sens.check(o(i, 1, c), S[size_t(c)], ctx.str());
        // KHR_materials_anisotropy: alpha_t = mix(alpha, 1, strength^2), alpha_b = alpha.
        const double strength = str0 * p[26];
        b_at.check(o(i, 1, 3), a + (1.0 - a) * str0 * str0, ctx.str());
        b_s.check(o(i, 2, 3), strength, ctx.str());
        const glm::dvec3 V(Vs[i]), L(Ls[i]), H = glm::normalize(V + L);
        const AnisoFrame f = aniso_frame(N, glm::dvec4(p[20], p[21], p[22], p[23]), {p[17], p[18]}, {p[24], p[25]});
        const double at = a + (1.0 - a) * str0 * str0;
        const double NdotV = V.z, NdotL = L.z, NdotH = H.z, VdotH = glm::dot(V, H);
        if (str0 > 0.0) {
            for (int c = 0; c < 3; ++c) b_t.check(o(i, 4, c), f.t[c], ctx.str());
            const double Dt = aniso_D(glm::dot(f.t, H), glm::dot(f.b, H), NdotH, at, a);
            const double Vt = aniso_V(glm::dot(f.t, V), glm::dot(f.b, V), NdotV, glm::dot(f.t, L), glm::dot(f.b, L), NdotL, at, a);
            b_D.check(o(i, 3, 0), Dt, ctx.str());
            b_V.check(o(i, 3, 1), Vt, ctx.str());
            // With alpha_t = alpha_b the lobe is the isotropic GGX of the core specification.
            b_Di.check(o(i, 3, 2), ggx_D(NdotH, a), ctx.str());
            b_Vi.check(o(i, 3, 3), ggx_V(NdotV, NdotL, a), ctx.str());
        }
        // The base's specular lobe with the material's strength (strength x the texel's B).
        const double as = a + (1.0 - a) * strength * strength;
        const double DV = strength > 0.0
                              ? aniso_D(glm::dot(f.t, H), glm::dot(f.b, H), NdotH, as, a) *
                                    aniso_V(glm::dot(f.t, V), glm::dot(f.b, V), NdotV, glm::dot(f.t, L), glm::dot(f.b, L), NdotL, as, a)
                              : ggx_D(NdotH, a) * ggx_V(NdotV, NdotL, a);
        b_dv.check(o(i, 4, 3), DV, ctx.str());
        // hm_ext_light: the core BRDF (dielectric f0 0.04) with the film's Fresnel at VdotH mixed
        // into the dielectric's and the metal's by the film's weight.
        const double w = d > 0.0 ? factor : 0.0;
        const Rgb Fd_film = film_fresnel(1.0, film, {0.04, 0.04, 0.04}, d, VdotH), Fm_film = film_fresnel(1.0, film, base, d, VdotH);
        Rgb Fd, Fm;
        for (int c = 0; c < 3; ++c) {
            Fd[size_t(c)] = schlick(0.04, VdotH) * (1.0 - w) + Fd_film[size_t(c)] * w;
            Fm[size_t(c)] = schlick(base[size_t(c)], VdotH) * (1.0 - w) + Fm_film[size_t(c)] * w;
        }
        const double Fd_max = std::max({Fd[0], Fd[1], Fd[2]});
        bool metal_near = false;
        for (int c = 0; c < 3; ++c) metal_near = metal_near || near_film(base[size_t(c)]);
        if (w > 0.0 && metal_near && metallic > 0.0) continue;
        for (int c = 0; c < 3; ++c) {
            const double F = (1.0 - metallic) * Fd[size_t(c)] + metallic * Fm[size_t(c)];
            b_ls.check(o(i, 5, c), DV * F * NdotL, ctx.str());
            b_ld.check(o(i, 6, c), (1.0 - Fd_max) * base[size_t(c)] * (1.0 - metallic) / kPi * NdotL, ctx.str());
        }
    }
    INFO("skipped channels (base IOR = film IOR): " << skipped);
    CHECK(skipped < cases);
    for (const Bound* b : {&b_film, &b_w, &b_sens, &b_f0, &b_at, &b_s, &b_D, &b_V, &b_Di, &b_Vi, &b_t, &b_dv, &b_ls, &b_ld}) b->report();
}

TEST_CASE("numerics: KHR_materials transmission, volume and dispersion functions against the extensions' equations", "[numerics]") {
    // Directions on the view side (V) and on both sides (L; most behind: N.L < 0), the normal
    // tilted three ways; alphas from the renderer's smallest (0.045^2) to 1.
    const glm::dvec3 normals[3] = {{0, 0, 1}, glm::normalize(glm::dvec3(0.3, -0.2, 1.0)), glm::normalize(glm::dvec3(-0.7, 0.4, 0.6))};
    const double alphas[] = {0.045 * 0.045, 0.04, 0.25, 0.6, 1.0};
    const double iors[] = {1.0, 1.33, 1.5, 2.4};
    const double dispersions[] = {0.0, 0.33, 1.0, 2.04, 10.0};
    auto dir = [](double theta, double phi) {
        return glm::dvec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    };
    // A frame around n: the directions are given relative to it.
    auto frame = [](glm::dvec3 n, glm::dvec3 d) {
        const glm::dvec3 t = glm::normalize(glm::cross(std::fabs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0), n));
        return glm::normalize(d.x * t + d.y * glm::cross(n, t) + d.z * n);
    };
    std::vector<float> in;
    std::vector<glm::dvec3> Ns, Vs, Ls;
    uint32_t cases = 0;
    for (const glm::dvec3& n : normals)
        for (double tv : {0.05, 0.5, 1.0, 1.45})
            for (double tl : {0.3, 1.2, 1.9, 2.4, 2.9, 3.1})
                for (double pl : {0.0, 1.0, 2.5}) {
                    const glm::dvec3 N = n, V = frame(n, dir(tv, 0.4)), L = frame(n, dir(tl, pl));
                    // The dot products the BTDF takes, from float vectors as the shader would have them.
                    const glm::vec3 Nf(N), Vf(V), Lf(L);
                    const glm::dvec3 Hd =
                        glm::normalize(glm::dvec3(Vf) - 2.0 * glm::dot(glm::dvec3(Nf), glm::dvec3(Lf)) * glm::dvec3(Nf) + glm::dvec3(Lf));
                    const double a = alphas[cases % 5], ior = iors[cases % 4], disp = dispersions[(cases / 4) % 5];
                    const float rough = float((cases * 7) % 11) / 10.0f, size = float(64u << (cases % 5)), d = float(cases % 9) * 0.4f;
                    const float att[4] = {float((cases % 5) + 1) / 5.0f, 0.05f + float(cases % 3) * 0.45f, 1.0f,
                                          cases % 6 == 0 ? 0.0f : 0.25f + float(cases % 4)};
                    in.insert(in.end(), {Nf.x,
                                         Nf.y,
                                         Nf.z,
                                         float(a),
                                         Vf.x,
                                         Vf.y,
                                         Vf.z,
                                         float(ior),
                                         Lf.x,
                                         Lf.y,
                                         Lf.z,
                                         float(disp),
                                         float(glm::dot(glm::dvec3(Nf), glm::dvec3(Vf))),
                                         float(glm::dot(glm::dvec3(Nf), glm::dvec3(Lf))),
                                         float(glm::dot(glm::dvec3(Nf), Hd)),
                                         float(glm::dot(Hd, glm::dvec3(Vf))),
                                         float(glm::dot(Hd, glm::dvec3(Lf))),
                                         rough,
                                         size,
                                         d,
                                         att[0],
                                         att[1],
                                         att[2],
                                         att[3]});
                    Ns.push_back(N);
                    Vs.push_back(V);
                    Ls.push_back(L);
                    ++cases;
                }
    const test::Image out = test::render_parity(
        "numerics-transmission", [&](rhi::Device& d) { return numerics::run_numerics(d, "numerics_transmission.comp", in, cases, 3); },
        1e-4f, {}, test::StoredReference::None);  // numbers against the double truth below
    auto o = [&](uint32_t i, uint32_t k, int c) { return double(out.channel(3 * i + k, 0, c)); };
    // The dispersion truth is Cauchy's fit from its definition (A, B from the three lines); the
    // shader uses the text's rounded closed form (523655, 1.5168), 1.5e-5 relative apart at
    // dispersion 10 (measured 1.4e-5): hence that bound.
    // The BTDF's D grows as 1 / alpha^2 near N.H = 1: a float N.H's rounding (6e-8) moves it by up
    // to 3e-8 / alpha^2 relative, 1.5 % at the smallest alpha; hence the BTDF's wider bound.
    Bound b_h{"transmission H_T", 0.0, 2e-6}, b_btdf{"transmission BTDF", 2e-2, 1e-6}, b_vis{"transmission Vis_T", 2e-6, 1e-9},
        b_att{"volume attenuation", 2e-6, 1e-7}, b_lod{"transmission lod", 2e-6, 1e-6}, b_ior{"dispersion iors", 3e-5, 1e-7};
    uint64_t behind = 0, nonzero = 0;
    for (uint32_t i = 0; i < cases; ++i) {
        const float* p = &in[24 * i];
        std::ostringstream ctx;
        ctx << "case " << i << " alpha " << p[3] << " NdotV " << p[12] << " NdotL " << p[13] << " NdotH " << p[14];
        const glm::dvec3 Nf(p[0], p[1], p[2]), Vf(p[4], p[5], p[6]), Lf(p[8], p[9], p[10]);
        const glm::dvec3 H = glm::normalize(Vf - 2.0 * glm::dot(Nf, Lf) * Nf + Lf);
        for (int c = 0; c < 3; ++c) b_h.check(o(i, 0, c), H[c], ctx.str());
        const double btdf = transmission_btdf_dots(p[12], p[13], p[14], p[15], p[16], p[3]);
        b_btdf.check(o(i, 0, 3), btdf, ctx.str());
        behind += p[13] < 0.0f;
        nonzero += btdf > 0.0;
        // Vis_T alone, where the step functions let it through.
        const double vis = btdf > 0.0 ? btdf / ggx_D(p[14], p[3]) : 0.0;
        if (btdf > 0.0) b_vis.check(o(i, 2, 3), vis, ctx.str());
        for (int c = 0; c < 3; ++c) {
            b_att.check(o(i, 1, c), volume_transmittance(p[20 + c], p[23], p[19]), ctx.str());
            const double lambda[3] = {656.27, 587.56, 486.13};
            b_ior.check(o(i, 2, c), dispersion_ior(p[7], p[11], lambda[c]), ctx.str());
        }
        // The reference viewers' blur LOD (docs/material-extensions.md), not the text's.
        b_lod.check(o(i, 1, 3), std::log2(double(p[18])) * p[17] * std::clamp(2.0 * p[7] - 2.0, 0.0, 1.0), ctx.str());
    }
    std::printf("[numerics] transmission grid: %u cases, %llu with the light behind, %llu with a non-zero BTDF\n", cases,
                (unsigned long long)behind, (unsigned long long)nonzero);
    CHECK(nonzero > cases / 4);
    for (const Bound* b : {&b_h, &b_btdf, &b_vis, &b_att, &b_lod, &b_ior}) b->report();
}

namespace {

// The integral of f(h) over the hemisphere around N = +Z (theta = (pi/2) t^2: samples crowd
// near the normal, where narrow lobes are).
template <class F>
double hemisphere(int nt, int nphi, F f) {
    double sum = 0.0;
    for (int i = 0; i < nt; ++i) {
        const double t = (i + 0.5) / nt, th = 0.5 * kPi * t * t, dth = kPi * t / nt;
        for (int j = 0; j < nphi; ++j) {
            const double ph = 2.0 * kPi * (j + 0.5) / nphi;
            sum += f(dir(th, ph)) * std::sin(th) * dth * (2.0 * kPi / nphi);
        }
    }
    return sum;
}

}  // namespace

TEST_CASE("numerics: the extensions' references against numbers from outside the code", "[numerics]") {
    // material_ext_truth.h is written from the extension texts; here its functions meet numbers
    // the texts (or the theory they cite) state, worked independently of it.
    // KHR_materials_ior: the default IOR 1.5 is the core model's F0 of 0.04.
    CHECK(ior_f0(1.5) == Approx(0.04).epsilon(1e-12));
    // KHR_materials_volume: the text defines attenuationColor as the colour white light turns
    // after travelling attenuationDistance.
    CHECK(volume_transmittance(0.3, 2.0, 2.0) == Approx(0.3).epsilon(1e-12));
    // KHR_materials_dispersion: ior is n at the Fraunhofer d line (587.56 nm), and the Abbe number
    // (n_d - 1) / (n_F - n_C) of the result is 20 / dispersion.
    for (double disp : {0.5, 1.0, 10.0}) {
        const double nd = dispersion_ior(1.5, disp, 587.56), nf = dispersion_ior(1.5, disp, 486.13), nc = dispersion_ior(1.5, disp, 656.27);
        CHECK(nd == Approx(1.5).epsilon(1e-12));
        CHECK((nd - 1.0) / (nf - nc) == Approx(20.0 / disp).epsilon(1e-9));
    }
    // Microfacet normalisation (Walter et al. 2007, eq. 4): integral of D(h) NdotH = 1, for the
    // sheen text's Charlie D (Estevez and Kulla 2017) and the anisotropy text's Burley GGX; and
    // Heitz 2014's weak white furnace for the anisotropic Smith Lambda: integral of
    // max(0, v.h) D(h) / (NdotV (1 + Lambda(v))) = 1.
    double worst = 0.0;
    for (double r : {0.3, 0.6, 1.0}) {
        const double ag = sheen_alpha(r);
        worst = std::max(worst, std::fabs(hemisphere(4000, 8, [&](glm::dvec3 h) { return charlie_D(h.z, ag) * h.z; }) - 1.0));
    }
    for (auto [at, ab] : {std::pair{0.1, 0.3}, std::pair{0.5, 0.2}, std::pair{0.8, 0.8}}) {
        worst = std::max(worst, std::fabs(hemisphere(3000, 512, [&](glm::dvec3 h) { return aniso_D(h.x, h.y, h.z, at, ab) * h.z; }) - 1.0));
        for (const glm::dvec3 v : {dir(0.4, 0.3), dir(1.2, 2.0)}) {
            const double lambda = aniso_lambda(v.x, v.y, v.z, at, ab);
            const double w = hemisphere(3000, 512, [&](glm::dvec3 h) {
                return std::max(0.0, glm::dot(v, h)) * aniso_D(h.x, h.y, h.z, at, ab) / (v.z * (1.0 + lambda));
            });
            worst = std::max(worst, std::fabs(w - 1.0));
        }
    }
    std::printf("[numerics] extension lobes: worst |normalisation or weak furnace - 1| %.3g\n", worst);
    CHECK(worst < 1e-5);  // measured 3.4e-7: the quadrature, not the formulas
    // The split sum of ggx_dfg head on at roughness 1: 1 - ln 2 in closed form
    // (numerics_shader_test.cpp works it from Appendix B).
    double A = 0.0, B = 0.0;
    ggx_dfg(1.0, 1.0, A, B, 256);
    std::printf("[numerics] ggx_dfg head on at roughness 1: A + B = %.6f (1 - ln 2 = %.6f)\n", A + B, 1.0 - std::log(2.0));
    CHECK(A + B == Approx(1.0 - std::log(2.0)).margin(1e-4));  // 256 x 256 strata: measured 2e-6
}
