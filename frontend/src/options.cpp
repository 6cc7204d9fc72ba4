#include "hm/frontend/options.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <tuple>
#include <vector>

#include <tinyexr.h>

#include "hm/rhi/pipeline_cache.h"
#include "hm/scene/animation.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/gltf.h"
#include "hm/scene/image.h"

namespace hm::frontend {
namespace {

// "R,G,B" or one value for all three; finite and non-negative.
glm::vec3 parse_rgb(const std::string& s, const std::string& what) {
    glm::vec3 c(0.0f);
    int n = 0;
    size_t pos = 0;
    const double big = std::numeric_limits<float>::max();
    for (;;) {
        const size_t comma = s.find(',', pos);
        const std::string part = s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
        if (n == 3) throw UsageError(what + ": expected R,G,B or one number, got '" + s + "'");
        c[n++] = float(parse_real(part, what, 0.0, big));
        if (comma == std::string::npos) break;
        pos = comma + 1;
    }
    if (n == 1)
        c = glm::vec3(c.x);
    else if (n != 3)
        throw UsageError(what + ": expected R,G,B or one number, got '" + s + "'");
    return c;
}

std::string debug_mode_list() {
    std::string out;
    size_t col = 24;
    for (uint32_t i = 0; i <= uint32_t(renderer::DebugMode::ContactShadows); ++i) {
        const std::string m = renderer::to_string(renderer::DebugMode(i));
        if (col + m.size() + 1 > 96) {
            out += "\n";  // CommandLine::help() indents the next line
            col = 24;
        }
        out += m + " ";
        col += m.size() + 1;
    }
    return out;
}

}  // namespace

void add_options(CommandLine& cl, Options& o) {
    cl.text("--scene", "NAME|FILE",
            "demo (default), demo-lights (point and spot lights only),\nstress[:INSTANCES[:TRIANGLES]], skinned[:INSTANCES] (animated "
            "skinned tubes),\nor a .gltf/.glb file",
            o.scene)
        .choice("--backend", backend_words(), "rendering backend (default vulkan; webgpu: Dawn, --adapter picks its adapter)", o.backend,
                kBackendChoices)
        .custom("--gl-context", "osmesa|egl", "GL context provider (default osmesa; egl for the GPU machine)",
                [&o](const std::string& n, const std::string& v) {
                    o.gl_context_given = true;
                    o.gl_context = CommandLine::pick(kGlContextChoices, n, v);
                })
        .text("--adapter", "TEXT", "pick the GPU / EGL device / Dawn adapter whose name contains TEXT", o.adapter)
        .size("--size", "output size in pixels (default 1280x720)", o.width, o.height)
        .text("--camera", "INDEX|NAME", "a glTF camera; default: automatic framing of the scene's bounds", o.camera)
        .text("--env", "FILE|none",
              "environment map (.hdr or .exr, equirectangular): lights the scene and enables the skybox; default: a scene\n"
              "with no lights is lit by the built-in neutral environment (not seen); none: no environment",
              o.env)
        .real("--exposure", "X", "exposure multiplier (default 1)", o.exposure, 0.0, 1e30)
        .custom("--debug-mode", "MODE", debug_mode_list(),
                [&o](const std::string&, const std::string& v) {
                    if (!renderer::parse_debug_mode(v.c_str(), o.debug_mode))
                        throw UsageError("--debug-mode: unknown mode '" + v + "' (see --help)");
                })
        .custom("--quality", "PRESET", "low medium high (default) reference",
                [&o](const std::string&, const std::string& v) {
                    o.quality = v;
                    renderer::Quality q;
                    if (!renderer::parse_quality(v, q))
                        throw UsageError("--quality: expected low, medium, high or reference, got '" + v + "'");
                })
        .choice("--tonemap", "aces|hill|none",
                "ACES filmic: Narkowicz's fit (default) or Hill's fit; none writes\n"
                "linear radiance times exposure, clamped to [0, 1], sRGB-encoded",
                o.tonemap,
                {{"aces", renderer::Tonemap::AcesNarkowicz}, {"hill", renderer::Tonemap::AcesHill}, {"none", renderer::Tonemap::None}})
        .custom("--background", "R,G,B", "linear HDR colour where no geometry or sky is drawn\n(default 0.05,0.06,0.08)",
                [&o](const std::string& n, const std::string& v) {
                    o.background = parse_rgb(v, n);
                    o.background_given = true;
                })
        .custom("--ambient", "R,G,B", "constant ambient radiance for scenes without --env (default none)",
                [&o](const std::string& n, const std::string& v) {
                    o.ambient = parse_rgb(v, n);
                    o.ambient_given = true;
                })
        .custom("--anisotropy", "N",
                "anisotropic filtering of mipmapped material textures, 1..16\n"
                "(default 8, 1 = off; clamped to what the device supports)",
                [&o](const std::string& n, const std::string& v) { o.anisotropy = float(parse_integer<uint32_t>(v, n, 1, 16)); })
        .flag("--bc5-normals", "compress normal maps to BC5 where the device supports it", o.bc5_normals)
        .flag("--no-shadows", "turn off shadow maps (and contact shadows)", o.no_shadows)
        .integer("--shadow-resolution", "N", "texels per side of each sun cascade (default: the --quality preset's)", o.shadow_resolution,
                 64u, 8192u)
        .real("--shadow-bias-slope", "S",
              "rasterizer slope bias of shadow casters, in units of the caster's depth slope\n"
              "(default 1; the slope is implementation-defined: Vulkan allows max(|dz/dx|, |dz/dy|))",
              o.shadow_bias_slope, 0.0, 64.0)
        .real("--shadow-normal-offset", "T", "receiver offset along its normal, in cascade texels (default 1)", o.shadow_normal_offset, 0.0,
              64.0)
        .flag("--no-ao", "turn off GTAO", o.no_ao)
        .integer("--probes", "N",
                 "irradiance probes: the diffuse ambient, and the scale of the environment's\n"
                 "reflection, from a grid of N probes along the scene's longest axis,\n"
                 "path-traced once per scene (default 0 = off)",
                 o.probes, 0u, 32u)
        .flag("--no-contact-shadows", "turn off screen-space contact shadows", o.no_contact)
        .flag("--no-light-culling", "shade every point/spot light at every pixel (no light-cull pass)", o.no_light_culling)
        .flag("--no-culling", "draw every instance in every view (camera, cascades, shadow layers); the same image", o.no_culling)
        .choice("--culling", "auto|gpu|cpu",
                "where the views' instances are culled and their draws built: auto (default)\n"
                "culls on the GPU from 4096 instances where the device can, gpu always, cpu never",
                o.culling, culling_choices())
        .choice("--binding", "auto|groups|bindless",
                "how material textures are bound: auto (default) puts them in one texture\n"
                "array where the device has descriptor indexing, else a group per material\n"
                "(batch: for the whole process; python: Renderer(binding=...))",
                o.binding, binding_choices())
        .choice("--skinning", "gpu|cpu",
                "where skinned and morphed meshes are posed: the skinning compute\n"
                "pass (default) or the CPU, uploading the posed vertices",
                o.skinning, {{"gpu", renderer::Skinning::Gpu}, {"cpu", renderer::Skinning::Cpu}})
        .integer("--lights", "N", "add N point/spot lights on a grid over the scene (every 4th a spot)", o.lights, 0u, 65536u)
        .flag("--no-sky",
              "the environment lights the scene but is not seen: --background shows where it\n"
              "would (the Sample Viewer's renderEnvironmentMap = false; hm_compare sets it)",
              o.no_sky)
        .flag("--no-multiscatter", "turn off the GGX multiple-scattering energy compensation (--multiscatter off)", o.no_multiscatter)
        .choice("--multiscatter", "both|image-only|off",
                "GGX multiple-scattering energy compensation: on image and direct light\n"
                "(default, Filament's choice), on image light only (the Khronos Sample\n"
                "Viewer's choice), or off",
                o.multiscatter, {{"both", Multiscatter::Both}, {"image-only", Multiscatter::ImageOnly}, {"off", Multiscatter::Off}})
        .choice("--ibl-fresnel", "exact|roughness",
                "the image light's split-sum Fresnel: f0 A + B (default, the exact split\n"
                "sum), or Fdez-Aguera's roughness-dependent Schlick term in place of f0\n"
                "(the Khronos Sample Viewer's choice: brighter towards grazing angles)",
                o.ibl_rough_fresnel, {{"exact", false}, {"roughness", true}})
        .choice("--iridescence-angle", "half|view",
                "KHR_materials_iridescence under direct light: the film at each light's\n"
                "microfacet angle V.H (default), or once at N.V for every light (the\n"
                "Khronos Sample Viewer's choice)",
                o.iridescence_view_angle, {{"half", false}, {"view", true}})
        .choice("--multiscatter-model", "filament|fdez-aguera",
                "the multiple-scattering term: Filament's 1 + f0 (1/E - 1) (default), or\n"
                "Fdez-Aguera's 1 + Ems Favg / (1 - Favg Ems) (the Khronos Sample Viewer's\n"
                "choice: darker for a coloured rough metal)",
                o.multiscatter_fdez_aguera, {{"filament", false}, {"fdez-aguera", true}})
        .choice("--msaa", "1|2|4|8",
                "multisample anti-aliasing: samples per pixel (default 1 = off); a count\n"
                "the device lacks is an error that names the counts it has",
                o.msaa, {{"1", 1u}, {"2", 2u}, {"4", 4u}, {"8", 8u}})
        .flag("--fxaa", "FXAA post-process anti-aliasing of the tonemapped image", o.fxaa)
        .choice("--reference", "raster|path",
                "path: render the path-traced reference of the same camera instead\n"
                "of the raster passes (every backend; prints progress and its noise)",
                o.reference, {{"raster", false}, {"path", true}})
        .integer("--spp", "N", "reference samples per pixel (default 64)", o.spp, 1u, 1u << 24)
        .real("--time-limit", "SECONDS", "stop the reference after this much tracing, whatever --spp says", o.time_limit_s, 0.0, 1e9, true)
        .custom("--reference-view", "full|shadow-visibility|ao|ibl-one-bounce",
                "what the reference integrates: the image (default), or the truth\n"
                "of one raster effect (shadow-light visibility, AO within the --quality\n"
                "preset's AO radius, environment light after one bounce, unoccluded)",
                [&o](const std::string&, const std::string& v) {
                    if (!renderer::parse_reference_view(v, o.reference_settings.view))
                        throw UsageError("--reference-view: expected full, shadow-visibility, ao or ibl-one-bounce, got '" + v + "'");
                })
        // Zero is meaningful for both (direct light only; the first sequence).
        .integer("--bounces", "N", "reference path length after the camera hit, 0..64 (default 8; 0: direct light)",
                 o.reference_settings.max_bounces, 0u, 64u)
        .integer("--seed", "N", "reference sample sequence (default 0; equal seeds, equal images)", o.reference_settings.seed, 0u,
                 0x7FFFFFFFu)
        .text("--output -o", "FILE", "PNG to write (default out/render.png)", o.output)
        .text("--exr", "FILE",
              "also write the HDR buffer (linear, before tonemapping) as OpenEXR\n"
              "(the outputs are written together or not at all)",
              o.exr_output)
        .custom("--memory-budget", "MIB",
                "what a loaded glTF may occupy in memory (default 2048); an asset\n"
                "over it is refused before the allocation",
                [&o](const std::string& n, const std::string& v) { o.memory_budget = parse_integer<uint64_t>(v, n, 1, 1u << 20) << 20; })
        .text("--variant", "NAME",
              "show the glTF file's KHR_materials_variants variant NAME (the\n"
              "warnings list the file's variants; a name it lacks is an error)",
              o.variant)
        .custom("--animation", "N", "pose the glTF scene with its animation N (0-based; default: rest pose)",
                [&o](const std::string& n, const std::string& v) { o.animation = int(parse_integer<uint32_t>(v, n, 0, 1u << 30)); })
        .real("--time", "SECONDS", "the time in --animation to render (default 0; clamped to its keys)", o.animation_time, -1e9, 1e9)
        .integer("--frames", "N", "render N frames (the last is written; timings are of the last)", o.frames, 1u, 16384u)
        .integer("--frames-in-flight", "K",
                 "frames the CPU records ahead of the GPU (1 waits for each frame; default 2); batch: images whose readback, "
                 "encode and write overlap the next job's rendering",
                 o.frames_in_flight, 1u, 3u)
        .flag("--timings", "print per-pass GPU time", o.timings)
        .flag("--explain-passes", "print which passes ran and why each other pass did not", o.explain_passes)
        .flag("--validation", "enable the Vulkan validation layer / GL KHR_debug output", o.validation)
        .flag("--no-pipeline-cache",
              "neither read nor write the on-disk pipeline cache (default: on, in\n"
              "$XDG_CACHE_HOME/himalaya, else ~/.cache/himalaya; docs/pipeline-cache.md)",
              o.no_pipeline_cache)
        .flag("--help -h", "this text", o.help);
}

SceneRequest scene_request(const Options& o, const renderer::RenderSettings& settings) {
    return {.source = o.scene,
            .environment = o.env,
            .no_sky = o.no_sky,
            .memory_budget = o.memory_budget,
            .variant = o.variant,
            .lights = o.lights,
            .animation = o.animation,
            .animation_time = o.animation_time,
            .options = scene_options(o, settings)};
}

RenderRequest render_request(const Options& o) {
    RenderRequest r;
    r.settings = render_settings(o);
    r.scene = scene_request(o, r.settings);
    r.view = {.camera = o.camera, .width = o.width, .height = o.height};
    r.frames = o.frames;
    if (o.reference)
        r.reference =
            ReferenceRequest{.spp = o.spp, .time_limit_s = o.time_limit_s, .settings = o.reference_settings, .report_rate = o.timings};
    r.output = o.output;
    r.exr_output = o.exr_output;
    return r;
}

scene::Scene load_scene(const Options& o) { return load_scene(scene_request(o, render_settings(o))); }
scene::Scene load_rest_scene(const Options& o) { return load_rest_scene(scene_request(o, render_settings(o))); }
renderer::CameraView pick_camera(const Options& o, const scene::Scene& s) { return pick_camera(render_request(o), s); }

rhi::DeviceDesc device_desc(const Options& o) {
    rhi::DeviceDesc d;
    d.backend = o.backend;
    d.gl_context = o.gl_context;
    d.validation = o.validation;
    d.adapter = o.adapter;
    if (!o.no_pipeline_cache) d.pipeline_cache_dir = rhi::default_pipeline_cache_dir();
    return d;
}

renderer::RenderSettings render_settings(const Options& o) {
    renderer::RenderSettings r;
    renderer::Quality q = renderer::Quality::High;
    renderer::parse_quality(o.quality, q);
    renderer::apply_quality(r, q);
    r.frames_in_flight = o.frames_in_flight;
    r.exposure = o.exposure;
    r.debug_mode = o.debug_mode;
    r.tonemap = o.tonemap;
    r.ao.enabled = !o.no_ao;
    if (o.probes > 0) {
        r.probes.enabled = true;
        r.probes.resolution = o.probes;
    }
    r.contact.enabled = !o.no_contact && !o.no_shadows;
    r.light_culling = !o.no_light_culling;
    r.cull_views = !o.no_culling;
    r.culling = o.culling;
    r.skinning = o.skinning;
    r.shadow.enabled = !o.no_shadows;
    if (o.shadow_resolution) r.shadow.resolution = o.shadow_resolution;
    if (o.shadow_bias_slope >= 0.0) r.shadow.depth_bias_slope = float(o.shadow_bias_slope);
    if (o.shadow_normal_offset >= 0.0) r.shadow.normal_offset = float(o.shadow_normal_offset);
    r.multiscatter = !o.no_multiscatter && o.multiscatter != Multiscatter::Off;
    r.multiscatter_direct = o.multiscatter == Multiscatter::Both;
    r.ibl_rough_fresnel = o.ibl_rough_fresnel;
    r.iridescence_view_angle = o.iridescence_view_angle;
    r.multiscatter_fdez_aguera = o.multiscatter_fdez_aguera;
    r.msaa = o.msaa;
    r.fxaa = o.fxaa;
    if (o.background_given) r.background = glm::vec4(o.background, 1.0f);
    if (o.ambient_given) r.ambient = o.ambient;
    return r;
}

renderer::SceneOptions scene_options(const Options& o, const renderer::RenderSettings& settings) {
    return {.bc5_normal_maps = o.bc5_normals, .ibl = settings.ibl, .max_anisotropy = o.anisotropy};
}

uint64_t triangle_count(const scene::Scene& s) {
    uint64_t tris = 0;
    for (const auto& inst : s.instances)
        if (inst.mesh >= 0 && size_t(inst.mesh) < s.meshes.size())
            for (const auto& p : s.meshes[inst.mesh].primitives)
                if (p.topology == scene::Topology::Triangles) tris += p.indices.size() / 3;
    return tris;
}

void print_scene_warnings(const scene::Scene& s, const char* program) {
    for (const auto& w : s.warnings)
        std::fprintf(stderr, "%s: %s: %s\n", program, w == kDefaultEnvironmentNote ? "note" : "warning", w.c_str());
}

std::vector<float> read_hdr_rgba(rhi::Device& device, const renderer::Renderer& r) {
    const rhi::Texture* hdr = r.hdr();
    if (!hdr) throw std::runtime_error("no HDR buffer to write (the forward pass did not run)");
    const auto bytes = device.read_texture(*hdr);
    std::vector<float> rgba(size_t(hdr->width()) * hdr->height() * 4);
    // The raster's HDR target is RGBA16F; the path tracer's mean is RGBA32F.
    if (hdr->desc().format == rhi::Format::RGBA32F) {
        if (bytes.size() != rgba.size() * 4) throw std::runtime_error("HDR readback has the wrong size");
        std::memcpy(rgba.data(), bytes.data(), bytes.size());
        return rgba;
    }
    if (hdr->desc().format != rhi::Format::RGBA16F || bytes.size() != rgba.size() * 2)
        throw std::runtime_error("HDR buffer is neither RGBA16F nor RGBA32F");
    for (size_t i = 0; i < rgba.size(); ++i) {
        uint16_t h;
        std::memcpy(&h, bytes.data() + 2 * i, 2);
        rgba[i] = rhi::half_to_float(h);
    }
    return rgba;
}

}  // namespace hm::frontend
