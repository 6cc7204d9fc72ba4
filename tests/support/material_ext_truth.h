// The KHR_materials_* equations (KhronosGroup/glTF, extensions/2.0/Khronos/KHR_materials_ior,
// _specular, _clearcoat, _sheen, _transmission, _volume, _dispersion) in double precision: the truth the numerics grid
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

// ---- KHR_materials_transmission, _volume, _dispersion ------------------------------------------
// The thin-walled specular BTDF of the transmission text's implementation notes, Vis_T * D_T,
// for unit vectors N, V (N.V > 0) and L behind the surface (N.L < 0): H_T = normalize(V -
// 2 (N.L) N + L), D_T the GGX distribution (zero where N.H_T <= 0), Vis_T the separable Smith
// form with its step functions chi+(H_T.L / N.L) and chi+(H_T.V / N.V).
inline double transmission_btdf_dots(double NdotV, double NdotL, double NdotH, double HdotV, double HdotL, double a) {
    if (NdotH <= 0.0 || HdotL / NdotL <= 0.0 || HdotV / NdotV <= 0.0) return 0.0;
    const double a2 = a * a;
    const double vis = 1.0 / ((std::fabs(NdotL) + std::sqrt(a2 + (1.0 - a2) * NdotL * NdotL)) *
                              (std::fabs(NdotV) + std::sqrt(a2 + (1.0 - a2) * NdotV * NdotV)));
    return vis * ggx_D(NdotH, a);
}
template <class Vec>
inline double transmission_btdf(const Vec& N, const Vec& V, const Vec& L, double a) {
    auto dot = [](const Vec& x, const Vec& y) { return double(x[0]) * y[0] + double(x[1]) * y[1] + double(x[2]) * y[2]; };
    const double NdotL = dot(N, L), NdotV = dot(N, V);
    double h[3], len = 0.0;
    for (int i = 0; i < 3; ++i) {
        h[i] = double(V[i]) - 2.0 * NdotL * N[i] + L[i];
        len += h[i] * h[i];
    }
    len = std::sqrt(len);
    for (double& x : h) x /= len;
    const double NdotH = h[0] * N[0] + h[1] * N[1] + h[2] * N[2];
    const double HdotL = h[0] * L[0] + h[1] * L[1] + h[2] * L[2], HdotV = h[0] * V[0] + h[1] * V[1] + h[2] * V[2];
    return transmission_btdf_dots(NdotV, NdotL, NdotH, HdotV, HdotL, a);
}

// KHR_materials_volume: Beer-Lambert, attenuationColor^(d / attenuationDistance) = exp(-sigma d)
// with sigma = -ln(attenuationColor) / attenuationDistance; distance 0 stands for infinity.
inline double volume_transmittance(double color, double distance, double d) {
    if (distance <= 0.0) return 1.0;
    return std::exp(-(-std::log(color) / distance) * d);
}

// KHR_materials_dispersion: Cauchy's two terms fitted to n_d and the Abbe number V_d = 20 /
// dispersion at the F, d and C lines, evaluated at wavelength lambda (nm), never below 1.
inline double dispersion_ior(double nd, double dispersion, double lambda) {
    if (dispersion <= 0.0) return nd;
    const double lf = 486.13, ld = 587.56, lc = 656.27, vd = 20.0 / dispersion;
    const double B = (nd - 1.0) / (vd * (1.0 / (lf * lf) - 1.0 / (lc * lc)));
    const double A = nd - B / (ld * ld);
    return std::max(A + B / (lambda * lambda), 1.0);
}

// The split-sum scale and bias (A, B) of the GGX lobe: E = f0 A + f90 B is its directional
// albedo with Schlick's Fresnel from f0 to f90. Stratified GGX importance sampling, n x n.
inline void ggx_dfg(double NdotV, double roughness, double& A, double& B, int n = 96) {
    const double a = ggx_alpha(roughness), a2 = a * a;
    NdotV = std::max(NdotV, 1e-4);
    const double vx = std::sqrt(1.0 - NdotV * NdotV), vz = NdotV;
    A = B = 0.0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const double u1 = (i + 0.5) / n, u2 = (j + 0.5) / n;
            const double ct = std::sqrt((1.0 - u1) / (1.0 + (a2 - 1.0) * u1)), st = std::sqrt(1.0 - ct * ct), ph = 2.0 * kPi * u2;
            const double hx = st * std::cos(ph), hz = ct;
            const double VdotH = vx * hx + vz * hz;
            const double lz = 2.0 * VdotH * hz - vz;
            if (lz <= 0.0 || VdotH <= 0.0) continue;
            const double g = 4.0 * ggx_V(NdotV, lz, a) * lz * VdotH / hz, fc = std::pow(1.0 - VdotH, 5.0);
            A += (1.0 - fc) * g;
            B += fc * g;
        }
    A /= double(n) * n;
    B /= double(n) * n;
}

}  // namespace hm::test::matext
