# The sheen row under the uniform environment (issue 33, env/sheen): sheen colour 0.9, sheen
# roughness 0.5 over the dielectric base (BASE, roughness 0.4), radiance L = 0.8. Both renderers
# write  sheen layer + base x (1 - 0.9 E(N.V)),  with E Himalaya's albedo table (the viewer is given
# the same table as its lut_sheen_E.png: 8 bits, sampled by texture() at texel centres (i + 0.5)/16
# where Himalaya's grid is i/15). Himalaya's layer is 0.9 L E(N.V); the viewer's is 0.9 L times its
# Charlie LUT's blue channel. Method: Himalaya renders the scene without the sheen (the base B,
# --exr) and with it; per pixel N.V from the camera ray. Himalaya's image checks the model; from
# the viewer's image (sRGB, decoded) its effective LUT is (V - B (1 - 0.9 E_v)) / (0.9 L), set
# against the LUT its text computes (viewer_charlie_lut.py's estimator) and against E.
# Usage: python3 sheen_layers.py HM_RENDER FIDELITY_OUT
import json, math, os, shutil, subprocess, sys, tempfile
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from imgio import load, read_exr

hm_render, out = sys.argv[1], sys.argv[2]
scenes = os.path.join(out, "scenes")
table = [float(x) for x in __import__("re").findall(r"([0-9.]+)f", open(os.path.join(HERE, "../../../renderer/foundations/src/sheen_albedo_table.h")).read().split("{", 1)[1])]
T = np.array(table).reshape(16, 16)  # [roughness j][N.V i]


def e_himalaya(mu, r):  # hm_sheen_albedo: bilinear on the grid i / 15
    p = np.clip([mu, r], 0, 1) * 15; i = np.minimum(p.astype(int), 14); f = p - i
    lo = T[i[1], i[0]] * (1 - f[0]) + T[i[1], i[0] + 1] * f[0]; hi = T[i[1] + 1, i[0]] * (1 - f[0]) + T[i[1] + 1, i[0] + 1] * f[0]
    return lo * (1 - f[1]) + hi * f[1]


T8 = np.round(255 * np.minimum(T, 1)) / 255


def e_viewer(mu, r):  # texture() of the 16 x 16 RGBA8 table: texel centres (i + 0.5) / 16, clamped
    p = np.clip(np.array([mu, r]) * 16 - 0.5, 0, 15); i = np.minimum(p.astype(int), 14); f = p - i
    lo = T8[i[1], i[0]] * (1 - f[0]) + T8[i[1], i[0] + 1] * f[0]; hi = T8[i[1] + 1, i[0]] * (1 - f[0]) + T8[i[1] + 1, i[0] + 1] * f[0]
    return lo * (1 - f[1]) + hi * f[1]


def text_lut(mu, rough, n=1 << 19):  # viewer_charlie_lut.py's estimator of the viewer's LUT
    def D(r, nh):
        inv = 1 / max(r, 1e-6); return (2 + inv) * np.power(np.maximum(1 - nh * nh, 0), inv * 0.5) / (2 * math.pi)
    rng = np.random.default_rng(3); x1, x2 = rng.random(n), rng.random(n); alpha = rough * rough
    st = x2 ** (alpha / (2 * alpha + 1)); ct = np.sqrt(1 - st * st); ph = 2 * math.pi * x1
    h = np.stack([st * np.cos(ph), st * np.sin(ph), ct], 1); v = np.array([math.sqrt(1 - mu * mu), 0, mu])
    vh = h @ v; l = 2 * vh[:, None] * h - v
    nl = np.clip(l[:, 2], 0, 1); nh = np.clip(h[:, 2], 0, 1); vhc = np.clip(vh, 0, 1)
    vis = np.clip(1 / (4 * (nl + mu - nl * mu)), 0, 1)
    return 4 * 2 * math.pi * np.where(nl > 0, vis * D(rough, nh) * nl * vhc, 0).mean()


def render(tmp, tag, edit):
    d = os.path.join(tmp, tag); os.makedirs(d)
    for f in os.listdir(scenes):
        if f.startswith("sheen"): shutil.copy(os.path.join(scenes, f), d)
    gltf = os.path.join(d, "sheen.gltf"); j = json.load(open(gltf)); edit(j); json.dump(j, open(gltf, "w"))
    e = os.path.join(d, "out.exr")
    subprocess.run([hm_render, "--scene", gltf, "--size", "256x256", "--camera", "0", "--tonemap", "none",
                    "--env", os.path.join(scenes, "uniform.hdr"), "--no-sky", "--no-shadows", "--no-ao", "--no-contact-shadows",
                    "--msaa", "1", "--background", "0,0,0", "--multiscatter", "image-only", "--ibl-fresnel", "roughness",
                    "--iridescence-angle", "view", "--output", os.path.join(d, "out.png"), "--exr", e], check=True, capture_output=True)
    i = read_exr(e)
    return np.stack([i["R"], i["G"], i["B"]], -1).astype(float)


def no_sheen(j):
    for m in j["materials"]: m.get("extensions", {}).pop("KHR_materials_sheen", None)


def srgb_decode(c):
    c = c / 255.0; return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


with tempfile.TemporaryDirectory() as tmp:
    base = render(tmp, "base", no_sheen)
    full = render(tmp, "full", lambda j: None)
vw = srgb_decode(load(os.path.join(out, "env", "sheen", "viewer.png")).astype(float))
L, sc, r = 0.8, 0.9, 0.5
cam = np.array([0, 0, 5.0]); t = np.tan(0.25); W = H = 256
bins = {}
for py in range(8, 248, 3):
    for px in range(8, 248, 3):
        dx = ((px + 0.5) / W * 2 - 1) * t; dy = (1 - (py + 0.5) / H * 2) * t
        ray = np.array([dx, dy, -1.0]); ray /= np.linalg.norm(ray)
        b = np.dot(cam, ray); disc = b * b - (np.dot(cam, cam) - 1)
        if disc <= 0: continue
        p = cam + ray * (-b - math.sqrt(disc)); mu = float(np.dot(p, -ray))
        if mu < 0.3: continue  # off the silhouette's partly covered pixels
        k = round(mu * 10) / 10
        eh, ev = e_himalaya(mu, r), e_viewer(mu, r)
        hp = sc * L * eh + base[py, px] * (1 - sc * eh)
        lut_eff = (vw[py, px] - base[py, px] * (1 - sc * ev)) / (sc * L)
        lut_unscaled = (vw[py, px] - base[py, px]) / (sc * L)  # if the viewer's base took no albedo scaling
        bins.setdefault(k, []).append((np.abs(full[py, px] - hp).max(), eh, ev, lut_eff.mean(), lut_unscaled.mean(), (vw[py, px] - full[py, px]).mean()))
print(" N.V | Himalaya: |image - model| (linear) | E (Himalaya) | E (viewer's lookup) | viewer's LUT: effective, "
      "effective if its base were not scaled, by its text | viewer - Himalaya")
for k in sorted(bins):
    a = np.array(bins[k])
    print(f"{k:4.1f} | {a[:, 0].max():.4f} | {a[:, 1].mean():.4f} | {a[:, 2].mean():.4f} | {a[:, 3].mean():.4f}  {a[:, 4].mean():.4f}  {text_lut(k, r):.4f} | {a[:, 5].mean():+.4f}")
