// The KHR_materials_* equations (KhronosGroup/glTF, extensions/2.0/Khronos/KHR_materials_ior,
// _specular, _clearcoat, _sheen) in double precision: the truth the numerics grid
// (tests/numerics/numerics_material_ext_test.cpp) and the rendered spheres
// (tests/renderer/material_ext_test.cpp) are checked against. Written from the extension texts,
// not from shaders/common/material_ext.glsl; the two clamps the renderer adds (roughness >=
// 0.045, sheen roughness >= 0.07; docs/material-extensions.md) are applied here as there.
#pragma once

#include <algorithm>
#include <cmath>

namespace hm::test::matext {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kMinRoughness = 0.045, kMinSheenRoughness = 0.07;

inline double ior_f0(double ior) { return ior == 0.0 ? 1.0 : std::pow((ior - 1.0) / (ior + 1.0), 2.0); }
inline double schlick_w(double c) { return std::pow(std::clamp(1.0 - c, 0.0, 1.0), 5.0); }
inline double ggx_alpha(double r) { return std::pow(std::clamp(r, kMinRoughness, 1.0), 2.0); }
inline double ggx_D(double NdotH, double a) {
    const double a2 = a * a, d = NdotH * NdotH * (a2 - 1.0) + 1.0;
    return a2 / (kPi * d * d);
}
inline double ggx_V(double NdotV, double NdotL, double a) {
    const double a2 = a * a;
    return 0.5 / (NdotL * std::sqrt(NdotV * NdotV * (1.0 - a2) + a2) + NdotV * std::sqrt(NdotL * NdotL * (1.0 - a2) + a2));
}
inline double sheen_alpha(double r) { return std::pow(std::clamp(r, kMinSheenRoughness, 1.0), 2.0); }
inline double charlie_D(double NdotH, double ag) {
    return (2.0 + 1.0 / ag) * std::pow(std::max(1.0 - NdotH * NdotH, 0.0), 0.5 / ag) / (2.0 * kPi);
}
inline double sheen_l(double x, double ag) {
    const double t = (1.0 - ag) * (1.0 - ag);
    auto mix = [t](double a, double b) { return a + (b - a) * t; };
    return mix(21.5473, 25.3245) / (1.0 + mix(3.82987, 3.32435) * std::pow(x, mix(0.19823, 0.16801))) + mix(-1.97760, -1.27393) * x +
           mix(-4.32054, -4.85967);
}
inline double sheen_lambda(double c, double ag) {
    return std::fabs(c) < 0.5 ? std::exp(sheen_l(c, ag)) : std::exp(2.0 * sheen_l(0.5, ag) - sheen_l(1.0 - c, ag));
}
inline double charlie_V(double NdotV, double NdotL, double ag) {
    return 1.0 / ((1.0 + sheen_lambda(NdotV, ag) + sheen_lambda(NdotL, ag)) * (4.0 * NdotV * NdotL));
}
// E(mu): the sheen lobe (colour 1) integrated over the hemisphere of light directions by the
// midpoint rule, finer than the renderer's table generator (scripts/gen_sheen_albedo.py).
inline double sheen_albedo(double mu, double r) {
    const double ag = sheen_alpha(r);
    mu = std::max(mu, 1e-4);
    const double vx = std::sqrt(1.0 - mu * mu), vz = mu;
    constexpr int kT = 256, kP = 128;
    double sum = 0.0;
    for (int i = 0; i < kT; ++i) {
        const double th = (i + 0.5) * (kPi / 2) / kT, st = std::sin(th), ct = std::cos(th);
        for (int j = 0; j < kP; ++j) {
            const double ph = (j + 0.5) * kPi / kP;
            const double lx = st * std::cos(ph), ly = st * std::sin(ph), hx = vx + lx, hz = vz + ct;
            sum += charlie_D(hz / std::sqrt(hx * hx + ly * ly + hz * hz), ag) * charlie_V(mu, ct, ag) * ct * st;
        }
    }
    return sum * (kPi / 2 / kT) * (kPi / kP) * 2.0;
}

}  // namespace hm::test::matext
