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

#include "material_ext_truth.h"
#include "numerics_common.h"
#include "../../renderer/src/sheen_albedo_table.h"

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
    // The table the renderer uploads ahead of its records (renderer/src/sheen_albedo_table.h).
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
