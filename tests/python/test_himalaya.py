"""The himalaya Python module (issue 21) on the device of HM_TEST_BACKEND (lavapipe in CI):
numpy images that equal hm_render's PNG of the same options, analytic background pixels in both
the display and the HDR image, scene handles that stay loaded, and errors as Python exceptions
with the renderer's messages. Run by ctest with PYTHONPATH=<build>/python and HM_RENDER set."""

import base64
import json
import os
import struct
import subprocess
import tempfile
import unittest
import zlib

import numpy as np

import himalaya


def read_png(path):
    """RGBA8 non-interlaced PNG (what hm_render writes) as an (H, W, 4) uint8 array."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert (depth, colour) == (8, 6), (depth, colour)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * 4
    out = np.zeros((height, stride), np.int32)
    prev = np.zeros(stride, np.int32)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = np.frombuffer(raw, np.uint8, stride, y * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, np.int32)
        for x in range(stride):
            a = cur[x - 4] if x >= 4 else 0
            b = prev[x]
            c = prev[x - 4] if x >= 4 else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[x] = (line[x] + p) & 255
        out[y], prev = cur, cur
    return out.reshape(height, width, 4).astype(np.uint8)


BACKEND = os.environ.get("HM_TEST_BACKEND", "vulkan")
DEVICE = {"vulkan": {"backend": "vulkan"}, "gl-osmesa": {"backend": "gl"}, "gl-egl": {"backend": "gl", "gl_context": "egl"}}[BACKEND]


class HimalayaTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.r = himalaya.Renderer(**DEVICE)
        cls.tmp = tempfile.TemporaryDirectory()

    def test_display_equals_hm_render(self):
        img = self.r.render("demo", size=(48, 32), camera=0, quality="low", exposure=1.5)
        self.assertEqual(img.display.shape, (32, 48, 4))
        self.assertEqual(img.display.dtype, np.uint8)
        self.assertEqual(img.hdr.shape, (32, 48, 4))
        self.assertEqual(img.hdr.dtype, np.float32)
        self.assertTrue(np.isfinite(img.hdr).all())
        png = os.path.join(self.tmp.name, "demo.png")
        args = [os.environ["HM_RENDER"], "--size", "48x32", "--camera", "0", "--quality", "low", "--exposure", "1.5", "-o", png]
        args += ["--backend", DEVICE["backend"]] + (["--gl-context", DEVICE["gl_context"]] if "gl_context" in DEVICE else [])
        subprocess.run(args, check=True, capture_output=True)
        np.testing.assert_array_equal(img.display, read_png(png))

    def test_background_is_analytic(self):
        # --tonemap none with a background: the top-left pixel (no geometry, no sky) is the linear
        # colour in the HDR image and its sRGB encoding on display (0.5 -> 188, 0.25 -> 137).
        img = self.r.render("demo", size=(32, 20), tonemap="none", background=(0.5, 0.25, 0.0), quality="low")
        np.testing.assert_allclose(img.hdr[0, 0, :3], [0.5, 0.25, 0.0], atol=1e-3)
        np.testing.assert_allclose(img.display[0, 0, :3].astype(int), [188, 137, 0], atol=1)

    def test_scene_handle_stays_loaded(self):
        s = self.r.load("demo")
        self.assertIn("demo", repr(s))
        a = self.r.render(s, size=(40, 24), quality="low", debug_mode="normals")
        b = self.r.render(s, size=(40, 24), quality="low", debug_mode="normals")
        c = self.r.render("demo", size=(40, 24), quality="low", debug_mode="normals")
        np.testing.assert_array_equal(a.display, b.display)
        np.testing.assert_array_equal(a.display, c.display)
        self.assertTrue(c.scene_cached)  # the handle's scene is the cache's
        self.assertGreater(a.timings_ms["render"], 0.0)

    def test_errors_are_exceptions_with_the_message(self):
        missing = os.path.join(self.tmp.name, "missing.glb")
        with self.assertRaises(himalaya.RenderError) as e:
            self.r.render(missing, size=(16, 16))
        self.assertIn("missing.glb: file not found", str(e.exception))
        self.assertIsInstance(e.exception, RuntimeError)
        with self.assertRaises(himalaya.UsageError) as e:
            self.r.render("demo", size=(16, 16), quality="ultra")
        self.assertIn("--quality: expected low, medium, high or reference, got 'ultra'", str(e.exception))
        self.assertIsInstance(e.exception, ValueError)
        with self.assertRaises(himalaya.UsageError) as e:
            self.r.render("demo", sise=(16, 16))
        self.assertIn("unknown option '--sise'", str(e.exception))
        with self.assertRaises(himalaya.UsageError) as e:
            self.r.render("demo", backend="gl")
        self.assertIn("fixed for the whole process", str(e.exception))
        with self.assertRaises(himalaya.UsageError) as e:  # the binding path is the Renderer's (Renderer(binding=...))
            self.r.render("demo", binding="groups")
        self.assertIn("\"binding\" is fixed for the whole process", str(e.exception))
        with self.assertRaises(himalaya.UsageError) as e:
            self.r.render(self.r.load("demo"), env="x.hdr")
        self.assertIn("env belongs to the scene handle", str(e.exception))
        with self.assertRaises(himalaya.RenderError) as e:
            self.r.render("demo", size=(16, 16), camera=7)
        self.assertIn("--camera 7: the scene has 1 camera(s)", str(e.exception))
        with self.assertRaises(himalaya.UsageError):
            himalaya.Renderer(backend="metal")
        with self.assertRaises(himalaya.UsageError) as e:  # read before any device is made
            himalaya.Renderer(binding="sideways", **DEVICE)
        self.assertIn("--binding: expected auto, groups or bindless, got 'sideways'", str(e.exception))
        # The renderer still works after every failure.
        self.assertEqual(self.r.render("demo", size=(16, 16), quality="low").display.shape, (16, 16, 4))

    def test_gltf_file_and_its_variants(self):
        # A glTF file through the module (it once failed: libstb linked after the static draco
        # brought draco's tinygltf into the module), and KHR_materials_variants as a scene option.
        tri = base64.b64encode(struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)).decode()
        doc = {"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_materials_variants"],
               "extensions": {"KHR_materials_variants": {"variants": [{"name": "Blue"}]}},
               "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64," + tri}],
               "bufferViews": [{"buffer": 0, "byteLength": 36}],
               "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
               "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]}, "doubleSided": True},
                             {"pbrMetallicRoughness": {"baseColorFactor": [0, 0, 1, 1]}, "doubleSided": True}],
               "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0, "extensions": {
                   "KHR_materials_variants": {"mappings": [{"material": 1, "variants": [0]}]}}}]}],
               "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
        path = os.path.join(self.tmp.name, "variants.gltf")
        with open(path, "w") as f:
            json.dump(doc, f)
        plain = self.r.render(self.r.load(path), size=(24, 24), quality="low")
        self.assertTrue(any("'Blue'" in w for w in plain.warnings), plain.warnings)
        blue = self.r.render(self.r.load(path, variant="Blue"), size=(24, 24), quality="low")
        self.assertFalse(np.array_equal(plain.display, blue.display))
        with self.assertRaises(himalaya.UsageError) as e:
            self.r.render(self.r.load(path), variant="Blue")
        self.assertIn("variant belongs to the scene handle", str(e.exception))
        with self.assertRaises(himalaya.RenderError) as e:
            self.r.load(path, variant="Red")
        self.assertIn("no material variant 'Red' (its variants: 'Blue')", str(e.exception))

    def test_run_job_writes_and_reports(self):
        out = os.path.join(self.tmp.name, "job.png")
        rec = self.r.run_job({"id": "j", "size": [24, 16], "quality": "low", "output": out})
        self.assertEqual(rec["status"], "ok", rec)
        self.assertEqual(rec["outputs"][0]["path"], out)
        self.assertEqual(read_png(out).shape, (16, 24, 4))
        bad = self.r.run_job({"id": "k", "scene": "/nonexistent.glb", "output": out + "2"})
        self.assertEqual(bad["status"], "failed")
        self.assertIn("/nonexistent.glb", bad["error"])
        self.assertFalse(os.path.exists(out + "2"))


if __name__ == "__main__":
    unittest.main()
