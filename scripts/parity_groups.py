#!/usr/bin/python3
# Pixel-parity analysis between two implementations (issue 33, item 4): which pixels differ by
# more than 5/255, in which connected groups, and why. Written for this project; needs numpy
# (Debian's python3-numpy, /usr/bin/python3) and ImageMagick's `convert` to read PNGs.
#
#   parity_groups.py groups A.png B.png [N]   pixels past 5/255 and the N largest 8-connected groups
#   parity_groups.py causes DIR DEV_A DEV_B   split the demo's differing pixels by cause, from an
#                                             hm_parity --out DIR of scripts/parity_causes.sh's jobs
#   parity_groups.py references LOG...        the "[reference]" lines of test logs as a table
#
# A pixel is off when one of its R, G, B, A channels differs by more than 5 of 255 (Filament's
# rule, test::ImageRule and hm_parity's default).
import re
import subprocess
import sys

import numpy as np

STEPS = 5


def load(path):
    size = subprocess.run(["identify", "-format", "%w %h", path], capture_output=True, text=True, check=True).stdout
    w, h = map(int, size.split())
    raw = subprocess.run(["convert", path, "-depth", "8", "rgba:-"], capture_output=True, check=True).stdout
    return np.frombuffer(raw, np.uint8).reshape(h, w, 4).astype(np.int32)


def off(a, b, steps=STEPS):
    return np.abs(a - b).max(axis=2) > steps


def groups(mask, diff):
    """8-connected groups of `mask`: (pixels, x0, x1, y0, y1, largest difference), largest first."""
    h, w = mask.shape
    label = np.zeros(mask.shape, np.int32)
    found = []
    for y, x in zip(*np.nonzero(mask)):
        if label[y, x]:
            continue
        n = len(found) + 1
        label[y, x] = n
        stack, pix = [(y, x)], []
        while stack:
            cy, cx = stack.pop()
            pix.append((cy, cx))
            for dy in (-1, 0, 1):
                for dx in (-1, 0, 1):
                    ny, nx = cy + dy, cx + dx
                    if 0 <= ny < h and 0 <= nx < w and mask[ny, nx] and not label[ny, nx]:
                        label[ny, nx] = n
                        stack.append((ny, nx))
        ys = np.array([p[0] for p in pix])
        xs = np.array([p[1] for p in pix])
        found.append((len(pix), xs.min(), xs.max(), ys.min(), ys.max(), int(diff[ys, xs].max())))
    found.sort(reverse=True)
    return found


def cmd_groups(a_path, b_path, n=25):
    a, b = load(a_path), load(b_path)
    d = np.abs(a - b).max(axis=2)
    m = d > STEPS
    print(f"past {STEPS}/255: {m.sum()} of {m.size} ({100 * m.mean():.3f} %), differing {(d > 0).sum()}, largest {d.max()}/255")
    g = groups(m, d)
    print(f"groups: {len(g)}")
    for row in g[:n]:
        print("  %4d px  x %d..%d  y %d..%d  largest %d" % row)


def grow(mask, r=1):
    out = mask.copy()
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            out |= np.roll(np.roll(mask, dy, 0), dx, 1)
    return out


def cmd_causes(root, dev_a, dev_b):
    """Attributes each demo pixel past 5/255 to the first cause that explains it:
    coverage:  the pixel (or a neighbour) also differs in the normals debug mode, which shows
               geometry only (rasterization: silhouettes, the alpha-tested holes);
    texture:   it differs in the base-colour mode, which shows only the sampled base-colour texture
               (filtering of the minified checker: LOD and trilinear weights);
    shadow:    it differs in the demo but not with --no-shadows (shadow-map and contact-shadow edges);
    shading:   the rest (per-pixel arithmetic: AO, lighting)."""
    def pair(job):
        return load(f"{root}/{dev_a}/{job}.png"), load(f"{root}/{dev_b}/{job}.png")

    demo = off(*pair("demo"))
    normals = grow(off(*pair("normals")))
    base = grow(off(*pair("base-color")))
    no_shadow = off(*pair("no-shadows"))
    left = demo.copy()
    rows = []
    for name, m in (("coverage (differs in the normals mode)", normals), ("texture filtering (differs in base colour only)", base)):
        rows.append((name, left & m))
        left &= ~m
    rows.append(("shadow maps (gone with --no-shadows)", left & ~no_shadow))
    left &= no_shadow
    rows.append(("shading (the rest)", left))
    n = demo.size
    print(f"| cause | pixels | % of the image |\n| --- | ---: | ---: |")
    for name, m in rows:
        print(f"| {name} | {m.sum()} | {100 * m.sum() / n:.3f} |")
    print(f"| all past {STEPS}/255 | {demo.sum()} | {100 * demo.mean():.3f} |")


def cmd_references(logs):
    pat = re.compile(r"\[reference\] (\S+) (\S+): \d+ of (\d+) pixels past \d+/255 \(([\d.]+) %, allowed ([\d.]+) %\), largest (\d+)/255; past n/255: (.*)")
    rows = {}
    for log in logs:
        for line in open(log, errors="replace"):
            m = pat.search(line)
            if not m:
                continue
            name, backend, pixels, _, allowed, largest, steps = m.groups()
            past = dict(kv.split(": ") for kv in steps.split(", "))
            rows[(name, backend)] = (int(pixels), int(past["5"]), int(largest), float(allowed))
    print("| reference | device | pixels | past 5/255 | % past 5/255 | largest | goal 0.1 % |")
    print("| --- | --- | ---: | ---: | ---: | ---: | --- |")
    for (name, backend), (pixels, p5, largest, _) in sorted(rows.items()):
        pct = 100.0 * p5 / pixels
        print(f"| {name} | {backend} | {pixels} | {p5} | {pct:.3f} | {largest} | {'yes' if pct <= 0.1 else '**no**'} |")
    over = sum(1 for (p, p5, _, _) in rows.values() if 100.0 * p5 / p > 0.1)
    print(f"\n{len(rows)} images, {over} past 0.1 %")


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("groups", "causes", "references"):
        sys.exit(__doc__ if __doc__ else "usage: parity_groups.py groups|causes|references ...")
    if sys.argv[1] == "groups":
        cmd_groups(sys.argv[2], sys.argv[3], int(sys.argv[4]) if len(sys.argv) > 4 else 25)
    elif sys.argv[1] == "causes":
        cmd_causes(*sys.argv[2:5])
    else:
        cmd_references(sys.argv[2:])
