#!/usr/bin/env python3
"""Writes the fidelity report's scenes (issue 33) into a folder: glTF files made here, so that
nothing depends on a download. Each scene has a camera; each comes twice, `NAME.gltf` (no lights:
lit by the uniform environment `uniform.hdr`, also written here) and `NAME-sun.gltf` (one
KHR_lights_punctual directional light, for punctual light only).

usage: make_scenes.py OUT_DIR
"""
import base64
import json
import math
import os
import struct
import sys
import zlib

SEGMENTS, RINGS = 48, 24
ENV_RADIANCE_RGBE = (205, 205, 205, 128)  # 205/256 = 0.80078 in every channel (stb and the Sample Viewer decode alike)
SUN_LUX = 3.0


def sphere(radius=1.0):
    """Positions, normals, tangents (xyzw), uvs and indices of a UV sphere about the origin."""
    pos, nrm, tan, uv, idx = [], [], [], [], []
    for r in range(RINGS + 1):
        v = r / RINGS
        theta = v * math.pi
        for s in range(SEGMENTS + 1):
            u = s / SEGMENTS
            phi = u * 2.0 * math.pi
            n = (math.sin(theta) * math.cos(phi), math.cos(theta), -math.sin(theta) * math.sin(phi))
            pos += [radius * c for c in n]
            nrm += n
            tan += [-math.sin(phi), 0.0, -math.cos(phi), 1.0]
            uv += [u, v]
    for r in range(RINGS):
        for s in range(SEGMENTS):
            a = r * (SEGMENTS + 1) + s
            b = a + SEGMENTS + 1
            idx += [a, b, a + 1, a + 1, b, b + 1]
    return pos, nrm, tan, uv, idx


def png(width, height, pixel):
    """An RGBA8 PNG of pixel(x, y) -> (r, g, b, a)."""
    rows = b"".join(b"\0" + bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))


class Gltf:
    def __init__(self):
        self.j = {"asset": {"version": "2.0", "generator": "himalaya bench/fidelity/make_scenes.py"}, "scene": 0,
                  "scenes": [{"nodes": []}], "nodes": [], "meshes": [], "materials": [], "accessors": [],
                  "bufferViews": [], "buffers": [], "extensionsUsed": []}
        self.bin = bytearray()
        self.sphere_mesh = None

    def view(self, data, target=None):
        while len(self.bin) % 4:
            self.bin += b"\0"
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target:
            v["target"] = target
        self.bin += data
        self.j["bufferViews"].append(v)
        return len(self.j["bufferViews"]) - 1

    def accessor(self, values, kind, comps, ctype=5126, target=34962, minmax=False):
        fmt = "<%d%s" % (len(values), "f" if ctype == 5126 else "I")
        a = {"bufferView": self.view(struct.pack(fmt, *values), target), "componentType": ctype,
             "count": len(values) // comps, "type": kind}
        if minmax:
            a["min"] = [min(values[i::comps]) for i in range(comps)]
            a["max"] = [max(values[i::comps]) for i in range(comps)]
        self.j["accessors"].append(a)
        return len(self.j["accessors"]) - 1

    def material(self, m):
        self.j["materials"].append(m)
        for ext in m.get("extensions", {}):
            if ext not in self.j["extensionsUsed"]:
                self.j["extensionsUsed"].append(ext)
        return len(self.j["materials"]) - 1

    def image(self, name, data):
        self.j.setdefault("images", []).append({"uri": name})
        self.j.setdefault("samplers", [{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}])
        self.j.setdefault("textures", []).append({"source": len(self.j["images"]) - 1, "sampler": 0})
        self.files[name] = data
        return len(self.j["textures"]) - 1

    def sphere_at(self, translation, material, radius=1.0):
        if self.sphere_mesh is None:
            pos, nrm, tan, uv, idx = sphere()
            self.sphere_attrs = {"POSITION": self.accessor(pos, "VEC3", 3, minmax=True),
                                 "NORMAL": self.accessor(nrm, "VEC3", 3), "TANGENT": self.accessor(tan, "VEC4", 4),
                                 "TEXCOORD_0": self.accessor(uv, "VEC2", 2)}
            self.sphere_idx = self.accessor(idx, "SCALAR", 1, ctype=5125, target=34963)
            self.sphere_mesh = {}
        if material not in self.sphere_mesh:
            self.j["meshes"].append({"primitives": [{"attributes": self.sphere_attrs, "indices": self.sphere_idx,
                                                     "material": material}]})
            self.sphere_mesh[material] = len(self.j["meshes"]) - 1
        node = {"mesh": self.sphere_mesh[material], "translation": list(translation)}
        if radius != 1.0:
            node["scale"] = [radius] * 3
        self.j["nodes"].append(node)
        self.j["scenes"][0]["nodes"].append(len(self.j["nodes"]) - 1)

    def camera(self, eye, yfov=0.5):
        # Looking down -Z from eye (the scenes are laid out in the z = 0 plane).
        self.j["cameras"] = [{"type": "perspective", "perspective": {"yfov": yfov, "znear": 0.1, "zfar": 100.0}}]
        self.j["nodes"].append({"camera": 0, "translation": list(eye)})
        self.j["scenes"][0]["nodes"].append(len(self.j["nodes"]) - 1)

    def write(self, out_dir, name, sun):
        j = json.loads(json.dumps(self.j))
        if sun:
            j["extensionsUsed"].append("KHR_lights_punctual")
            j["extensions"] = {"KHR_lights_punctual": {"lights": [
                {"type": "directional", "color": [1.0, 1.0, 1.0], "intensity": SUN_LUX}]}}
            # From the upper left front: direction (-Z of the node) = normalize(1, -1, -1).
            q = quat_look(( 1.0, -1.0, -1.0))
            j["nodes"].append({"rotation": q, "extensions": {"KHR_lights_punctual": {"light": 0}}})
            j["scenes"][0]["nodes"].append(len(j["nodes"]) - 1)
        if not j["extensionsUsed"]:
            del j["extensionsUsed"]
        j["buffers"] = [{"uri": name + ".bin", "byteLength": len(self.bin)}]
        with open(os.path.join(out_dir, name + ("-sun" if sun else "") + ".gltf"), "w") as f:
            json.dump(j, f, indent=1)
        with open(os.path.join(out_dir, name + ".bin"), "wb") as f:
            f.write(self.bin)
        for fname, data in self.files.items():
            with open(os.path.join(out_dir, fname), "wb") as f:
                f.write(data)


def quat_look(d):
    """The rotation taking -Z to the unit vector along d."""
    n = math.sqrt(sum(c * c for c in d))
    d = [c / n for c in d]
    # axis = (-Z) x d, angle = acos(-Z . d)
    ax = (0.0 * d[2] - (-1.0) * d[1], (-1.0) * d[0] - 0.0 * d[2], 0.0)
    s = math.sqrt(ax[0] ** 2 + ax[1] ** 2)
    angle = math.acos(max(-1.0, min(1.0, -d[2])))
    k = math.sin(angle / 2) / s
    return [ax[0] * k, ax[1] * k, 0.0, math.cos(angle / 2)]


def new():
    g = Gltf()
    g.files = {}
    return g


BASE = [0.8, 0.45, 0.25, 1.0]


def scenes():
    """name -> Gltf"""
    out = {}
    # Roughness (columns) by metallic (rows).
    g = new()
    steps = [0.0, 0.25, 0.5, 0.75, 1.0]
    for row, metal in enumerate([0.0, 0.5, 1.0]):
        for col, rough in enumerate(steps):
            m = g.material({"pbrMetallicRoughness": {"baseColorFactor": BASE, "metallicFactor": metal, "roughnessFactor": rough}})
            g.sphere_at(((col - 2) * 2.2, (1 - row) * 2.2, 0.0), m)
    g.camera((0.0, 0.0, 16.0), yfov=0.6)
    out["grid"] = g
    # A white rough metal (issue 33: multi-scatter on punctual light).
    g = new()
    m = g.material({"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 1.0, "roughnessFactor": 1.0}})
    g.sphere_at((0, 0, 0), m)
    g.camera((0.0, 0.0, 5.0))
    out["white-rough-metal"] = g

    def single(name, material, files=None):
        g = new()
        mat = material(g) if callable(material) else material
        g.sphere_at((0, 0, 0), g.material(mat))
        g.camera((0.0, 0.0, 5.0))
        out[name] = g

    checker = png(64, 64, lambda x, y: (230, 200, 60, 255) if ((x // 8) + (y // 8)) % 2 else (40, 90, 200, 255))
    single("textured", lambda g: {"pbrMetallicRoughness": {"baseColorTexture": {"index": g.image("checker.png", checker)},
                                                           "metallicFactor": 0.0, "roughnessFactor": 0.5}})

    def bumps(x, y):
        # Sine bumps: the normal of h = 0.5 sin(2 pi 4 u) sin(2 pi 4 v), tangent space, +Y up (glTF).
        u, v = (x + 0.5) / 64, (y + 0.5) / 64
        k = 2 * math.pi * 4 * 0.08
        dx = k * math.cos(2 * math.pi * 4 * u) * math.sin(2 * math.pi * 4 * v)
        dy = k * math.sin(2 * math.pi * 4 * u) * math.cos(2 * math.pi * 4 * v)
        n = (-dx, -dy, 1.0)
        l = math.sqrt(sum(c * c for c in n))
        return tuple(int(round((c / l * 0.5 + 0.5) * 255)) for c in n) + (255,)

    normal_png = png(64, 64, bumps)
    single("normal-mapped", lambda g: {"pbrMetallicRoughness": {"baseColorFactor": BASE, "metallicFactor": 0.0, "roughnessFactor": 0.4},
                                       "normalTexture": {"index": g.image("bumps.png", normal_png)}})
    pbr = {"baseColorFactor": BASE, "metallicFactor": 0.0, "roughnessFactor": 0.4}
    exts = {
        "clearcoat": {"KHR_materials_clearcoat": {"clearcoatFactor": 1.0, "clearcoatRoughnessFactor": 0.1}},
        "sheen": {"KHR_materials_sheen": {"sheenColorFactor": [0.9, 0.9, 0.9], "sheenRoughnessFactor": 0.5}},
        "specular": {"KHR_materials_specular": {"specularFactor": 0.5, "specularColorFactor": [0.2, 1.0, 0.2]}},
        "ior": {"KHR_materials_ior": {"ior": 2.0}},
        "iridescence": {"KHR_materials_iridescence": {"iridescenceFactor": 1.0, "iridescenceIor": 1.3,
                                                      "iridescenceThicknessMaximum": 400.0}},
        "anisotropy": {"KHR_materials_anisotropy": {"anisotropyStrength": 0.8, "anisotropyRotation": 0.0}},
        "emissive-strength": {"KHR_materials_emissive_strength": {"emissiveStrength": 2.0}},
        "unlit": {"KHR_materials_unlit": {}},
    }
    for name, ext in exts.items():
        m = {"pbrMetallicRoughness": dict(pbr), "extensions": ext}
        if name == "emissive-strength":
            m["emissiveFactor"] = [0.2, 0.1, 0.05]
        single(name, m)
    # Transmission (and volume): a thin glass in front of a coloured opaque sphere.
    for name, ext in {"transmission": {"KHR_materials_transmission": {"transmissionFactor": 1.0}},
                      "volume": {"KHR_materials_transmission": {"transmissionFactor": 1.0},
                                 "KHR_materials_volume": {"thicknessFactor": 1.0, "attenuationColor": [0.9, 0.5, 0.3],
                                                          "attenuationDistance": 1.0}}}.items():
        g = new()
        glass = g.material({"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0, "roughnessFactor": 0.1},
                            "extensions": ext})
        back = g.material({"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.5, 0.9, 1], "metallicFactor": 0.0, "roughnessFactor": 0.6}})
        g.sphere_at((0.6, 0.4, -2.5), back, radius=1.2)
        g.sphere_at((-0.4, -0.2, 0.5), glass, radius=0.8)
        g.camera((0.0, 0.0, 6.0))
        out[name] = g
    # BLEND: a half-transparent sphere in front of an opaque one; MASK: a cut-out checker.
    g = new()
    front = g.material({"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.2, 0.2, 0.5], "metallicFactor": 0.0, "roughnessFactor": 0.5},
                        "alphaMode": "BLEND"})
    back = g.material({"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.5, 0.9, 1], "metallicFactor": 0.0, "roughnessFactor": 0.6}})
    g.sphere_at((0.6, 0.4, -2.5), back, radius=1.2)
    g.sphere_at((-0.4, -0.2, 0.5), front, radius=0.8)
    g.camera((0.0, 0.0, 6.0))
    out["blend"] = g
    mask_png = png(64, 64, lambda x, y: (220, 220, 220, 255) if ((x // 8) + (y // 8)) % 2 else (220, 220, 220, 0))
    single("mask", lambda g: {"pbrMetallicRoughness": {"baseColorTexture": {"index": g.image("mask.png", mask_png)},
                                                       "metallicFactor": 0.0, "roughnessFactor": 0.5},
                              "alphaMode": "MASK", "alphaCutoff": 0.5, "doubleSided": True})
    return out


def write_env(path):
    w, h = 64, 32
    with open(path, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (h, w))
        f.write(bytes(ENV_RADIANCE_RGBE) * (w * h))


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    for name, g in scenes().items():
        g.write(out, name, sun=False)
        g.write(out, name, sun=True)
    write_env(os.path.join(out, "uniform.hdr"))
    print("%d scenes (x2: uniform environment, sun) in %s" % (len(scenes()), out))


if __name__ == "__main__":
    main()
