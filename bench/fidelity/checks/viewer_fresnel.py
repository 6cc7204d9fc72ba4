# The Sample Viewer's image-light Fresnel for a dielectric (getIBLGGXFresnel: roughness-dependent
# Schlick k_S, its LUT (A, B) and the multiple-scattering term), with exact A, B by Monte Carlo,
# against the GGX directional albedo, for roughness 0.1, f0 0.04, radiance 0.8.
import numpy as np
def AB(mu, rough, n=1 << 18):
    a = rough * rough; rng = np.random.default_rng(2); u1, u2 = rng.random(n), rng.random(n)
    ct = np.sqrt((1 - u1) / (1 + (a * a - 1) * u1)); st = np.sqrt(1 - ct * ct); ph = 2 * np.pi * u2
    h = np.stack([st * np.cos(ph), st * np.sin(ph), ct], 1); v = np.array([np.sqrt(1 - mu * mu), 0, mu])
    vh = h @ v; l = 2 * vh[:, None] * h - v; nl = l[:, 2]; ok = (nl > 0) & (vh > 0)
    lam = lambda c: (-1 + np.sqrt(1 + a * a * (1 - c * c) / (c * c))) / 2
    g = np.where(ok, 1 / (1 + lam(mu) + lam(np.where(ok, nl, 1))) * vh / (ct * mu), 0); fc = (1 - vh) ** 5
    return ((1 - fc) * g).mean(), (fc * g).mean()
def srgb(x): x = min(max(x, 0), 1); return (12.92 * x if x <= 0.0031308 else 1.055 * x ** (1 / 2.4) - 0.055) * 255
f0, r = 0.04, 0.1
for mu in [0.129, 0.205, 0.304, 0.407, 0.508, 0.606]:
    A, B = AB(mu, r); ks = f0 + (max(1 - r, f0) - f0) * (1 - mu) ** 5
    fss = ks * A + B; ems = 1 - (A + B); favg = f0 + (1 - f0) / 21; fms = ems * fss * favg / (1 - favg * ems)
    print(f"N.V {mu:.3f}: truth {srgb(0.8 * (f0 * A + B)):6.1f}  viewer formula {srgb(0.8 * (fss + fms)):6.1f}")
