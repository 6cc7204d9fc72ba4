"""Himalaya from Python: a warm renderer that returns numpy arrays.

    import himalaya
    r = himalaya.Renderer(backend="vulkan")
    img = r.render("model.glb", size=(512, 512), camera=0, quality="high")
    img.display   # (512, 512, 4) uint8, sRGB-encoded, tonemapped
    img.hdr       # (512, 512, 4) float32, linear radiance before tonemapping
    s = r.load("model.glb", env="studio.exr")   # stays loaded while the handle lives
    r.render(s, size=(256, 256), camera=1)

Keywords are hm_render's options without the leading "--" ('_' for '-'): scene, size, camera,
env, exposure, quality, debug_mode, tonemap, no_shadows, reference, spp, ... (hm_render --help).
The device (backend, gl_context, adapter, validation) and binding (auto, groups or bindless: how
material textures are bound) are fixed per Renderer. Bad options raise
UsageError (a ValueError); a job that fails (a scene that does not load, a camera it does not
have) raises RenderError (a RuntimeError), each with the renderer's message.
"""

import json
from dataclasses import dataclass, field

from . import _himalaya

UsageError = _himalaya.UsageError
RenderError = _himalaya.RenderError
Scene = _himalaya.Scene

__all__ = ["Renderer", "Image", "Scene", "UsageError", "RenderError"]


@dataclass
class Image:
    """One rendered job: `display` (H, W, 4) uint8 and `hdr` (H, W, 4) float32 or None."""

    display: object
    hdr: object
    warnings: list = field(default_factory=list)
    timings_ms: dict = field(default_factory=dict)
    scene_cached: bool = False
    passes: list = field(default_factory=list)


def _options_json(options):
    out = {}
    for key, value in options.items():
        if value is None:
            continue
        if isinstance(value, tuple):
            value = list(value)
        out[key] = value
    return json.dumps(out)


class Renderer:
    """A device and its renderer, kept warm across render() calls (pipelines, loaded scenes,
    environment bakes; caches bounded by cache_mib each)."""

    def __init__(self, backend="vulkan", gl_context=None, adapter=None, validation=False, cache_mib=1024, binding=None):
        device = {"backend": backend, "gl_context": gl_context, "adapter": adapter, "validation": bool(validation), "binding": binding}
        self._r = _himalaya.Renderer(_options_json(device), int(cache_mib))

    @property
    def device(self):
        """The device that opened: backend, name, api_version, driver, context."""
        return self._r.device()

    def load(self, scene, **options):
        """Loads `scene` (a .gltf/.glb path, "demo" or "stress:...") with its scene options (env,
        memory_budget, variant, bc5_normals, anisotropy; quality sets the environment bake) and keeps it
        loaded while the returned handle lives."""
        return self._r.load(_options_json(dict(options, scene=scene)))

    def render(self, scene="demo", hdr=True, **options):
        """Renders `scene` (a path, "demo", or a handle from load()) with hm_render's options;
        returns an Image. hdr=False skips the HDR readback."""
        handle = scene if isinstance(scene, _himalaya.Scene) else None
        if handle is None:
            options = dict(options, scene=scene)
        display, linear, info = self._r.render(_options_json(options), handle, bool(hdr))
        return Image(display, linear, info["warnings"], info["ms"], info["scene_cached"], info["passes"])

    def run_job(self, job, where="<job>"):
        """Renders one job of a job list (a dict or a JSON line, as hm_render --jobs reads it),
        writes its outputs, and returns its manifest record as a dict (status "ok" or "failed",
        never raising for the job's own failure)."""
        line = job if isinstance(job, str) else json.dumps(job)
        return json.loads(self._r.run_job(line, where))

    def cache_summary(self):
        return self._r.cache_summary()
