// The KHR_materials_* equations (KhronosGroup/glTF, extensions/2.0/Khronos/KHR_materials_ior,
// _specular, _clearcoat, _sheen, _iridescence, _anisotropy, _transmission, _volume, _dispersion) in
// double precision: the truth the numerics grid
// (tests/numerics/numerics_material_ext_test.cpp) and the rendered spheres
// (tests/renderer/material_ext_test.cpp) are checked against. Written from the extension texts,
// not from shaders/common/material_ext.glsl; the two clamps the renderer adds (roughness >=
// 0.045, sheen roughness >= 0.07; docs/material-extensions.md) are applied here as there.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/glm.hpp>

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

// ---- KHR_materials_iridescence (the text's Belcour-Barla approximation) and
// KHR_materials_anisotropy (Burley's GGX, Heitz's height-correlated Smith), in double.
using Rgb = std::array<double, 3>;

// The XYZ matching functions' response to an optical path difference (nm) with a phase shift
// per channel, as the Gaussian fit of the iridescence text, converted to linear Rec. 709.
inline Rgb film_sensitivity(double opd_nm, const Rgb& shift) {
    const double phase = 2.0 * kPi * opd_nm * 1e-9;
    const double val[3] = {5.4856e-13, 4.4201e-13, 5.2481e-13}, pos[3] = {1.6810e+06, 1.7953e+06, 2.2084e+06},
                 var[3] = {4.3278e+09, 9.3046e+09, 6.6121e+09};
    double xyz[3];
    for (int i = 0; i < 3; ++i)
        xyz[i] = val[i] * std::sqrt(2.0 * kPi * var[i]) * std::cos(pos[i] * phase + shift[i]) * std::exp(-phase * phase * var[i]);
    xyz[0] +=
        9.7470e-14 * std::sqrt(2.0 * kPi * 4.5282e+09) * std::cos(2.2399e+06 * phase + shift[0]) * std::exp(-4.5282e+09 * phase * phase);
    for (double& v : xyz) v /= 1.0685e-7;
    const double m[3][3] = {{3.2404542, -1.5371385, -0.4985314}, {-0.9692660, 1.8760108, 0.0415560}, {0.0556434, -0.2040259, 1.0572252}};
    Rgb rgb;
    for (int r = 0; r < 3; ++r) rgb[r] = m[r][0] * xyz[0] + m[r][1] * xyz[1] + m[r][2] * xyz[2];
    return rgb;
}

inline double schlick(double f0, double c) { return f0 + (1.0 - f0) * schlick_w(c); }
// The base's IOR from its f0 (the text's inversion; f0 held below 1, where it has no finite IOR).
inline double f0_to_ior(double f0) {
    const double s = std::sqrt(std::clamp(f0, 0.0, 0.9999));
    return (1.0 + s) / (1.0 - s);
}

// iridescent_fresnel(outside_ior, film_ior, base_f0, thickness, cos_theta1) of the text.
inline Rgb film_fresnel(double outside_ior, double film_ior, const Rgb& base_f0, double d_nm, double cos1) {
    const double sin2_sq = std::pow(outside_ior / film_ior, 2.0) * (1.0 - cos1 * cos1);
    if (1.0 - sin2_sq < 0.0) return {1.0, 1.0, 1.0};
    const double cos2 = std::sqrt(1.0 - sin2_sq);
    const double R12 = schlick(std::pow((film_ior - outside_ior) / (film_ior + outside_ior), 2.0), cos1), T121 = 1.0 - R12;
    const double phi21 = kPi - (film_ior < outside_ior ? kPi : 0.0);
    const double opd = 2.0 * film_ior * d_nm * cos2;
    Rgb R23, phi, out;
    for (int c = 0; c < 3; ++c) {
        const double n3 = f0_to_ior(base_f0[c]);
        R23[c] = schlick(std::pow((n3 - film_ior) / (n3 + film_ior), 2.0), cos2);
        phi[c] = phi21 + (n3 < film_ior ? kPi : 0.0);
    }
    for (int c = 0; c < 3; ++c) {
        const double R123 = std::clamp(R12 * R23[c], 1e-5, 0.9999), r123 = std::sqrt(R123);
        const double Rs = T121 * T121 * R23[c] / (1.0 - R123);
        double I = R12 + Rs, Cm = Rs - T121;
        for (int m = 1; m <= 2; ++m) {
            Cm *= r123;
            const Rgb shift = {m * phi[0], m * phi[1], m * phi[2]};
            I += Cm * 2.0 * film_sensitivity(m * opd, shift)[size_t(c)];
        }
        out[size_t(c)] = std::max(I, 0.0);
    }
    return out;
}

// Burley's anisotropic GGX as the anisotropy text writes it, in the (t, b, n) frame.
inline double aniso_D(double TdotH, double BdotH, double NdotH, double at, double ab) {
    const double k = TdotH * TdotH / (at * at) + BdotH * BdotH / (ab * ab) + NdotH * NdotH;
    return 1.0 / (kPi * at * ab * k * k);
}
// Smith's Lambda of the anisotropic GGX for a direction (its dots with t, b, n).
inline double aniso_lambda(double t, double b, double n, double at, double ab) {
    return 0.5 * (-1.0 + std::sqrt(1.0 + (at * at * t * t + ab * ab * b * b) / (n * n)));
}
// Height-correlated G2 / (4 NdotV NdotL).
inline double aniso_V(double TdotV, double BdotV, double NdotV, double TdotL, double BdotL, double NdotL, double at, double ab) {
    return 1.0 / ((1.0 + aniso_lambda(TdotV, BdotV, NdotV, at, ab) + aniso_lambda(TdotL, BdotL, NdotL, at, ab)) * 4.0 * NdotV * NdotL);
}

// The anisotropy frame the text defines: the tangent made perpendicular to N, the glTF
// bitangent cross(N, t) x w, the texture's direction (2 rg - 1, normalised; (1, 0.5) without a
// texture) rotated by anisotropyRotation (given as cos, sin) into that plane, b = N x t.
struct AnisoFrame {
    glm::dvec3 t, b;
};
inline AnisoFrame aniso_frame(glm::dvec3 N, glm::dvec4 tangent, glm::dvec2 rotation_cs, glm::dvec2 texel_rg = {1.0, 0.5}) {
    const glm::dvec3 t0 = glm::normalize(glm::dvec3(tangent) - N * glm::dot(N, glm::dvec3(tangent)));
    const glm::dvec3 b0 = glm::cross(N, t0) * (tangent.w < 0.0 ? -1.0 : 1.0);
    const glm::dvec2 d = glm::normalize(texel_rg * 2.0 - 1.0);
    const glm::dvec2 r(rotation_cs.x * d.x - rotation_cs.y * d.y, rotation_cs.y * d.x + rotation_cs.x * d.y);
    const glm::dvec3 t = glm::normalize(r.x * t0 + r.y * b0);
    return {t, glm::cross(N, t)};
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
