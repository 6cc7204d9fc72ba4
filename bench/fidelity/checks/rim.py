# The glass sphere's rim in env/transmission (uniform radiance 0.8, black behind the glass):
# per pixel of row Y, N.V from the camera ray, the GGX directional albedo E(N.V) (roughness 0.1,
# f0 0.04) by Monte Carlo, and the predicted sRGB value 0.8 E against both renderers.
import subprocess, sys, numpy as np
sys.argv += []
exec(open(__import__("os").path.join(__import__("os").path.dirname(__import__("os").path.abspath(__file__)), "ggx_albedo.py")).read().split('rough, f0 = float')[0])
def load(p):
    w, h = map(int, subprocess.run(["identify", "-format", "%w %h", p], capture_output=True, text=True).stdout.split())
    raw = subprocess.run(["convert", p, "-depth", "8", "rgb:-"], capture_output=True).stdout
    return np.frombuffer(raw, np.uint8).reshape(h, w, 3).astype(int)
def srgb(x):
    x = min(max(x, 0), 1); return (12.92 * x if x <= 0.0031308 else 1.055 * x ** (1 / 2.4) - 0.055) * 255
hi, vw = load(sys.argv[1]), load(sys.argv[2])
cam = np.array([0, 0, 6.0]); c = np.array([-0.4, -0.2, 0.5]); R = 0.8; t = np.tan(0.25); W = H = 256; py = int(sys.argv[3])
for px in range(14, 44):
    dx = ((px + 0.5) / W * 2 - 1) * t; dy = (1 - (py + 0.5) / H * 2) * t
    r = np.array([dx, dy, -1.0]); r /= np.linalg.norm(r)
    oc = cam - c; b = np.dot(oc, r); disc = b * b - (np.dot(oc, oc) - R * R)
    if disc <= 0: continue
    p = cam + r * (-b - np.sqrt(disc)); n = (p - c) / R; mu = max(np.dot(n, -r), 1e-4)
    e = albedo(mu, 0.1, 0.04, 1 << 18)
    print(f"x {px}: N.V {mu:.3f}  truth {srgb(0.8 * e):6.1f}  himalaya {hi[py, px, 0]:4d}  viewer {vw[py, px, 0]:4d}")
