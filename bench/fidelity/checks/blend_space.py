# The BLEND rows (issue 33): how close Himalaya would come to the Sample Viewer if it blended in
# the display-encoded space, as the viewer does (its shader writes pow(c, 1/2.2) and WebGL blends
# that into the canvas; hm_compare then re-encodes the canvas to sRGB). Himalaya renders the two
# layers apart, in linear HDR (--exr): the front sphere made opaque (its colour C_f) and the scene
# without it (C_b). Predicted:
#   Himalaya's (linear) blend   srgb(a C_f + (1 - a) C_b)
#   the viewer's (display) one  srgb((a C_f^(1/2.2) + (1 - a) C_b^(1/2.2))^2.2)
# each scored against the viewer's image with model-viewer's YIQ dB over model pixels, as
# hm_compare does (frontend/src/image_compare.cpp), and the first also against Himalaya's own image
# (a check of the two-layer method). Himalaya takes the viewer's three choices (run.sh's last
# variant). Usage: python3 blend_space.py HM_RENDER FIDELITY_OUT [env|sun]
import json, os, shutil, subprocess, sys, tempfile
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from imgio import load, read_exr

hm_render, out = sys.argv[1], sys.argv[2]
light = sys.argv[3] if len(sys.argv) > 3 else "env"
name = "blend" if light == "env" else "blend-sun"
scenes = os.path.join(out, "scenes")
variant = "himalaya-multiscatter-image-only-ibl-fresnel-roughness-iridescence-angle-view"
work = os.path.join(out, light, "work", name)
viewer = load(os.path.join(out, light, name, "viewer.png"))
himalaya = load(os.path.join(out, light, name, variant + ".png"))
# Model pixels: where either renderer's black and magenta backgrounds differ (hm_compare's rule).
model = np.zeros(viewer.shape[:2], bool)
for who in (variant, "viewer"):
    black, magenta = load(os.path.join(work, who + "-black.png")), load(os.path.join(work, who + "-magenta.png"))
    model |= ~((black == 0).all(2) & (magenta == [255, 0, 255]).all(2))


def db(a, b):
    dr, dg, dbb = [(a[..., c] - b[..., c]).astype(float) for c in range(3)]
    y = dr * 0.29889531 + dg * 0.58662247 + dbb * 0.11448223
    i = dr * 0.59597799 - dg * 0.27417610 - dbb * 0.32180189
    q = dr * 0.21147017 - dg * 0.52261711 + dbb * 0.31114694
    d = 0.5053 * y * y + 0.299 * i * i + 0.1957 * q * q
    return 10 * np.log10(np.sqrt(np.mean(d[model] ** 2)) / 35215.0)


def srgb8(x):
    x = np.clip(x, 0, 1)
    return np.round(np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055) * 255).astype(int)


def layer(tmp, tag, edit):
    d = os.path.join(tmp, tag); os.makedirs(d)
    for f in os.listdir(scenes):
        if f.startswith("blend"): shutil.copy(os.path.join(scenes, f), d)
    gltf = os.path.join(d, name + ".gltf"); j = json.load(open(gltf)); edit(j); json.dump(j, open(gltf, "w"))
    env = os.path.join(scenes, "uniform.hdr") if light == "env" else "none"
    e = os.path.join(d, "out.exr")
    subprocess.run([hm_render, "--scene", gltf, "--size", "256x256", "--camera", "0", "--tonemap", "none", "--env", env,
                    "--no-sky", "--no-shadows", "--no-ao", "--no-contact-shadows", "--msaa", "1", "--background", "0,0,0",
                    "--multiscatter", "image-only", "--ibl-fresnel", "roughness", "--iridescence-angle", "view",
                    "--output", os.path.join(d, "out.png"), "--exr", e], check=True, capture_output=True)
    i = read_exr(e)
    return np.stack([i["R"], i["G"], i["B"]], -1).astype(float)


def front_opaque(j):
    m = j["materials"][0]; alpha = m["pbrMetallicRoughness"]["baseColorFactor"][3]
    m["alphaMode"] = "OPAQUE"; m["pbrMetallicRoughness"]["baseColorFactor"][3] = 1.0
    j["extras_alpha"] = alpha


def front_removed(j):
    j["scenes"][0]["nodes"] = [n for n in j["scenes"][0]["nodes"] if j["nodes"][n].get("mesh") != 1]


a = json.load(open(os.path.join(scenes, name + ".gltf")))["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"][3]
with tempfile.TemporaryDirectory() as tmp:
    cf = layer(tmp, "front", front_opaque)
    cb = layer(tmp, "behind", front_removed)
# Where the front sphere is not drawn, its opaque render equals the scene behind it.
front = np.abs(cf - cb).max(2) > 0
linear = np.where(front[..., None], srgb8(a * cf + (1 - a) * cb), srgb8(cb))
display = np.where(front[..., None], srgb8((a * cf ** (1 / 2.2) + (1 - a) * cb ** (1 / 2.2)) ** 2.2), srgb8(cb))
print(f"{name}: {model.sum()} model pixels, {front.sum()} behind the front sphere; alpha {a}")
print(f"  Himalaya's image against the viewer:                 {db(himalaya, viewer):6.1f} dB (the report's figure)")
print(f"  linear two-layer prediction against Himalaya's image: {db(linear, himalaya):6.1f} dB (the method's check)")
print(f"  linear two-layer prediction against the viewer:       {db(linear, viewer):6.1f} dB")
print(f"  display-space prediction against the viewer:          {db(display, viewer):6.1f} dB")
for what, img in (("linear", linear), ("display-space", display)):
    d = np.abs(img - viewer).max(2)[model]
    print(f"  {what} prediction: {np.sum(d > 5)} model pixels past 5/255 ({np.mean(d > 5) * 100:.2f} %), {np.sum(d > 20)} past 20/255")
dd = np.abs(display - viewer).max(2)
for y, x in zip(*np.nonzero(model & (dd > 20))):
    print(f"    ({x},{y}): display-space {display[y, x]}, viewer {viewer[y, x]}, Himalaya {himalaya[y, x]}")
print(f"  display-space prediction without these pixels: {db(np.where((dd > 20)[..., None], viewer, display), viewer):6.1f} dB")
