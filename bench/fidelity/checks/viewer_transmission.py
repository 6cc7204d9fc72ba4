# Predicts the Sample Viewer 1.1.0's image of the glass sphere of transmission-sun.gltf over the
# black background from its own shader text (punctual transmission lobe only: the sun is the one
# light, the environment is black, the background behind the glass is black where checked), and
# compares it with its saved image. Evidence for the fidelity report (issue 33).
import subprocess, sys, numpy as np
def load(p):
    w, h = map(int, subprocess.run(["identify", "-format", "%w %h", p], capture_output=True, text=True).stdout.split())
    raw = subprocess.run(["convert", p, "-depth", "8", "rgb:-"], capture_output=True).stdout
    return np.frombuffer(raw, np.uint8).reshape(h, w, 3).astype(float)
def srgb(x):
    x = np.clip(x, 0, 1); return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055) * 255
def quat_rot(q, v):
    x, y, z, w = q; u = np.array([x, y, z]); return 2 * np.dot(u, v) * u + (w * w - np.dot(u, u)) * v + 2 * w * np.cross(u, v)
d = quat_rot((-0.3250575836718681, -0.3250575836718681, 0.0, 0.8880738339771153), np.array([0, 0, -1.0]))
L = -d / np.linalg.norm(d)
img = load(sys.argv[1]); H, W = img.shape[:2]
cam = np.array([0, 0, 6.0]); c = np.array([-0.4, -0.2, 0.5]); R = 0.8; t = np.tan(0.25)
a = 0.1 ** 2  # alphaRoughness; applyIorToRoughness(a, 1.5) = a
def D(nh, a): f = nh * nh * (a * a - 1) + 1; return a * a / (np.pi * f * f)
def V(nl, nv, a):
    g = nl * np.sqrt(nv * nv * (1 - a * a) + a * a) + nv * np.sqrt(nl * nl * (1 - a * a) + a * a); return 0.5 / g if g > 0 else 0
rows = []
for py in range(0, H, 8):
    for px in range(0, W, 8):
        dx = ((px + 0.5) / W * 2 - 1) * t; dy = (1 - (py + 0.5) / H * 2) * t
        r = np.array([dx, dy, -1.0]); r /= np.linalg.norm(r)
        oc = cam - c; b = np.dot(oc, r); disc = b * b - (np.dot(oc, oc) - R * R)
        if disc <= 0: continue
        p = cam + r * (-b - np.sqrt(disc)); n = (p - c) / R; v = -r
        nv = max(np.dot(n, v), 0); nl = max(np.dot(n, L), 0)
        lm = L + 2 * n * np.dot(-L, n); lm /= np.linalg.norm(lm)
        h = lm + v; h /= np.linalg.norm(h)
        F = 0.04 + 0.96 * (1 - max(np.dot(v, h), 0)) ** 5
        T = 3.0 * (1 - F) * D(max(np.dot(n, h), 0), a) * V(max(np.dot(n, lm), 0), nv, a)
        hs = L + v; hs /= np.linalg.norm(hs); Fd = 0.04 + 0.96 * (1 - max(np.dot(v, hs), 0)) ** 5
        pred = (1 - Fd) * T  # mix(l_diffuse = transmitted, specular, fresnel): the specular part is the highlight only
        got = img[py, px].mean()
        if np.ptp(img[py, px]) > 3: continue  # the blue sphere behind: not the black background
        if nl > 0.05 and D(max(np.dot(n, hs), 0), a) * 3 < 0.01: rows.append((px, py, nl, float(srgb(pred)), got))
rows.sort(key=lambda r: -r[4])
him = load(sys.argv[2]) if len(sys.argv) > 2 else None
print("pixels where the sun is in front of the glass (N.L > 0.05), away from its highlight: x y N.L predicted viewer")
for r in rows[:12]: print("%3d %3d %.2f %6.1f %6.1f" % r, "himalaya %.1f" % him[r[1], r[0]].mean() if him is not None else "")
e = np.array([r[3] - r[4] for r in rows]); print("grey pixels (over the black background) n %d, predicted - viewer: median %.1f, mean |.| %.1f (8-bit steps)" % (len(rows), np.median(e), np.abs(e).mean()))
