# The roughest metal of the grid under the uniform environment (issue 33, env/grid): metallic 1,
# roughness 1, base colour (0.8, 0.45, 0.25) = f0, radiance 0.8 from every direction. Under a
# uniform environment every prefiltered level is 0.8, so neither the LOD mapping nor the number
# of mips nor the prefilter's sample count can matter: what is left is the split sum's scalar,
# E = 0.8 (f0 A + B) times each renderer's multiple-scattering term, which differ by design:
#   Himalaya (Filament's, Karis):   (f0 A + B) (1 + f0 (1 / (A + B) - 1))
#   the viewer (Fdez-Aguera 2019):  FssEss + Ems FssEss F_avg / (1 - F_avg Ems),
#                                   FssEss = f0 A + B, Ems = 1 - (A + B), F_avg = f0 + (1 - f0) / 21
# (getIBLGGXFresnel of the Sample Viewer 1.1.0; its roughness-dependent k_S is f0 at roughness 1).
# A and B come from Monte Carlo (ggx_albedo.py's estimator). Per pixel of the sphere, N.V from the
# camera ray; the predicted sRGB values against both renderers' images.
# Usage: python3 rough_metal_ms.py HIMALAYA.png VIEWER.png   (env/grid of run.sh's output)
import os, sys
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from imgio import load
from ggx_albedo import albedo as ggx_albedo


# ggx_albedo.py's estimator, with the 2^18 samples this check was measured with.
def albedo(mu, rough, f0):
    return ggx_albedo(mu, rough, f0, n=1 << 18)


mus = np.linspace(0.02, 1.0, 50)
B = np.array([albedo(m, 1.0, 0.0) for m in mus]); A = np.array([albedo(m, 1.0, 1.0) for m in mus]) - B
f0 = np.array([0.8, 0.45, 0.25]); L = 0.8


def himalaya(a, b):
    return L * (f0 * a + b) * (1 + f0 * (1 / (a + b) - 1))


def viewer(a, b):
    fss = f0 * a + b; ems = 1 - (a + b); favg = f0 + (1 - f0) / 21
    return L * (fss + ems * fss * favg / (1 - favg * ems))


def single(a, b):
    return L * (f0 * a + b)


def srgb(x):
    x = np.clip(x, 0, 1)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055) * 255


hi, vw = load(sys.argv[1]), load(sys.argv[2])
cam = np.array([0, 0, 16.0]); c = np.array([4.4, -2.2, 0.0]); R = 1.0; t = np.tan(0.3); W = H = 256
print(" px  py   N.V | Himalaya: image  predicted | viewer: image  predicted | single scattering")
rows = []
for py in range(160, 210, 4):
    for px in range(220, 256, 4):
        dx = ((px + 0.5) / W * 2 - 1) * t; dy = (1 - (py + 0.5) / H * 2) * t
        r = np.array([dx, dy, -1.0]); r /= np.linalg.norm(r)
        oc = cam - c; b = np.dot(oc, r); disc = b * b - (np.dot(oc, oc) - R * R)
        if disc <= 0: continue
        p = cam + r * (-b - np.sqrt(disc)); n = (p - c) / R; mu = np.dot(n, -r)
        if mu < 0.05: continue
        a_, b_ = np.interp(mu, mus, A), np.interp(mu, mus, B)
        ph, pv, ps = srgb(himalaya(a_, b_)), srgb(viewer(a_, b_)), srgb(single(a_, b_))
        rows.append((hi[py, px] - ph, vw[py, px] - pv, hi[py, px] - vw[py, px], ph - pv))
        if px % 12 == 4 and py % 12 == 4:
            print(f"{px:3d} {py:3d} {mu:5.2f} | {str(hi[py, px]):>15s} {str(np.round(ph).astype(int)):>13s} | "
                  f"{str(vw[py, px]):>13s} {str(np.round(pv).astype(int)):>13s} | {np.round(ps).astype(int)}")
r = np.array(rows)
print(f"{len(r)} pixels: mean |image - prediction| Himalaya {np.abs(r[:, 0]).mean(0).round(2)}, viewer {np.abs(r[:, 1]).mean(0).round(2)} (/255, R G B)")
print(f"  Himalaya - viewer: measured mean {r[:, 2].mean(0).round(2)}, predicted from the two multiple-scattering terms {r[:, 3].mean(0).round(2)}")
