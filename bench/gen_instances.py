#!/usr/bin/env python3
"""Writes a glTF of N instances (nodes) of one normal-mapped quad, for the scale cases of
issue 31 (bench/README.md, "instances"). CI cannot fetch such files, so they are generated.

  gen_instances.py OUT.gltf --count N [--layout grid|row] [--light point|directional]
                   [--materials M] [--range R]

grid: a square grid of quads in the XZ plane (facing +Y), a point light above its centre.
row: N quads in one row along +X, a directional light (four shadow cascades by default).
--materials M gives M materials (instance i uses material i % M), each with the same normal
map; --range gives the point light a range (default: none, as the issue's file had).
Writes OUT.gltf, OUT.bin (the quad) and OUT_normal.png (a 4x4 normal map) beside it.
"""
import argparse
import json
import os
import struct
import zlib


def png_rgba(w, h, rows):
    def chunk(kind, data):
        c = struct.pack(">I", len(data)) + kind + data
        return c + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    raw = b"".join(b"\0" + bytes(r) for r in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--count", type=int, required=True)
    ap.add_argument("--layout", choices=["grid", "row"], default="grid")
    ap.add_argument("--light", choices=["point", "directional"], default=None)
    ap.add_argument("--materials", type=int, default=1)
    ap.add_argument("--range", type=float, default=0.0)
    ap.add_argument("--spacing", type=float, default=1.5)
    a = ap.parse_args()
    light = a.light or ("point" if a.layout == "grid" else "directional")
    base = os.path.splitext(a.out)[0]
    stem = os.path.basename(base)

    # The quad: 4 vertices (position, normal, tangent, uv), 2 triangles, facing +Y.
    pos = [(-0.5, 0, -0.5), (0.5, 0, -0.5), (0.5, 0, 0.5), (-0.5, 0, 0.5)]
    uv = [(0, 0), (1, 0), (1, 1), (0, 1)]
    idx = [0, 2, 1, 0, 3, 2]  # counter-clockwise seen from +Y
    blob = b"".join(struct.pack("<3f", *p) for p in pos)
    blob += b"".join(struct.pack("<3f", 0, 1, 0) for _ in pos)
    blob += b"".join(struct.pack("<4f", 1, 0, 0, 1) for _ in pos)
    blob += b"".join(struct.pack("<2f", *t) for t in uv)
    blob += struct.pack("<6H", *idx) + b"\0\0"
    with open(base + ".bin", "wb") as f:
        f.write(blob)
    # A 4x4 normal map with a gentle bump (tangent-space, +Z up).
    rows = []
    for y in range(4):
        r = []
        for x in range(4):
            r += [128 + (x - 2) * 12, 128 + (y - 2) * 12, 240, 255]
        rows.append(r)
    with open(base + "_normal.png", "wb") as f:
        f.write(png_rgba(4, 4, rows))

    n = a.count
    side = max(1, int(round(n ** 0.5)))
    nodes = []
    for i in range(n):
        if a.layout == "grid":
            x, z = (i % side - (side - 1) / 2) * a.spacing, (i // side - (side - 1) / 2) * a.spacing
        else:
            x, z = i * a.spacing, 0.0
        nodes.append({"mesh": i % a.materials, "translation": [round(x, 4), 0, round(z, 4)]})
    if light == "point":
        lnode = {"translation": [0, 4, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}}
        ldef = {"type": "point", "intensity": 200.0, "color": [1, 1, 1]}
        if a.range > 0:
            ldef["range"] = a.range
    else:
        # Down and along the row: every cascade sees a stretch of it.
        lnode = {"rotation": [-0.3826834, 0.0, 0.0, 0.9238795], "extensions": {"KHR_lights_punctual": {"light": 0}}}
        ldef = {"type": "directional", "intensity": 3.0, "color": [1, 1, 1]}
    nodes.append(lnode)
    nbytes = len(blob)
    attrs = {"POSITION": 0, "NORMAL": 1, "TANGENT": 2, "TEXCOORD_0": 3}
    materials = [{"name": f"m{m}", "pbrMetallicRoughness": {"baseColorFactor": [0.4 + 0.6 * ((m * 37) % 11) / 10, 0.6, 0.5, 1],
                                                           "metallicFactor": 0.0, "roughnessFactor": 0.6},
                  "normalTexture": {"index": 0}} for m in range(a.materials)]
    gltf = {
        "asset": {"version": "2.0", "generator": "himalaya bench/gen_instances.py"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [ldef]}},
        "scene": 0,
        "scenes": [{"nodes": list(range(n + 1))}],
        "nodes": nodes,
        # One mesh per material (a mesh's primitive names its material); all share the quad.
        "meshes": [{"primitives": [{"attributes": attrs, "indices": 4, "material": m}]} for m in range(a.materials)],
        "materials": materials,
        "textures": [{"source": 0}],
        "images": [{"uri": stem + "_normal.png"}],
        "buffers": [{"uri": stem + ".bin", "byteLength": nbytes}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48, "target": 34962},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 48, "target": 34962},
                        {"buffer": 0, "byteOffset": 96, "byteLength": 64, "target": 34962},
                        {"buffer": 0, "byteOffset": 160, "byteLength": 32, "target": 34962},
                        {"buffer": 0, "byteOffset": 192, "byteLength": 12, "target": 34963}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                       "min": [-0.5, 0, -0.5], "max": [0.5, 0, 0.5]},
                      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
                      {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC4"},
                      {"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC2"},
                      {"bufferView": 4, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    }
    with open(a.out, "w") as f:
        json.dump(gltf, f, separators=(",", ":"))


if __name__ == "__main__":
    main()
