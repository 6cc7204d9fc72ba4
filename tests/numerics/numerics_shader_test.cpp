// Issue 7, part 1: the real GLSL functions of shaders/common/ (brdf, normal, parity, tonemap,
// shadow) run in compute shaders (tests/shaders/numerics_*.comp) over dense grids that include
// the edges, on every backend. Each output is compared with a double-precision C++ reference of
// the same formula with the same clamps (stated error bounds below), must be finite, and must be
// bit-identical across backends (test::render_parity over the output buffer).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "hm/renderer/camera.h"
#include "numerics_common.h"

using namespace hm;
using numerics::kDenorm;
using numerics::kInf;
using numerics::kNaN;

namespace {

constexpr double kPi = 3.14159265358979323846;

// |gpu - ref| <= rel * |ref| + abs for every checked value; records the largest errors seen.
struct Bound {
    const char* name;
    double rel, abs;
    double max_rel = 0.0, max_abs = 0.0;
    uint64_t checked = 0, failures = 0;
    std::string first_failure;

    // `tol` >= 0: this value's own bound in place of rel * |ref| + abs (a bound that depends on
    // the inputs, as the shadow coordinates' does).
    void check(double gpu, double ref, const std::string& ctx, double tol = -1.0) {
        ++checked;
        const double err = std::fabs(gpu - ref);
        // Vulkan lets an implementation flush denormals to zero (float controls; SwiftShader
        // does, Mesa does not): a denormal reference accepts 0.
        const bool flushed = gpu == 0.0 && ref != 0.0 && std::fabs(ref) < double(FLT_MIN);
        const double allowed = tol >= 0.0 ? tol : rel * std::fabs(ref) + abs;
        const bool ok = std::isfinite(gpu) && (err <= allowed || flushed);
        max_abs = std::max(max_abs, err);
        if (std::fabs(ref) > abs / std::max(rel, 1e-300)) max_rel = std::max(max_rel, err / std::fabs(ref));
        if (!ok && failures++ == 0) {
            std::ostringstream s;
            s.precision(9);
            s << name << ": gpu " << gpu << " ref " << ref << " (" << ctx << ")";
            first_failure = s.str();
        }
    }
    void report() const {
        std::printf("[numerics] %-28s %8llu values, max rel err %.3g, max abs err %.3g (bound %.3g rel + %.3g abs), %llu outside\n", name,
                    (unsigned long long)checked, max_rel, max_abs, rel, abs, (unsigned long long)failures);
        INFO(first_failure);
        CHECK(failures == 0);
    }
};

test::Image parity_run(const std::string& name, const std::string& shader, const std::vector<float>& in, uint32_t cases, uint32_t outs,
                       bool shadow = false) {
    // No stored reference: the outputs are numbers, each checked against its double-precision truth.
    test::Image img = test::render_parity(
        name, [&](rhi::Device& d) { return numerics::run_numerics(d, shader, in, cases, outs, shadow); }, 0.0f, {},
        test::StoredReference::None);
    std::string where;
    INFO(name << ": first non-finite output at " << where);
    CHECK(test::all_finite(img, &where));
    if (!where.empty()) UNSCOPED_INFO(name << ": non-finite output at " << where);
    return img;
}

glm::vec4 out4(const test::Image& img, uint32_t i) {
    return {img.channel(i, 0, 0), img.channel(i, 0, 1), img.channel(i, 0, 2), img.channel(i, 0, 3)};
}

// ---- double references, same formulas and clamps as shaders/common -----------------------
constexpr double kMinRoughness = 0.045, kMinNdotV = 1e-4;  // HM_MIN_ROUGHNESS, HM_MIN_NDOTV
double ref_alpha(double r) {
    const double c = std::clamp(r, kMinRoughness, 1.0);
    return c * c;
}
double ref_D(double NdotH, double a) {
    const double a2 = a * a, d = NdotH * NdotH * (a2 - 1.0) + 1.0;
    return a2 / (kPi * d * d);
}
double ref_V(double NdotV, double NdotL, double a) {
    const double a2 = a * a;
    const double denom = NdotL * std::sqrt(NdotV * NdotV * (1.0 - a2) + a2) + NdotV * std::sqrt(NdotL * NdotL * (1.0 - a2) + a2);
    return denom > 0.0 ? 0.5 / denom : 0.0;
}
double ref_F(double f0, double VdotH) { return f0 + (1.0 - f0) * std::pow(std::clamp(1.0 - VdotH, 0.0, 1.0), 5.0); }

}  // namespace

TEST_CASE("numerics: BRDF functions over the edge grid", "[numerics]") {
    // NdotV / NdotL / NdotH at 0, 1e-7 and 1 and in between (NdotV also negative: the forward
    // pass clamps it to HM_MIN_NDOTV); perceptual roughness 0, 1e-4 and 1 and in between.
    const std::vector<float> dots = {0.0f, 1e-7f, 1e-4f, 1e-2f, 0.1f, 0.3f, 0.5f, 0.7071f, 0.9f, 0.99f, 0.9999f, 0.99999988f, 1.0f};
    std::vector<float> ndotv = dots;
    ndotv.insert(ndotv.begin(), {-1.0f, -1e-7f});
    const std::vector<float> rough = {0.0f, 1e-4f, 0.01f, 0.045f, 0.1f, 0.25f, 0.5f, 0.75f, 1.0f};
    const float f0s[4][3] = {{0.04f, 0.04f, 0.04f}, {1.0f, 0.71f, 0.29f}, {1.0f, 1.0f, 1.0f}, {0.0f, 0.0f, 0.0f}};
    std::vector<float> in;
    uint32_t cases = 0;
    for (float v : ndotv)
        for (float l : dots)
            for (float h : dots)
                for (float r : rough) {
                    const float vh = dots[(cases * 7u + 3u) % dots.size()];
                    const float* f0 = f0s[cases % 4];
                    in.insert(in.end(), {v, l, h, vh, r, f0[0], f0[1], f0[2]});
                    ++cases;
                }
    const test::Image out = parity_run("numerics-brdf", "numerics_brdf.comp", in, cases, 4);

    // Bounds. D: the float formula d = fma(NdotH^2, a^2 - 1, 1) cancels near NdotH = 1 (d -> a^2),
    // the error of (a^2 - 1) and NdotH^2 relative to d is at most ~2 ulp(1) / a^2; see docs/numerics.md.
    Bound b_alpha{"hm_alpha", 2e-7, 0.0}, b_D{"D_GGX", 2e-4, 0.0}, b_V{"V_SmithGGXCorrelated", 4e-6, 0.0},
        b_Vc{"V (NdotV clamped)", 4e-6, 0.0}, b_F{"F_Schlick", 4e-6, 1e-7}, b_spec{"hm_specular_brdf", 2e-4, 1e-30},
        b_rad{"D*V*NdotL", 2e-4, 1e-30}, b_lambert{"Fd_Lambert", 1e-7, 0.0};
    for (uint32_t i = 0; i < cases; ++i) {
        const float* p = &in[8 * i];
        const double v = p[0], l = p[1], h = p[2], vh = p[3], r = p[4];
        std::ostringstream ctx;
        ctx.precision(9);
        ctx << "NdotV " << v << " NdotL " << l << " NdotH " << h << " VdotH " << vh << " roughness " << r;
        const glm::vec4 o0 = out4(out, 4 * i), o1 = out4(out, 4 * i + 1), o2 = out4(out, 4 * i + 2), o3 = out4(out, 4 * i + 3);
        const double a = ref_alpha(r), vc = std::max(v, kMinNdotV);
        b_alpha.check(o0.x, a, ctx.str());
        b_D.check(o0.y, ref_D(h, a), ctx.str());
        if (v >= 0.0) b_V.check(o0.z, ref_V(v, l, a), ctx.str());
        b_Vc.check(o0.w, ref_V(vc, l, a), ctx.str());
        for (int c = 0; c < 3; ++c) {
            b_F.check(o1[c], ref_F(p[5 + c], vh), ctx.str());
            b_spec.check(o2[c], ref_D(h, a) * ref_V(vc, l, a) * ref_F(p[5 + c], vh), ctx.str());
        }
        if (v >= 0.0) b_spec.check(o2.w, ref_D(h, a) * ref_V(v, l, a) * ref_F(p[5], vh), ctx.str());
        b_lambert.check(o1.w, 1.0 / kPi, ctx.str());
        b_rad.check(o3.x, ref_D(h, a) * ref_V(vc, l, a) * l, ctx.str());
    }
    for (const Bound* b : {&b_alpha, &b_D, &b_V, &b_Vc, &b_F, &b_spec, &b_rad, &b_lambert}) b->report();
    // The clamps hold: no value of the per-lux radiance factor exceeds the analytic maximum
    // 1 / (2 pi a^3) at a = HM_MIN_ROUGHNESS^2 (D <= 1 / (pi a^2), V * NdotL <= 0.5 / a).
    const double a_min = kMinRoughness * kMinRoughness, rad_max = 1.0 / (2.0 * kPi * a_min * a_min * a_min);
    double largest = 0.0;
    for (uint32_t i = 0; i < cases; ++i) largest = std::max(largest, double(out4(out, 4 * i + 3).x));
    std::printf("[numerics] largest D*V*NdotL %.6g, bound %.6g\n", largest, rad_max);
    CHECK(largest <= rad_max * 1.0001);
}

TEST_CASE("numerics: normal decode, hm_normalize and hm_perturb_normal over the edge grid", "[numerics]") {
    const std::vector<float> tex = {0.0f, 1.0f / 255.0f, 0.25f, 0.5f, 128.0f / 255.0f, 1.0f};
    const std::vector<float> scales = {0.0f, 1.0f, 2.0f, -1.0f};
    // Geometric normals: zero, denormal, too small to normalise in float, tiny, unit, large,
    // the largest half value.
    const std::vector<glm::vec3> normals = {{0, 0, 0},
                                            {kDenorm, 0, 0},
                                            {0, kDenorm, kDenorm},
                                            {1e-20f, 0, 0},
                                            {0, 1e-19f, 1e-19f},
                                            {1e-10f, 0, 0},
                                            {0, 0, 1},
                                            {0, 1, 0},
                                            {1, 1, 1},
                                            {-3, 4, 0},
                                            {0.2f, -0.9f, 0.1f},
                                            {1e10f, 0, 1e10f},
                                            {0, 65504.0f, 0},
                                            {65504.0f, 65504.0f, 65504.0f}};
    // Tangents: zero, denormal, handedness 0, parallel to +Z (the normal of several cases),
    // nearly parallel, short but usable, regular, mirrored.
    const std::vector<glm::vec4> tangents = {{0, 0, 0, 0},  {0, 0, 0, 1},           {kDenorm, 0, 0, 1}, {1, 0, 0, 0},
                                             {0, 0, 1, 1},  {1e-7f, 0, 1, 1},       {1e-4f, 0, 0, 1},   {1, 0, 0, 1},
                                             {1, 0, 0, -1}, {0.6f, 0.0f, -0.8f, 1}, {0, 1, 0, -1}};
    std::vector<float> in;
    uint32_t cases = 0;
    for (const auto& n : normals)
        for (const auto& t : tangents)
            for (float s : scales)
                for (size_t k = 0; k < tex.size() * tex.size(); ++k) {
                    const float tx = tex[k % tex.size()], ty = tex[k / tex.size()], tz = tex[(cases / 36 + k / 7) % tex.size()];
                    in.insert(in.end(), {tx, ty, tz, s, n.x, n.y, n.z, 0.0f, t.x, t.y, t.z, t.w});
                    ++cases;
                }
    const test::Image out = parity_run("numerics-normal", "numerics_normal.comp", in, cases, 4);

    Bound b_rgb{"hm_decode_normal_rgb", 0.0, 1e-7}, b_bc5{"hm_decode_normal_bc5", 0.0, 5e-7}, b_norm{"hm_normalize", 0.0, 1e-6},
        b_pert{"hm_perturb_normal", 0.0, 2e-6};
    for (uint32_t i = 0; i < cases; ++i) {
        const float* p = &in[12 * i];
        std::ostringstream ctx;
        ctx.precision(9);
        ctx << "texel (" << p[0] << ", " << p[1] << ", " << p[2] << ") scale " << p[3] << " normal (" << p[4] << ", " << p[5] << ", "
            << p[6] << ") tangent (" << p[8] << ", " << p[9] << ", " << p[10] << ", " << p[11] << ")";
        const glm::dvec3 nrgb(2.0 * p[0] - 1.0, 2.0 * p[1] - 1.0, 2.0 * p[2] - 1.0);
        const glm::dvec3 ts(nrgb.x * p[3], nrgb.y * p[3], nrgb.z);
        const glm::dvec2 xy(2.0 * p[0] - 1.0, 2.0 * p[1] - 1.0);
        const glm::dvec3 bc5(xy.x * p[3], xy.y * p[3], std::sqrt(std::max(0.0, 1.0 - glm::dot(xy, xy))));
        const glm::dvec3 g(p[4], p[5], p[6]);
        const double len2 = glm::dot(g, g);
        const glm::dvec3 N = len2 > 1e-30 ? g / std::sqrt(len2) : glm::dvec3(0.0);  // hm_normalize's guard
        // hm_perturb_normal: Gram-Schmidt, degenerate-tangent guard, zero-result guard.
        glm::dvec3 pert = N;
        const glm::dvec3 T0(p[8], p[9], p[10]);
        const glm::dvec3 t = T0 - N * glm::dot(N, T0);
        if (!(glm::dot(t, t) < 1e-12 || std::fabs(p[11]) < 0.5)) {
            const glm::dvec3 T = t / std::sqrt(glm::dot(t, t));
            const glm::dvec3 B = glm::cross(N, T) * (p[11] > 0 ? 1.0 : -1.0);
            const glm::dvec3 n = T * ts.x + B * ts.y + N * ts.z;
            const double l2 = glm::dot(n, n);
            if (l2 > 1e-30) pert = n / std::sqrt(l2);
        }
        const glm::vec4 o0 = out4(out, 4 * i), o1 = out4(out, 4 * i + 1), o2 = out4(out, 4 * i + 2), o3 = out4(out, 4 * i + 3);
        for (int c = 0; c < 3; ++c) {
            b_rgb.check(o0[c], ts[c], ctx.str());
            b_bc5.check(o1[c], bc5[c], ctx.str());
            b_norm.check(o2[c], N[c], ctx.str());
            b_pert.check(o3[c], pert[c], ctx.str());
        }
    }
    for (const Bound* b : {&b_rgb, &b_bc5, &b_norm, &b_pert}) b->report();
}

TEST_CASE("numerics: tonemapping curves over HDR, non-finite and half-float-limit inputs", "[numerics]") {
    const std::vector<float> values = {kNaN, kInf, -kInf, -1.0f,  -0.0f, 0.0f, kDenorm,  1e-7f,    1e-3f, 0.18f, 0.5f,
                                       1.0f, 2.0f, 10.0f, 100.0f, 1e3f,  1e4f, 65504.0f, 65520.0f, 1e5f,  1e10f, 3.4e38f};
    const std::vector<float> exposures = {0.0f, 1e-4f, 1.0f, 16.0f, 1e4f};
    std::vector<float> in;
    uint32_t cases = 0;
    for (float e : exposures)
        for (size_t r = 0; r < values.size(); ++r)
            for (size_t g = 0; g < values.size(); ++g) {
                in.insert(in.end(), {values[r], values[g], values[(r + 2 * g) % values.size()], e});
                ++cases;
            }
    const test::Image out = parity_run("numerics-tonemap", "numerics_tonemap.comp", in, cases, 3);

    const auto sanitize = [](double v) { return std::isnan(v) ? 0.0 : std::clamp(v, 0.0, 65504.0); };
    const auto narkowicz = [](double x) { return std::clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0); };
    const auto hill = [](glm::dvec3 c) {
        const glm::dmat3 in_m(0.59719f, 0.07600f, 0.02840f, 0.35458f, 0.90834f, 0.13383f, 0.04823f, 0.01566f, 0.83777f);
        const glm::dmat3 out_m(1.60475f, -0.10208f, -0.00327f, -0.53108f, 1.10813f, -0.07276f, -0.07367f, -0.00605f, 1.07602f);
        glm::dvec3 v = in_m * c;
        for (int k = 0; k < 3; ++k) {
            const double a = v[k] * (v[k] + double(0.0245786f)) - double(0.000090537f);
            const double b = v[k] * (double(0.983729f) * v[k] + double(0.4329510f)) + double(0.238081f);
            v[k] = a / b;
        }
        return glm::clamp(out_m * v, 0.0, 1.0);
    };
    // Display values in [0, 1]: absolute bounds. Hill's fit cancels (a = v^2 + 0.0246 v - 9e-5 has a
    // root at v = 0.0034 and out_m has negative weights), so its bound is absolute, not relative.
    Bound b_san{"hm_sanitize", 0.0, 0.0}, b_nark{"aces_narkowicz (hm_tonemap 0)", 1e-6, 1e-7},
        b_hill{"aces_hill (hm_tonemap 1)", 0.0, 2e-6};
    for (uint32_t i = 0; i < cases; ++i) {
        const float* p = &in[4 * i];
        std::ostringstream ctx;
        ctx.precision(9);
        ctx << "hdr (" << p[0] << ", " << p[1] << ", " << p[2] << ") exposure " << p[3];
        const glm::dvec3 s(sanitize(p[0]), sanitize(p[1]), sanitize(p[2]));
        // hm_tonemap multiplies the sanitised value by the exposure in float.
        const glm::dvec3 x(float(float(s.x) * p[3]), float(float(s.y) * p[3]), float(float(s.z) * p[3]));
        const glm::dvec3 h = hill(x);
        const glm::vec4 o0 = out4(out, 3 * i), o1 = out4(out, 3 * i + 1), o2 = out4(out, 3 * i + 2);
        for (int c = 0; c < 3; ++c) {
            b_san.check(o0[c], s[c], ctx.str());
            b_nark.check(o1[c], narkowicz(x[c]), ctx.str());
            b_hill.check(o2[c], h[c], ctx.str());
        }
    }
    for (const Bound* b : {&b_san, &b_nark, &b_hill}) b->report();
}

TEST_CASE("numerics: hm_sanitize keeps its explicit NaN test in the compiled shader", "[numerics]") {
    // GLSL leaves clamp(NaN) undefined. Mesa (LLVM minnum/maxnum) happens to return 0, so on
    // lavapipe / llvmpipe the NaN inputs above pass even without the isnan selection; drivers
    // that lower max(a, b) to a compare-and-select return NaN. Hence this structural check:
    // the SPIR-V of numerics_tonemap.comp (which includes tonemap.glsl) must contain OpIsNan.
    const auto& words = test::test_spirv("numerics_tonemap.comp");
    bool has_isnan = false;
    for (size_t i = 5; i < words.size();) {
        const uint32_t count = words[i] >> 16, opcode = words[i] & 0xffffu;
        if (opcode == 156u) has_isnan = true;  // OpIsNan
        if (count == 0) break;
        i += count;
    }
    CHECK(has_isnan);
}

TEST_CASE("numerics: cascade selection, shadow coordinates and PCF edges", "[numerics]") {
    const glm::vec4 splits(2.0f, 8.0f, 30.0f, 1e30f);
    const std::vector<float> depths = {kNaN, -kInf,      -1.0f,      0.0f,  1e-7f, 1.9999999f, 2.0f, 2.0000002f,
                                       8.0f, 8.0000005f, 29.999998f, 30.0f, 1e5f,  1e30f,      kInf};
    // Light view-projections as the renderer builds them: reverse-Z ortho * lookAt, near the
    // origin and at 1e5 units from it.
    std::vector<glm::mat4> vps;
    for (glm::vec3 c : {glm::vec3(0.0f), glm::vec3(1e-3f, 0.0f, 1e-3f), glm::vec3(1e5f, 10.0f, -1e5f)}) {
        const glm::vec3 L = glm::normalize(glm::vec3(0.3f, -1.0f, 0.2f));
        const glm::mat4 view = glm::lookAt(c - L * 50.0f, c, glm::vec3(0, 1, 0));
        vps.push_back(renderer::ortho_reverse_z(-10.0f, 10.0f, -10.0f, 10.0f, 0.0f, 100.0f) * view);
    }
    const std::vector<glm::vec3> offsets_n = {{0, 0, 0}, {0, 1, 0}, {0.577f, 0.577f, 0.577f}};
    const std::vector<float> offsets = {0.0f, 1e-3f, 0.05f};
    const std::vector<glm::vec3> rel = {{0, 0, 0},  {1e-3f, 0, 0}, {9.99f, 0, 0}, {-9.99f, 3, 2},
                                        {30, 0, 0}, {0, 49.9f, 0}, {0, -60, 0},   {2, 5, -7}};
    std::vector<float> in;
    uint32_t cases = 0;
    for (size_t m = 0; m < vps.size(); ++m) {
        const glm::vec3 c = m == 0 ? glm::vec3(0.0f) : (m == 1 ? glm::vec3(1e-3f, 0.0f, 1e-3f) : glm::vec3(1e5f, 10.0f, -1e5f));
        for (const auto& r : rel)
            for (const auto& n : offsets_n)
                for (float off : offsets) {
                    const float depth = depths[cases % depths.size()];
                    const float count = float(cases % 5);
                    const glm::vec3 w = c + r;
                    in.insert(in.end(), {depth, count, off, float(cases % 2), splits.x, splits.y, splits.z, splits.w, w.x, w.y, w.z, 0.0f,
                                         n.x, n.y, n.z, 0.0f});
                    for (int col = 0; col < 4; ++col) in.insert(in.end(), {vps[m][col][0], vps[m][col][1], vps[m][col][2], vps[m][col][3]});
                    ++cases;
                }
    }
    const test::Image out = parity_run("numerics-shadow", "numerics_shadow.comp", in, cases, 2, true);

    // Coordinates: error relative to the size of the terms summed (cond = sum |M_ij x_j|): the
    // fma chain rounds at most 4 times, each within 0.5 ulp of the running sum. Each component
    // has its own bound (Bound::check's tol); rel and abs below only label the report.
    Bound b_coord{"hm_shadow_coord (4 ulp of terms)", 0.0, 0.0}, b_cascade{"hm_select_cascade", 0.0, 0.0}, b_pcf{"hm_pcf", 0.0, 0.0};
    uint32_t pcf_ambiguous = 0;
    double worst_cond_ratio = 0.0;
    for (uint32_t i = 0; i < cases; ++i) {
        const float* p = &in[32 * i];
        std::ostringstream ctx;
        ctx.precision(9);
        ctx << "depth " << p[0] << " count " << p[1] << " world (" << p[8] << ", " << p[9] << ", " << p[10] << ") N (" << p[12] << ", "
            << p[13] << ", " << p[14] << ") offset " << p[2];
        uint32_t cascade = 0;
        for (uint32_t k = 0; k + 1 < uint32_t(p[1]); ++k)
            if (p[0] > p[4 + k]) cascade = k + 1;
        const glm::vec4 o0 = out4(out, 2 * i), o1 = out4(out, 2 * i + 1);
        b_cascade.check(o0.x, cascade, ctx.str());
        glm::dmat4 M;
        for (int col = 0; col < 4; ++col)
            for (int row = 0; row < 4; ++row) M[col][row] = p[16 + 4 * col + row];
        // The offset position is formed in float (fma), as the shader does.
        const glm::dvec4 x(std::fma(p[12], p[2], p[8]), std::fma(p[13], p[2], p[9]), std::fma(p[14], p[2], p[10]), 1.0);
        const glm::dvec4 clip = M * x;
        const glm::dvec3 ndc = glm::dvec3(clip) / clip.w;
        const glm::dvec3 coord(ndc.x * 0.5 + 0.5, ndc.y * 0.5 + 0.5, ndc.z);
        glm::dvec3 tols;
        for (int k = 0; k < 3; ++k) {
            double cond = 0.0;
            for (int j = 0; j < 4; ++j) cond += std::fabs(M[j][k] * x[j]);
            const double scale = k < 2 ? 0.5 : 1.0;
            tols[k] = 4.0 * 5.96e-8 * (cond / std::fabs(clip.w)) * scale + 1e-7;
            worst_cond_ratio = std::max(worst_cond_ratio, std::fabs(o1[k] - coord[k]) / tols[k]);
            b_coord.check(o1[k], coord[k], ctx.str() + " coord component " + std::to_string(k), tols[k]);
        }
        // PCF against a map cleared to 0.5, 3x3 taps: outside [0,1]^2 or z outside (0,1] -> 1 (lit);
        // inside: lit iff z >= 0.5 (GREATER_OR_EQUAL, reverse-Z). Clamp-to-edge keeps taps inside.
        // The expectation comes from the reference coordinates, not the GPU's: where the reference
        // lies within its bound of a decision edge (x or y at 0 or 1, z at 0, 0.5 or 1), either
        // side is right and the case is counted, not checked.
        const auto near_edge = [](double v, double e, double tol) { return std::fabs(v - e) <= tol; };
        const bool ambiguous = near_edge(coord.x, 0.0, tols.x) || near_edge(coord.x, 1.0, tols.x) || near_edge(coord.y, 0.0, tols.y) ||
                               near_edge(coord.y, 1.0, tols.y) || near_edge(coord.z, 0.0, tols.z) || near_edge(coord.z, 0.5, tols.z) ||
                               near_edge(coord.z, 1.0, tols.z);
        const bool outside = coord.x < 0.0 || coord.y < 0.0 || coord.x > 1.0 || coord.y > 1.0 || coord.z <= 0.0 || coord.z > 1.0;
        // At an edge the result must still be hm_pcf's for the coordinate it was given (that
        // coordinate is checked above): lit iff the GPU's z >= 0.5 inside the map, 1 outside.
        const bool gpu_outside = o1.x < 0.0f || o1.y < 0.0f || o1.x > 1.0f || o1.y > 1.0f || o1.z <= 0.0f || o1.z > 1.0f;
        if (ambiguous) {
            ++pcf_ambiguous;
            b_pcf.check(o0.y, gpu_outside ? 1.0 : (o1.z >= 0.5f ? 1.0 : 0.0), ctx.str() + " (at a decision edge)");
        } else {
            b_pcf.check(o0.y, outside ? 1.0 : (coord.z >= 0.5 ? 1.0 : 0.0), ctx.str());
        }
    }
    std::printf(
        "[numerics] hm_shadow_coord: largest error / (4 ulp of the summed terms) = %.3g; hm_pcf: %u of %u cases at a decision edge\n",
        worst_cond_ratio, pcf_ambiguous, cases);
    CHECK(worst_cond_ratio <= 1.0);
    // Most PCF results are checked against the reference coordinates (the grid puts some on the
    // edges on purpose: the cascade's centre has z = 0.5 exactly).
    CHECK(pcf_ambiguous * 4 < cases);
    for (const Bound* b : {&b_cascade, &b_coord, &b_pcf}) b->report();
}

namespace {

// Numerical integration over the half-vector hemisphere around N = +Z for a view at NdotV mu:
// sum of f(h, l) * dω_h, with theta = (pi/2) t^2 so the samples crowd where a narrow lobe is.
template <class F>
double integrate_h(double mu, int nt, int nphi, F f) {
    const glm::dvec3 v(std::sqrt(std::max(0.0, 1.0 - mu * mu)), 0.0, mu);
    double sum = 0.0;
    for (int i = 0; i < nt; ++i) {
        const double t = (i + 0.5) / nt, th = 0.5 * kPi * t * t, dth = kPi * t / nt;
        for (int j = 0; j < nphi; ++j) {
            const double ph = kPi * (j + 0.5) / nphi, dph = kPi / nphi;  // 0..pi, doubled: symmetric about the view plane
            const glm::dvec3 h(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
            const glm::dvec3 l = 2.0 * glm::dot(v, h) * h - v;
            sum += 2.0 * f(v, h, l) * std::sin(th) * dth * dph;
        }
    }
    return sum;
}

// The split-sum terms (Karis 2013): the specular lobe's directional albedo for F0 = 1 split into
// the F0 scale A and the bias B, by integration of the references over l (dω_l = 4 VdotH dω_h).
std::pair<double, double> split_sum(double mu, double roughness) {
    const double a = ref_alpha(roughness);
    double A = 0.0, B = 0.0;
    const auto lobe = [&](glm::dvec3 v, glm::dvec3 h, glm::dvec3 l, bool bias) {
        const double vh = glm::dot(v, h);
        if (l.z <= 0.0 || vh <= 0.0) return 0.0;
        const double fc = std::pow(1.0 - vh, 5.0);
        return ref_D(h.z, a) * ref_V(mu, l.z, a) * l.z * 4.0 * vh * (bias ? fc : 1.0 - fc);
    };
    A = integrate_h(mu, 3000, 256, [&](glm::dvec3 v, glm::dvec3 h, glm::dvec3 l) { return lobe(v, h, l, false); });
    B = integrate_h(mu, 3000, 256, [&](glm::dvec3 v, glm::dvec3 h, glm::dvec3 l) { return lobe(v, h, l, true); });
    return {A, B};
}

}  // namespace

TEST_CASE("numerics: the double references against numbers from outside the code", "[numerics]") {
    // The references above are re-typed from the shaders on purpose (same clamps, same
    // precision questions). Here they meet numbers that come from elsewhere.
    // (1) glTF 2.0 Appendix B's closed forms at sample points, worked by hand from the text:
    // D(NdotH = 1) = 1 / (pi alpha^2); V(1, 1) = 0.5 / (1 + 1) = 0.25 for every alpha;
    // F(VdotH = 1) = F0, F(VdotH = 0) = 1, F(VdotH = 0.5) = F0 + (1 - F0) / 32.
    for (double a : {0.01, 0.09, 0.25, 1.0}) {
        CHECK(ref_D(1.0, a) == Approx(1.0 / (kPi * a * a)).epsilon(1e-12));
        CHECK(ref_V(1.0, 1.0, a) == Approx(0.25).epsilon(1e-12));
    }
    for (double f0 : {0.04, 0.5, 1.0}) {
        CHECK(ref_F(f0, 1.0) == Approx(f0).epsilon(1e-12));
        CHECK(ref_F(f0, 0.0) == Approx(1.0).epsilon(1e-12));
        CHECK(ref_F(f0, 0.5) == Approx(f0 + (1.0 - f0) / 32.0).epsilon(1e-12));
    }
    // (2) The microfacet normalisation (Walter et al. 2007, "Microfacet Models for Refraction",
    // eq. 4): the projected microfacet area is the macro surface's, integral of D(h) NdotH = 1.
    // (3) Heitz 2014 ("Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs",
    // JCGT 3(2), the weak white furnace, section 4): integral of G1(v) max(0, v.h) D(h) / NdotV
    // = 1. G1 is read from the height-correlated V with l = N (Lambda(N) = 0): G1(v) = 4 NdotV V(NdotV, 1).
    double worst_norm = 0.0, worst_furnace = 0.0;
    for (double r : {0.2, 0.45, 0.7, 1.0}) {
        const double a = ref_alpha(r);
        const double norm = integrate_h(1.0, 4000, 8, [&](glm::dvec3, glm::dvec3 h, glm::dvec3) { return ref_D(h.z, a) * h.z; });
        worst_norm = std::max(worst_norm, std::fabs(norm - 1.0));
        for (double mu : {0.1, 0.5, 0.9}) {
            const double g1 = 4.0 * mu * ref_V(mu, 1.0, a);
            const double furnace = integrate_h(mu, 3000, 256, [&](glm::dvec3 v, glm::dvec3 h, glm::dvec3) {
                return g1 * std::max(0.0, glm::dot(v, h)) * ref_D(h.z, a) / mu;
            });
            worst_furnace = std::max(worst_furnace, std::fabs(furnace - 1.0));
        }
    }
    std::printf("[numerics] D normalisation: worst |integral - 1| %.3g; weak white furnace: worst |integral - 1| %.3g\n", worst_norm,
                worst_furnace);
    CHECK(worst_norm < 1e-6);     // measured 5e-8: the quadrature
    CHECK(worst_furnace < 1e-6);  // measured 4e-8
    // (4) The split-sum terms (Karis 2013, "Real Shading in Unreal Engine 4": A scales F0, B is
    // added) from the references, at two points worked in closed form from the text:
    // at roughness 1 (alpha = 1: D = 1 / pi, and sqrt(mu^2 (1 - a^2) + a^2) = 1) seen head on
    // (v = N: l at twice the half vector's angle theta, NdotL = cos 2 theta, VdotH = cos theta),
    //   A + B = integral over theta < pi/4 of (1/pi) (0.5 / (1 + cos 2 theta)) cos 2 theta
    //           4 cos theta 2 pi sin theta d theta = integral of 2 sin 2 theta - 2 tan theta
    //         = 1 - ln 2 = 0.30685;
    // and at roughness 0 (clamped to HM_MIN_ROUGHNESS, nearly a mirror) A = 1, B = 0 head on.
    // (Karis 2014's mobile fit of the LUT, "Physically Based Shading on Mobile", gives 0.452 at
    // roughness 1 for every NdotV: a fit too coarse there to check against.)
    const auto [A1, B1] = split_sum(1.0, 1.0);
    std::printf("[numerics] split sum head on at roughness 1: A + B = %.6f (closed form 1 - ln 2 = %.6f)\n", A1 + B1, 1.0 - std::log(2.0));
    CHECK(A1 + B1 == Approx(1.0 - std::log(2.0)).margin(1e-5));
    const auto [A0, B0] = split_sum(1.0, 0.0);  // roughness 0 is clamped to HM_MIN_ROUGHNESS: nearly a mirror
    CHECK(A0 == Approx(1.0).margin(2e-3));
    CHECK(B0 == Approx(0.0).margin(2e-3));
}
