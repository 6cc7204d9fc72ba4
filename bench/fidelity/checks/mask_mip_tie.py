# The MASK rows (issue 33): which renderer keeps which cut-out pixel, and why. The scene's 64x64
# checker has alpha 0 or 1 in 8x8 cells, so every mip of 4x4 texels and smaller averages equal
# numbers of 0 and 255 texels: 127.5/255, exactly the 0.5 cutoff before rounding. Himalaya's mip
# chain (scene/src/image.cpp, to_unorm8: lround) stores 128 (0.502: kept).
# Experiment 1: Himalaya again with the opaque cells at alpha 254, whose mips average 127 (0.498:
# dropped), a change of 1/255 that moves no level-0 cut by more than 0.2 % of a texel.
# Experiment 2: each differing pixel's texture coordinates on the sphere's near side (the scene
# made OPAQUE, --debug-mode uv, --exr) and the trilinear alpha there with Himalaya's mips and a
# finite-difference LOD: near 0.5 the decision is a tie; near 0 the near side is a hole and what
# differs is the far side's inside seen through it.
# Run it on lavapipe and on SwiftShader (VK_ICD_FILENAMES=/usr/lib/chromium/vk_swiftshader_icd.json:
# the Vulkan driver under the Sample Viewer's WebGL in Chromium). Found (2026-12-24): on
# SwiftShader Himalaya keeps exactly the viewer's pixels (0 past 5/255, env), so the rows' 33-38
# pixels on lavapipe are the device's filtering and LOD arithmetic at alpha-test ties, not a model
# difference; and alpha 254 (mips rounded down) makes 13 pixels differ on SwiftShader, so the
# viewer's mips hold 128 as Himalaya's do.
# Himalaya takes the viewer's choices (run.sh's last variant), so only the cut differs.
# Usage: python3 mask_mip_tie.py HM_RENDER FIDELITY_OUT [env|sun]   (FIDELITY_OUT: bench/fidelity/run.sh's)
import json, os, shutil, subprocess, sys, tempfile, zlib, struct
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from imgio import load, read_exr



hm_render, out = sys.argv[1], sys.argv[2]
light = sys.argv[3] if len(sys.argv) > 3 else "env"
scene_name = "mask" if light == "env" else "mask-sun"
scenes = os.path.join(out, "scenes")
viewer_png = os.path.join(out, light, scene_name, "viewer.png")




def png(width, height, pixel):
    rows = b"".join(b"\0" + bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height))
    chunk = lambda k, d: struct.pack(">I", len(d)) + k + d + struct.pack(">I", zlib.crc32(k + d) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))


# Himalaya's mip alphas of the checker, by its own rule (box average of 2x2, lround).
a = np.array([[255 if ((x // 8) + (y // 8)) % 2 else 0 for x in range(64)] for y in range(64)], float)
level, levels = 0, []
while a.shape[0] >= 1:
    levels.append((level, a.shape[0], sorted(set(np.unique(a).astype(int)))))
    if a.shape[0] == 1: break
    a = np.floor((a[0::2, 0::2] + a[1::2, 0::2] + a[0::2, 1::2] + a[1::2, 1::2]) / 4 + 0.5); level += 1
print("Himalaya's checker mip alphas (level, size, values):", levels)


def render(tmp, opaque_alpha, tag):
    d = os.path.join(tmp, tag)
    os.makedirs(d)
    for f in os.listdir(scenes):
        if f.startswith("mask"): shutil.copy(os.path.join(scenes, f), d)
    with open(os.path.join(d, "mask.png"), "wb") as f:
        f.write(png(64, 64, lambda x, y: (220, 220, 220, opaque_alpha) if ((x // 8) + (y // 8)) % 2 else (220, 220, 220, 0)))
    o = os.path.join(d, "out.png")
    env = os.path.join(scenes, "uniform.hdr") if light == "env" else "none"
    subprocess.run([hm_render, "--scene", os.path.join(d, scene_name + ".gltf"), "--size", "256x256", "--camera", "0",
                    "--tonemap", "none", "--env", env, "--no-sky", "--no-shadows", "--no-ao", "--no-contact-shadows",
                    "--msaa", "1", "--background", "0,0,0", "--output", o,
                    "--multiscatter", "image-only", "--ibl-fresnel", "roughness", "--iridescence-angle", "view"], check=True, capture_output=True)
    return load(o)


def uv_render(tmp):
    # The sphere's texture coordinates per pixel: the scene made OPAQUE, --debug-mode uv, HDR out.
    d = os.path.join(tmp, "uv"); os.makedirs(d)
    for f in os.listdir(scenes):
        if f.startswith("mask"): shutil.copy(os.path.join(scenes, f), d)
    gltf = os.path.join(d, scene_name + ".gltf"); j = json.load(open(gltf))
    j["materials"][0]["alphaMode"] = "OPAQUE"; json.dump(j, open(gltf, "w"))
    e = os.path.join(d, "uv.exr")
    subprocess.run([hm_render, "--scene", gltf, "--size", "256x256", "--camera", "0", "--tonemap", "none", "--env", "none",
                    "--no-sky", "--no-shadows", "--no-ao", "--no-contact-shadows", "--msaa", "1", "--background", "0,0,1",
                    "--debug-mode", "uv", "--output", os.path.join(d, "uv.png"), "--exr", e], check=True, capture_output=True)
    i = read_exr(e)
    return i["R"].astype(float), i["G"].astype(float), i["B"] < 0.5  # the background is blue, the sphere has B = 0


def mip_alphas():
    # Himalaya's chain as floats in [0, 1] (level 0 = the texture, then box + lround).
    a = np.array([[255 if ((x // 8) + (y // 8)) % 2 else 0 for x in range(64)] for y in range(64)], float)
    chain = [a / 255]
    while a.shape[0] > 1:
        a = np.floor((a[0::2, 0::2] + a[1::2, 0::2] + a[0::2, 1::2] + a[1::2, 1::2]) / 4 + 0.5); chain.append(a / 255)
    return chain


def bilinear(t, u, v):
    n = t.shape[0]; x = u * n - 0.5; y = v * n - 0.5; x0 = int(np.floor(x)); y0 = int(np.floor(y)); fx = x - x0; fy = y - y0
    g = lambda yy, xx: t[yy % n, xx % n]
    return ((1 - fx) * (1 - fy) * g(y0, x0) + fx * (1 - fy) * g(y0, x0 + 1) + (1 - fx) * fy * g(y0 + 1, x0) + fx * fy * g(y0 + 1, x0 + 1))


vw = load(viewer_png)
with tempfile.TemporaryDirectory() as tmp:
    for alpha in (255, 254):
        hi = render(tmp, alpha, "a%d" % alpha)
        diff = np.abs(hi - vw).max(2) > 5  # the cut pixels differ by about 200/255, the rest by 1-2
        ys, xs = np.nonzero(diff)
        kept_here = sum(1 for y, x in zip(ys, xs) if hi[y, x].max() > vw[y, x].max())
        print(f"opaque cells at alpha {alpha}: {len(ys)} pixels past 5/255 against the viewer "
              f"({kept_here} kept by Himalaya only, {len(ys) - kept_here} by the viewer only)")
        if alpha == 255: base, hi_base = diff, hi
        else:
            print(f"  of the alpha-255 render's {base.sum()} differing pixels, {(base & ~diff).sum()} agree now, "
                  f"{(base & diff).sum()} still differ; {(diff & ~base).sum()} newly differ")

# Where the differing pixels lie: the trilinear alpha at each pixel from its texture coordinates
# and a finite-difference LOD (one-sided at the silhouette), with Himalaya's mips.
with tempfile.TemporaryDirectory() as tmp:
    U, V, covered = uv_render(tmp)
chain = mip_alphas()


def alpha_at(y, x):
    def d(dy, dx):
        yy, xx = y + dy, x + dx
        if not (0 <= yy < 256 and 0 <= xx < 256 and covered[yy, xx]): return None
        du = (U[yy, xx] - U[y, x] + 0.5) % 1 - 0.5; dv = (V[yy, xx] - V[y, x] + 0.5) % 1 - 0.5
        return np.hypot(du, dv) * 64
    rx = [r for r in (d(0, 1), d(0, -1)) if r is not None]; ry = [r for r in (d(1, 0), d(-1, 0)) if r is not None]
    rho = max(min(rx) if rx else 0, min(ry) if ry else 0)
    lod = max(0.0, np.log2(max(rho, 1e-9)))
    l0 = min(int(lod), len(chain) - 1); l1 = min(l0 + 1, len(chain) - 1); f = lod - int(lod)
    return (1 - f) * bilinear(chain[l0], U[y, x], V[y, x]) + f * bilinear(chain[l1], U[y, x], V[y, x]), lod


groups = {"tie (near-side alpha within 0.05 of 0.5)": 0, "hole (near-side alpha under 0.05: the far inside differs)": 0,
          "other": 0, "off the sphere's near side": 0}
for y, x in zip(*np.nonzero(base)):
    if not covered[y, x]:
        groups["off the sphere's near side"] += 1; continue
    a, lod = alpha_at(y, x)
    g = "tie (near-side alpha within 0.05 of 0.5)" if abs(a - 0.5) < 0.05 else (
        "hole (near-side alpha under 0.05: the far inside differs)" if a < 0.05 else "other")
    groups[g] += 1
    print(f"  pixel ({x},{y}): Himalaya {hi_base[y, x][0]}, viewer {vw[y, x][0]}; u {U[y, x]:.4f} v {V[y, x]:.4f}, "
          f"LOD {lod:.2f}, near-side trilinear alpha {a:.3f}")
print("the alpha-255 render's differing pixels by group:", groups)
