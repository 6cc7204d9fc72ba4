#!/usr/bin/env python3
"""Prints the directional albedo table E(NdotV, sheenRoughness) of the KHR_materials_sheen
"Charlie" lobe (Charlie distribution x Charlie visibility, sheen colour 1) that
shaders/common/material_ext.glsl interpolates for the extension's albedo scaling: the rows of
renderer/foundations/src/sheen_albedo_table.h (the renderer uploads it ahead of the material records).
E(mu, r) = integral over the hemisphere of D(NdotH) V(NdotV, NdotL) NdotL dw_L, by the midpoint
rule in (theta_L, phi_L). Nodes: mu = max(i / (N - 1), MIN_NDOTV), r = max(j / (N - 1), MIN_ROUGH).
Checked against an independent, finer C++ quadrature by tests/numerics (material extensions)."""
import math

N = 16
MIN_ROUGH = 0.07  # HM_MIN_SHEEN_ROUGHNESS
MIN_NDOTV = 1e-4  # HM_MIN_NDOTV
T, P = 160, 80    # theta and phi (over [0, pi], mirrored) steps


def l_fit(x, ag):
    t = (1.0 - ag) ** 2
    mix = lambda a, b: a + (b - a) * t
    return mix(21.5473, 25.3245) / (1.0 + mix(3.82987, 3.32435) * x ** mix(0.19823, 0.16801)) + mix(-1.97760, -1.27393) * x + mix(-4.32054, -4.85967)


def lam(c, ag):
    return math.exp(l_fit(c, ag)) if c < 0.5 else math.exp(2.0 * l_fit(0.5, ag) - l_fit(1.0 - c, ag))


def albedo(mu, r):
    ag = r * r
    inv = 1.0 / ag
    v = (math.sqrt(1.0 - mu * mu), 0.0, mu)
    lv = lam(mu, ag)
    total = 0.0
    for i in range(T):
        th = (i + 0.5) * (math.pi / 2) / T
        st, ct = math.sin(th), math.cos(th)
        for j in range(P):
            ph = (j + 0.5) * math.pi / P
            l = (st * math.cos(ph), st * math.sin(ph), ct)
            h = (v[0] + l[0], v[1] + l[1], v[2] + l[2])
            hn = math.sqrt(h[0] ** 2 + h[1] ** 2 + h[2] ** 2)
            nh = h[2] / hn
            s2 = max(1.0 - nh * nh, 0.0)
            d = (2.0 + inv) * s2 ** (0.5 * inv) / (2.0 * math.pi)
            vis = 1.0 / ((1.0 + lv + lam(ct, ag)) * 4.0 * mu * ct)
            total += d * vis * ct * st
    return total * (math.pi / 2 / T) * (math.pi / P) * 2.0


rows = []
for j in range(N):
    r = max(j / (N - 1), MIN_ROUGH)
    rows.append([albedo(max(i / (N - 1), MIN_NDOTV), r) for i in range(N)])
print(",\n".join("    " + ", ".join("%.6ff" % x for x in row) for row in rows))
