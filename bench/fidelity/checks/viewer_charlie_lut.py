# The Sample Viewer 1.1.0's Charlie LUT (ibl_filtering.frag, LUT(), distribution cCharlie) as its
# text computes it: H drawn from its Charlie sampling (sin theta = xi^(alpha / (2 alpha + 1))),
# C += V_Ashikhmin D_Charlie N.L V.H, result 4 * 2 pi * C / N (the estimator of uniformly drawn H,
# with no division by the sampling pdf), against the directional albedo with the Conty-Kulla
# visibility (Himalaya's table, gen_sheen_albedo.py) and with Ashikhmin's, for roughness 0.5.
import numpy as np, math
def D(r, nh):  # its D_Charlie(alpha, cos): note the callers pass alpha = roughness^2? LUT passes roughness
    r = max(r, 1e-6); inv = 1 / r; s2 = 1 - nh * nh
    return (2 + inv) * np.power(np.maximum(s2, 0), inv * 0.5) / (2 * math.pi)
def lut(mu, rough, n=1 << 20):
    rng = np.random.default_rng(3); x1, x2 = rng.random(n), rng.random(n)
    alpha = rough * rough
    st = x2 ** (alpha / (2 * alpha + 1)); ct = np.sqrt(1 - st * st); ph = 2 * math.pi * x1
    h = np.stack([st * np.cos(ph), st * np.sin(ph), ct], 1); v = np.array([math.sqrt(1 - mu * mu), 0, mu])
    vh = h @ v; l = 2 * vh[:, None] * h - v
    nl = np.clip(l[:, 2], 0, 1); nh = np.clip(h[:, 2], 0, 1); vhc = np.clip(vh, 0, 1)
    vis = np.clip(1 / (4 * (nl + mu - nl * mu)), 0, 1)
    c = np.where(nl > 0, vis * D(rough, nh) * nl * vhc, 0)
    return 4 * 2 * math.pi * c.mean()
exec(open(__import__("os").path.join(__import__("os").path.dirname(__import__("os").path.abspath(__file__)), "sheen_vis.py")).read().split("for mu in")[0])
for mu in [1.0, 0.9, 0.7, 0.5, 0.33]:
    a, b, c = g['albedo'](mu, 0.5), albedo_ash(mu, 0.5, 80, 40), lut(mu, 0.5)
    print(f"N.V {mu:.2f}: Conty-Kulla {a:.4f}  Ashikhmin {b:.4f}  viewer LUT {c:.4f}   0.72 x (LUT - CK) = {0.72 * (c - a):+.4f}")
