# Directional albedo of the GGX specular lobe (height-correlated Smith, Schlick Fresnel f0, f90 = 1)
# by importance sampling the distribution of visible... plain GGX D(h) cos: E(mu) = mean of F G2 VdotH / (NdotH NdotV).
import numpy as np, sys
def albedo(mu, rough, f0, n=1 << 20):
    a = rough * rough
    rng = np.random.default_rng(1)
    u1, u2 = rng.random(n), rng.random(n)
    ct = np.sqrt((1 - u1) / (1 + (a * a - 1) * u1)); st = np.sqrt(1 - ct * ct); ph = 2 * np.pi * u2
    h = np.stack([st * np.cos(ph), st * np.sin(ph), ct], 1)
    v = np.array([np.sqrt(1 - mu * mu), 0, mu])
    vh = h @ v; l = 2 * vh[:, None] * h - v
    nl = l[:, 2]; ok = (nl > 0) & (vh > 0)
    def lam(c): return (-1 + np.sqrt(1 + a * a * (1 - c * c) / (c * c))) / 2
    G2 = 1 / (1 + lam(mu) + lam(np.where(ok, nl, 1)))
    F = f0 + (1 - f0) * (1 - vh) ** 5
    w = np.where(ok, F * G2 * vh / (ct * mu), 0)
    return w.mean()
if __name__ == "__main__":  # rough_metal_ms.py imports albedo()
    rough, f0 = float(sys.argv[1]), float(sys.argv[2])
    for mu in [1, 0.5, 0.3, 0.2, 0.15, 0.1, 0.07, 0.05, 0.03]:
        print(f"NdotV {mu:.2f}: E {albedo(mu, rough, f0):.4f}")
