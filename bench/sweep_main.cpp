// hm_sweep (issues 6 and 15, "Show what accuracy costs in time"): renders the demo scene with
// the synthetic sky as the truth, the path-traced reference of the same camera (issue 15: the
// raster path's material model, every light and the environment, multiple bounces, pixel
// box-filtered), then one series per knob (that knob varied, the others at the "high" preset)
// and the four presets; per configuration: median per-pass GPU times and the error of the HDR
// buffer against the truth. Per preset also the error of two components against their own
// truths: the shadow light's visibility (raster: shadow maps + PCF + contact shadows, debug
// mode shadow-visibility) and ambient occlusion (GTAO against cosine-weighted visibility within
// the same radius), and the image light (issue 35: against truths through pixel centres and
// box-filtered, with the share of the error on edges and the bias off them; --components-only
// runs only that, docs/accuracy.md). Writes PREFIX.csv, PREFIX.md and (with gnuplot) PREFIX.png
// (+ .gp/.dat).
//
// The truth's own noise is measured, not assumed: it is traced as two independent halves
// (seeds 0 and 1); the display RMSE between them over 2 is the standard error of their mean,
// which is the truth. Samples double until that is below the smallest step between adjacent
// values of any knob (or --truth-seconds runs out), and the table says which.
// The aliasing floor: the reference preset rendered at 2x2 supersampling against itself at 1x
// (only the anti-aliasing knobs msaa and fxaa reduce it; the path tracer, box-filtering every
// pixel, has none). The fxaa rows are measured on the tonemapped output (Config::ldr).
//
// Error definitions (all over the RGB channels of the HDR buffer, alpha ignored):
//   rmse_display  root mean square error of the display image: exposure (1), ACES (Narkowicz,
//                 the renderer's default curve, clamped to [0, 1]) then sRGB encoding
//   psnr_db       PSNR of the same display image, peak 1
//   rmse_hdr      root mean square error in linear HDR radiance (dominated by a few specular
//                 fireflies of the sun and the 3-lux light on the smooth spheres: read with care)
//   psnr_hdr_db   PSNR in linear HDR relative to the reference's peak channel value
//   max_abs_err   the largest absolute channel error in linear HDR
//   frac_visible  fraction of pixels where some channel of the display image (as for psnr_db)
//                 differs from the reference's by more than 1/255 (one 8-bit code)
//   rmse_display_1x, frac_visible_1x
//                 the same against the reference preset rendered at 1x (no supersampling): how
//                 far a knob is from the renderer's own best, the sweep's truth before issue 15
// The Pareto front, the presets table and the plot use rmse_display (against the path tracer).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>
#include <tuple>

#include "hm/frontend/atomic_output.h"
#include "hm/frontend/cli_parse.h"
#include "hm/frontend/options.h"
#include "hm/frontend/render_request.h"

#include "hm/renderer/renderer.h"
#include "hm/rhi/device.h"
#include "hm/scene/builtin_scenes.h"
#include "stats.h"

using namespace hm;

namespace {

struct Options {
    bool help = false;
    rhi::DeviceDesc device{.gl_context = rhi::GlContext::Egl};
    uint32_t w = 320, h = 180;
    uint32_t frames = 3;
    std::string out = "bench/results/sweep";
    uint32_t truth_max_spp = 1024;  // per half
    double truth_seconds = 600.0;   // tracing budget for the truth
    // demo, demo-lights (point and spot lights only: adds the punctual shadow knobs), or
    // stress[:INSTANCES[:TRIANGLES]] (spheres on a grid, no ground: issue 35's second scene).
    std::string scene = "demo";
    // Issue 35: the components against their own truths, and where their error lies.
    bool components_only = false;  // skip the knob series: the presets' components (and full image) only
    uint32_t component_spp = 64;   // per half of each component's truth
    // Per component (its --maps name: shadow-visibility, ambient-occlusion, image-light): its own
    // sample count in place of component_spp, and the components measured (empty: all).
    std::map<std::string, uint32_t> component_spp_for;
    std::vector<std::string> components;
    std::string truth_cache;  // a folder for traced truths, reused by a later run of the same key
    std::string maps;         // a folder for per-component error maps (PNG) of the presets
    std::vector<std::string> presets{"low", "medium", "high", "reference"};
    std::vector<std::string> knobs;  // --knobs: only these series (empty: every knob)
    std::string shader_dir;          // recompile the pass shaders from here (hot reload): old against new in one binary
    // --attribute: the whole image's error split by light path and raster term (issue 35).
    bool attribute = false;
};

// The lights a truth or raster image of the attribution sees: the sun (the scene's directional
// lights) and the environment, each on or off, and the path length of the truth.
struct Lighting {
    bool sun = true, env = true;
    uint32_t bounces = 8;  // ReferenceSettings::max_bounces; 0: direct light only
    bool operator==(const Lighting&) const = default;
    // The truth cache key's suffix: empty for the full image's lighting.
    std::string key() const {
        std::string k;
        if (!sun) k += "-nosun";
        if (!env) k += "-noenv";
        if (bounces != 8) k += "-b" + std::to_string(bounces);
        return k;
    }
};

struct Config {
    std::string knob, value;
    renderer::RenderSettings rs;  // rs.ibl's prefilter settings also drive the environment bake
    // Measured on the tonemapped output instead of the HDR buffer: FXAA runs after tonemapping,
    // so its effect is only there (the 8-bit output is mapped back through the display curve).
    bool ldr = false;
};

struct Result {
    Config cfg;
    std::map<std::string, double> pass_ms;  // median per pass
    double total_ms = 0, bake_ms = 0, first_frame_ms = 0;
    double probe_bake_ms = 0;  // the irradiance probes' bake (RenderSettings::probes), when this configuration baked them
    std::string probe_grid;    // its grid, NxNxN
    double rmse = 0, rmse_hdr = 0, psnr = 0, psnr_hdr = 0, max_err = 0, frac = 0;
    // Against the reference preset rendered at the same (1x) resolution: the error the knobs
    // cause, without the aliasing of a 1x render that no knob changes. Front and plot use it.
    double rmse_knob = 0, frac_knob = 0;
    bool pareto = false;
};

struct Truth {
    std::vector<float> image;
    uint32_t spp = 0;    // both halves together
    double noise = 0.0;  // display standard error of the mean of the halves
    double seconds = 0.0, gpu_ms = 0.0;
    std::string stop;
    double spp_needed = 0;  // extrapolated samples per pixel for a noise below the smallest knob step
    renderer::ReferenceInfo info;
};

struct Component {
    std::string preset, what;
    double rmse = 0, noise = 0, raster_ms = 0, truth_ms = 0;
    uint32_t spp = 0;     // per half of its truth
    double fraction = 0;  // of the pixels: those with geometry (the sky is left out)
    // rmse and noise are against the truth through pixel centres (where the raster samples);
    // rmse_box against the box-filtered truth (the table before issue 35: aliasing included).
    // Attribution (issue 35), over the pixels whose 2x2 supersampled raster shows geometry in
    // all four samples: the raster supersampled against the box-filtered truth, the share of the squared 1x error in edge pixels (the four
    // samples' values span more than kEdgeSpan), the fraction of such pixels, and the mean
    // signed error (raster - truth) off the edges: a bias of the model, not noise.
    double rmse_box = 0, rmse_ss = 0, edge_share = 0, edge_fraction = 0, bias_interior = 0;
};

// The display curve's inverse (exposure 1): the HDR value whose display() is the sRGB-encoded
// value `v` (ACES Narkowicz solved as a quadratic; 1 maps to where the curve reaches 1).
float hdr_from_display(float v) {
    const double y = std::clamp(v <= 0.04045f ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4), 0.0, 1.0);
    const double a = 2.51 - 2.43 * y, b = 0.03 - 0.59 * y, c = -0.14 * y;
    return float((-b + std::sqrt(b * b - 4 * a * c)) / (2 * a));
}

class Sweep {
public:
    Sweep(const Options& o) : o_(o) {
        device_ = rhi::create_device(o.device);
        device_name_ = frontend::device_label(*device_);
        renderer_ = std::make_unique<renderer::Renderer>(*device_);
        frontend::SceneRequest req;
        req.source = o.scene;
        scene_ = frontend::load_scene(req);
        scene_.environment = scene::make_synthetic_sky();
        for (const auto& l : scene_.directional_lights) sun_intensity_.push_back(l.intensity);
    }
    // --shader-dir: the renderer loads a shader when a pass first needs it, and hot reload
    // recompiles the loaded ones, so this runs after every first use (unchanged SPIR-V is kept).
    void reload_shaders() {
        if (o_.shader_dir.empty()) return;
        const auto errors = renderer_->reload_shaders(o_.shader_dir);
        for (const auto& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
        if (!errors.empty()) throw std::runtime_error("--shader-dir " + o_.shader_dir + ": shaders failed to compile");
    }
    const std::string& device_name() const { return device_name_; }
    // --attribute: the lights on for the next renders and traces (the scene is uploaded again when
    // the sun changes; the environment's intensity is a render setting).
    void set_lighting(const Lighting& l) {
        if (l == lighting_) return;
        if (l.sun != lighting_.sun) {
            for (size_t i = 0; i < scene_.directional_lights.size(); ++i)
                scene_.directional_lights[i].intensity = l.sun ? sun_intensity_.at(i) : 0.0f;
            baked_ = false;
        }
        lighting_ = l;
        renderer_->reset_reference();
        traced_seed_ = UINT32_MAX;
    }
    // MSAA counts the renderer accepts on this device (colour and depth).
    uint32_t sample_counts() const { return device_->info().color_sample_counts & device_->info().depth_sample_counts; }
    std::vector<std::string> pass_order;

    // Renders `cfg` at `scale` x the output size; returns the HDR (RGB floats) box-downsampled
    // to the output size, and fills the timings of `r`.
    std::vector<float> run(const Config& config, uint32_t scale, Result& r, bool box = true) {
        using clock = std::chrono::steady_clock;
        Config cfg = config;
        if (!lighting_.env) cfg.rs.env_intensity = 0.0f;
        r.bake_ms = ensure_scene(cfg.rs.ibl);
        const uint32_t W = o_.w * scale, H = o_.h * scale;
        auto output = device_->create_texture({.format = rhi::Format::RGBA8_SRGB,
                                               .width = W,
                                               .height = H,
                                               .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                               .name = "output"});
        const float aspect = float(W) / float(H);
        const auto cam = renderer::from_scene_camera(scene_.cameras.at(0), aspect, scene_.bounds_min, scene_.bounds_max);
        std::map<std::string, std::vector<double>> ms;
        std::vector<double> total;
        const uint32_t probe_bakes = renderer_->probe_info().bakes;
        for (uint32_t f = 0; f < 1 + o_.frames; ++f) {
            const auto t0 = clock::now();
            auto fr = renderer_->render(cam, cfg.rs, *output);
            renderer_->complete(fr);
            if (f == 0) {
                r.first_frame_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
                if (!o_.shader_dir.empty()) {  // the shaders this configuration uses are loaded now: reload, warm up again
                    reload_shaders();
                    auto again = renderer_->render(cam, cfg.rs, *output);
                    renderer_->complete(again);
                }
                continue;  // warm-up (absorbs the BRDF LUT bake and pipeline creation)
            }
            double sum = 0;
            for (const auto& t : fr.timers) {
                if (std::find(pass_order.begin(), pass_order.end(), t.name) == pass_order.end()) pass_order.push_back(t.name);
                ms[t.name].push_back(t.ms);
                sum += t.ms;
            }
            total.push_back(sum);
        }
        for (auto& [k, v] : ms) r.pass_ms[k] = bench::summarize(v).median;
        r.total_ms = bench::summarize(total).median;
        if (const renderer::ProbeInfo pi = renderer_->probe_info(); pi.bakes != probe_bakes) {
            r.probe_bake_ms = pi.bake_ms;
            r.probe_grid = std::to_string(pi.dims[0]) + "x" + std::to_string(pi.dims[1]) + "x" + std::to_string(pi.dims[2]);
        }
        for (const auto& m : device_->take_messages()) std::fprintf(stderr, "message: %s\n", m.text.c_str());

        return cfg.ldr ? read_ldr(*output) : box ? read_hdr(scale) : read_hdr_full(scale);
    }

    // The path-traced truth of `view` at 1x: `spp` samples per pixel from `seed`, continuing
    // the accumulation when only the sample count grew. Returns the mean; adds the GPU time.
    std::vector<float> trace(renderer::ReferenceView view, const renderer::RenderSettings& rs, uint32_t seed, uint32_t spp, double& gpu_ms,
                             renderer::PixelFilter pixel = renderer::PixelFilter::Box) {
        renderer::RenderSettings lit = rs;
        if (!lighting_.env) lit.env_intensity = 0.0f;
        return trace_lit(view, lit, seed, spp, gpu_ms, pixel);
    }
    std::vector<float> trace_lit(renderer::ReferenceView view, const renderer::RenderSettings& rs, uint32_t seed, uint32_t spp,
                                 double& gpu_ms, renderer::PixelFilter pixel) {
        ensure_scene(rs.ibl);
        auto output = device_->create_texture({.format = rhi::Format::RGBA8_SRGB,
                                               .width = o_.w,
                                               .height = o_.h,
                                               .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                               .name = "output"});
        const auto cam = renderer::from_scene_camera(scene_.cameras.at(0), float(o_.w) / float(o_.h), scene_.bounds_min, scene_.bounds_max);
        renderer::ReferenceSettings ref;
        ref.view = view;
        ref.seed = seed;
        ref.ao_radius = rs.ao.radius;
        ref.pixel = pixel;
        ref.max_bounces = lighting_.bounces;
        if (traced_seed_ != seed || traced_view_ != view || traced_pixel_ != pixel) renderer_->reset_reference();
        if (!o_.shader_dir.empty() && renderer_->reference_samples() == 0) {  // load the tracer, reload it from --shader-dir
            ref.samples = 1;
            renderer_->render_reference(cam, rs, ref, *output);
            reload_shaders();
            renderer_->reset_reference();
        }
        while (renderer_->reference_samples() < spp) {
            ref.samples = std::min(16u, spp - renderer_->reference_samples());
            for (const auto& t : renderer_->render_reference(cam, rs, ref, *output).timers)
                if (t.name == "path_trace") gpu_ms += t.ms;
        }
        traced_seed_ = seed;
        traced_view_ = view;
        traced_pixel_ = pixel;
        return read_hdr(1);
    }
    void release_trace() { renderer_->release_reference(); }
    renderer::ReferenceInfo trace_info() const { return renderer_->reference_info(); }
    uint32_t width() const { return o_.w; }
    uint32_t height() const { return o_.h; }

private:
    // (Re)uploads the scene when the environment bake settings change; returns the bake's ms.
    double ensure_scene(const renderer::IblSettings& ibl) {
        if (baked_ && renderer::same_environment_bake(ibl, bake_)) return 0.0;
        const auto t0 = std::chrono::steady_clock::now();
        renderer::SceneOptions so;
        so.ibl = ibl;
        renderer_->set_scene(scene_, so);
        bake_ = ibl;
        baked_ = true;
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }

    // The HDR buffer (RGBA16F raster, RGBA32F reference) as RGB floats, box-downsampled by `scale`.
    std::vector<float> read_hdr(uint32_t scale) {
        const std::vector<float> rgba = frontend::read_hdr_rgba(*device_, *renderer_);
        const uint32_t W = o_.w * scale, H = o_.h * scale;
        if (renderer_->hdr()->width() != W || renderer_->hdr()->height() != H) throw std::runtime_error("unexpected HDR size");
        std::vector<float> out(size_t(o_.w) * o_.h * 3, 0.0f);
        const float inv = 1.0f / float(scale * scale);
        for (uint32_t y = 0; y < H; ++y)
            for (uint32_t x = 0; x < W; ++x) {
                const float* v = &rgba[(size_t(y) * W + x) * 4];
                float* o = &out[(size_t(y / scale) * o_.w + x / scale) * 3];
                for (int c = 0; c < 3; ++c) o[c] += v[c] * inv;
            }
        return out;
    }

    // The HDR buffer at `scale` x the output size, RGB, not downsampled.
    std::vector<float> read_hdr_full(uint32_t scale) {
        const std::vector<float> rgba = frontend::read_hdr_rgba(*device_, *renderer_);
        const size_t n = size_t(o_.w) * scale * o_.h * scale;
        if (rgba.size() != n * 4) throw std::runtime_error("unexpected HDR size");
        std::vector<float> out(n * 3);
        for (size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) out[i * 3 + c] = rgba[i * 4 + c];
        return out;
    }

    // The tonemapped RGBA8_SRGB output as the HDR values display() maps back onto it.
    std::vector<float> read_ldr(const rhi::Texture& output) {
        const auto bytes = device_->read_texture(output);
        std::vector<float> out(size_t(o_.w) * o_.h * 3);
        for (size_t i = 0; i < size_t(o_.w) * o_.h; ++i)
            for (int c = 0; c < 3; ++c) out[i * 3 + c] = hdr_from_display(float(uint8_t(bytes[i * 4 + c])) / 255.0f);
        return out;
    }

    Lighting lighting_;
    std::vector<float> sun_intensity_;
    uint32_t traced_seed_ = UINT32_MAX;
    renderer::ReferenceView traced_view_ = renderer::ReferenceView::Full;
    renderer::PixelFilter traced_pixel_ = renderer::PixelFilter::Box;
    Options o_;
    std::unique_ptr<rhi::Device> device_;
    std::unique_ptr<renderer::Renderer> renderer_;
    scene::Scene scene_;
    std::string device_name_;
    renderer::IblSettings bake_;
    bool baked_ = false;
};

float aces(float x) {
    x = std::clamp(std::isfinite(x) ? x : 0.0f, 0.0f, 65504.0f);
    return std::clamp(x * (2.51f * x + 0.03f) / (x * (2.43f * x + 0.59f) + 0.14f), 0.0f, 1.0f);
}
float srgb(float c) { return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f; }
float display(float hdr, float exposure) { return srgb(aces(hdr * exposure)); }

void compare(const std::vector<float>& ref, const std::vector<float>& img, float exposure, Result& r) {
    double se = 0, se_d = 0, peak = 0, worst = 0;
    size_t over = 0;
    const size_t n = ref.size() / 3;
    for (size_t i = 0; i < n; ++i) {
        bool vis = false;
        for (int c = 0; c < 3; ++c) {
            const double a = ref[i * 3 + c], b = img[i * 3 + c];
            const double e = std::isfinite(b) ? b - a : 1e30;
            se += e * e;
            worst = std::max(worst, std::abs(e));
            peak = std::max(peak, a);
            const double d = double(display(float(b), exposure)) - display(float(a), exposure);
            se_d += d * d;
            if (std::abs(d) > 1.0 / 255.0) vis = true;
        }
        if (vis) ++over;
    }
    const double mse = se / double(ref.size()), mse_d = se_d / double(ref.size());
    r.rmse_hdr = std::sqrt(mse);
    r.rmse = std::sqrt(mse_d);
    r.psnr = mse_d > 0 ? 10.0 * std::log10(1.0 / mse_d) : 999.0;
    r.psnr_hdr = mse > 0 ? 10.0 * std::log10(peak * peak / mse) : 999.0;
    r.max_err = worst;
    r.frac = double(over) / double(n);
}

// Traced truths cached on disk (issue 35: a 64-spp truth costs minutes on a CPU device): raw
// RGB floats behind a header of the size, keyed by everything the trace depends on except the
// tracer itself. Delete the folder when the tracer changes.
std::string cache_key(const Options& o, renderer::ReferenceView view, uint32_t seed, uint32_t spp, float ao_radius,
                      renderer::PixelFilter pixel, const std::string& lighting) {
    char b[200];
    std::snprintf(b, sizeof b, "%s-%s-%ux%u-%uspp-seed%u-r%g%s%s.f32", o.scene.c_str(), renderer::to_string(view), o.w, o.h, spp, seed,
                  view == renderer::ReferenceView::AmbientOcclusion ? ao_radius : 0.0f,
                  pixel == renderer::PixelFilter::Centre ? "-centre" : "", lighting.c_str());
    return b;
}

std::vector<float> cached_trace(Sweep& sweep, const Options& o, renderer::ReferenceView view, const renderer::RenderSettings& rs,
                                uint32_t seed, uint32_t spp, double& gpu_ms, renderer::PixelFilter pixel = renderer::PixelFilter::Box,
                                const Lighting& lighting = {}) {
    const size_t n = size_t(o.w) * o.h * 3;
    std::filesystem::path path;
    if (!o.truth_cache.empty()) {
        path = std::filesystem::path(o.truth_cache) / cache_key(o, view, seed, spp, rs.ao.radius, pixel, lighting.key());
        std::ifstream f(path, std::ios::binary);
        uint32_t wh[2] = {0, 0};
        std::vector<float> v(n);
        if (f && f.read(reinterpret_cast<char*>(wh), sizeof wh) && wh[0] == o.w && wh[1] == o.h &&
            f.read(reinterpret_cast<char*>(v.data()), std::streamsize(n * sizeof(float)))) {
            std::printf("truth read from the cache: %s\n", path.string().c_str());
            return v;
        }
    }
    sweep.set_lighting(lighting);
    auto v = sweep.trace(view, rs, seed, spp, gpu_ms, pixel);
    sweep.set_lighting({});
    if (!path.empty()) {
        std::filesystem::create_directories(path.parent_path());
        std::ofstream f(path, std::ios::binary);
        const uint32_t wh[2] = {o.w, o.h};
        f.write(reinterpret_cast<const char*>(wh), sizeof wh);
        f.write(reinterpret_cast<const char*>(v.data()), std::streamsize(n * sizeof(float)));
        if (!f) throw std::runtime_error(path.string() + ": could not write the cached truth");
    }
    return v;
}

// A pixel whose four supersampled raster values span more than this is an edge (of geometry,
// a shadow or an occluder): its 1x value is one sample of a discontinuity the truth box-filters.
constexpr float kEdgeSpan = 0.25f;

// Closes an output stream and says whether everything reached the file (a full disk, a folder
// made read-only, a name that is a folder); the caller removes what a failed run wrote.
bool close_output(std::ofstream& f, const std::string& path) {
    f.close();
    if (f) return true;
    std::fprintf(stderr, "hm_sweep: %s: could not be written\n", path.c_str());
    return false;
}

// A one-file output: closes it and says "wrote" (exit 0), or names the failure and removes what
// was written of it (exit 1).
int finish_output(std::ofstream& f, const std::string& path) {
    if (!close_output(f, path)) {
        std::error_code ec;
        if (std::filesystem::is_regular_file(path, ec)) std::filesystem::remove(path, ec);
        return 1;
    }
    std::printf("wrote %s\n", path.c_str());
    return 0;
}

void write_png_file(const std::filesystem::path& path, const std::vector<uint8_t>& rgba, uint32_t w, uint32_t h) {
    const auto bytes = frontend::encode_png(rgba.data(), w, h);
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!f) throw std::runtime_error(path.string() + ": could not write the map");
}

// Truth, raster and signed error of one component as PNGs: values through the display curve
// for the image light, as they are for visibility; error red where the raster is brighter,
// blue where darker, full at +-0.5 (visibility) or +-0.25 display units (image light); the sky grey.
void write_maps(const Options& o, const std::string& stem, bool radiance, const std::vector<float>& truth,
                const std::vector<float>& raster) {
    const uint32_t w = o.w, h = o.h;
    std::vector<uint8_t> t(size_t(w) * h * 4, 255), r = t, e = t;
    auto val = [&](float v) { return radiance ? display(v, 1.0f) : std::clamp(v, 0.0f, 1.0f); };
    for (size_t i = 0; i < size_t(w) * h; ++i) {
        const bool sky = raster[i * 3] < -0.5f;
        for (int c = 0; c < 3; ++c) {
            t[i * 4 + c] = uint8_t(std::lround(255.0f * val(truth[i * 3 + c])));
            r[i * 4 + c] = sky ? 128 : uint8_t(std::lround(255.0f * val(raster[i * 3 + c])));
        }
        const double d = sky ? 0.0 : (double(val(raster[i * 3 + 1])) - val(truth[i * 3 + 1])) / (radiance ? 0.25 : 0.5);
        const double m = std::clamp(std::abs(d), 0.0, 1.0);
        const uint8_t hi = 255, lo = uint8_t(std::lround(255.0 * (1.0 - m)));
        e[i * 4 + 0] = sky ? 160 : d > 0 ? hi : lo;
        e[i * 4 + 1] = sky ? 160 : lo;
        e[i * 4 + 2] = sky ? 160 : d < 0 ? hi : lo;
    }
    const std::filesystem::path dir(o.maps);
    std::filesystem::create_directories(dir);
    write_png_file(dir / (stem + "-truth.png"), t, w, h);
    write_png_file(dir / (stem + "-raster.png"), r, w, h);
    write_png_file(dir / (stem + "-error.png"), e, w, h);
}

// The components: the truth's view, the raster's debug mode, the name in tables, and the name on
// the command line and in --maps file names.
struct ComponentKind {
    renderer::ReferenceView view;
    renderer::DebugMode mode;
    const char* what;
    const char* stem;
};
constexpr ComponentKind kComponents[] = {
    {renderer::ReferenceView::ShadowVisibility, renderer::DebugMode::ShadowVisibility, "shadow visibility", "shadow-visibility"},
    {renderer::ReferenceView::AmbientOcclusion, renderer::DebugMode::AO, "ambient occlusion", "ambient-occlusion"},
    {renderer::ReferenceView::IblOneBounce, renderer::DebugMode::ImageLight, "image light", "image-light"}};

// Each preset's components against their own truths (values in [0, 1]: RMSE, no display curve;
// the image light in linear radiance), with the attribution fields of Component.
std::vector<Component> measure_components(Sweep& sweep, const Options& o) {
    std::vector<Component> components;
    for (const auto& name : o.presets) {
        renderer::Quality q;
        if (!renderer::parse_quality(name, q)) throw std::runtime_error("--component-presets: unknown preset '" + name + "'");
        renderer::RenderSettings rs;
        renderer::apply_quality(rs, q);
        for (const auto& [view, mode, what, stem_name] : kComponents) {
            const std::string stem = stem_name;
            if (!o.components.empty() && std::find(o.components.begin(), o.components.end(), stem) == o.components.end()) continue;
            const auto spp_for = o.component_spp_for.find(stem);
            const uint32_t spp = spp_for != o.component_spp_for.end() ? spp_for->second : o.component_spp;
            Component c;
            c.preset = renderer::to_string(q);
            c.what = what;
            c.spp = spp;
            double gpu = 0;
            // The truth at pixel centres (where the raster samples: the approximation's error), and
            // box-filtered (what the display shows: that error plus the raster's aliasing).
            const auto ta = cached_trace(sweep, o, view, rs, 0, spp, gpu, renderer::PixelFilter::Centre);
            const auto tb = cached_trace(sweep, o, view, rs, 1, spp, gpu, renderer::PixelFilter::Centre);
            const auto ba = cached_trace(sweep, o, view, rs, 0, spp, gpu);
            const auto bb = cached_trace(sweep, o, view, rs, 1, spp, gpu);
            Config cfg;
            cfg.rs = rs;
            cfg.rs.debug_mode = mode;
            cfg.rs.background = glm::vec4(-1.0f, -1.0f, -1.0f, 1.0f);  // marks the sky, which neither component covers
            Result r;
            const auto img = sweep.run(cfg, 1, r);
            const auto ss = sweep.run(cfg, 2, r, false);
            c.raster_ms = r.total_ms;
            c.truth_ms = gpu;
            double se = 0, sn = 0, se_box = 0, se_ss = 0, se_edge = 0, se_all_m = 0, bias = 0;
            size_t n = 0, n_m = 0, n_edge = 0, n_int = 0;
            std::vector<float> truth(img.size());
            const uint32_t W = 2 * o.w;
            for (size_t i = 0; i < img.size(); ++i) {
                const double t = 0.5 * (ta[i] + tb[i]);
                truth[i] = float(t);
                if (img[i] < -0.5f) continue;
                ++n;
                se += (img[i] - t) * (img[i] - t);
                sn += (ta[i] - tb[i]) * (ta[i] - tb[i]);
                const double box = 0.5 * (ba[i] + bb[i]);
                se_box += (img[i] - box) * (img[i] - box);
                // The pixel's four supersampled values (channel i % 3).
                const size_t px = i / 3, x = px % o.w, y = px / o.w, ch = i % 3;
                float lo = 1e30f, hi = -1e30f, mean = 0;
                for (uint32_t s = 0; s < 4; ++s) {
                    const float v = ss[((2 * y + s / 2) * W + 2 * x + s % 2) * 3 + ch];
                    lo = std::min(lo, v), hi = std::max(hi, v), mean += 0.25f * v;
                }
                if (lo < -0.5f) continue;  // part sky at 2x2: left out of the attribution
                ++n_m;
                const double e = img[i] - t;
                se_all_m += e * e;
                se_ss += (mean - box) * (mean - box);
                if (hi - lo > kEdgeSpan) {
                    ++n_edge;
                    se_edge += e * e;
                } else {
                    ++n_int;
                    bias += e;
                }
            }
            c.rmse = std::sqrt(se / double(std::max<size_t>(n, 1)));
            c.noise = std::sqrt(sn / double(std::max<size_t>(n, 1))) / 2.0;
            c.fraction = double(n) / double(img.size());
            c.rmse_box = std::sqrt(se_box / double(std::max<size_t>(n, 1)));
            c.rmse_ss = std::sqrt(se_ss / double(std::max<size_t>(n_m, 1)));
            c.edge_share = se_all_m > 0 ? se_edge / se_all_m : 0.0;
            c.edge_fraction = double(n_edge) / double(std::max<size_t>(n_m, 1));
            c.bias_interior = bias / double(std::max<size_t>(n_int, 1));
            std::printf(
                "component %-17s preset %-9s rmse %.5f (truth noise %.5f) | box-filtered truth: 1x %.5f, ss2x %.5f | edges "
                "%.1f%% of pixels, %.1f%% of the squared error | interior bias %+.5f\n",
                what, c.preset.c_str(), c.rmse, c.noise, c.rmse_box, c.rmse_ss, 100.0 * c.edge_fraction, 100.0 * c.edge_share,
                c.bias_interior);
            std::fflush(stdout);
            if (!o.maps.empty()) write_maps(o, c.preset + "-" + stem, view == renderer::ReferenceView::IblOneBounce, truth, img);
            components.push_back(c);
        }
    }
    sweep.release_trace();
    return components;
}

std::vector<Config> configs(bool punctual_lights) {
    using namespace renderer;
    Config high;
    apply_quality(high.rs, Quality::High);
    std::vector<Config> v;
    auto add = [&](const std::string& knob, const std::string& value, auto&& edit) {
        Config c = high;
        c.knob = knob;
        c.value = value;
        edit(c);
        v.push_back(c);
    };
    for (uint32_t r : {512u, 1024u, 2048u, 4096u})
        add("shadow_resolution", std::to_string(r), [&](Config& c) { c.rs.shadow.resolution = r; });
    for (uint32_t n : {1u, 2u, 3u, 4u}) add("shadow_cascades", std::to_string(n), [&](Config& c) { c.rs.shadow.cascades = n; });
    for (int p : {0, 1, 2, 3}) add("pcf_radius", std::to_string(p), [&](Config& c) { c.rs.shadow.pcf_radius = p; });
    add("ao_directions", "off", [&](Config& c) { c.rs.ao.enabled = false; });
    for (uint32_t d : {1u, 2u, 4u, 8u}) add("ao_directions", std::to_string(d), [&](Config& c) { c.rs.ao.directions = d; });
    for (uint32_t s : {2u, 3u, 6u, 12u}) add("ao_steps", std::to_string(s), [&](Config& c) { c.rs.ao.steps = s; });
    add("contact_steps", "off", [&](Config& c) { c.rs.contact.enabled = false; });
    for (uint32_t s : {4u, 8u, 16u, 32u, 64u}) add("contact_steps", std::to_string(s), [&](Config& c) { c.rs.contact.steps = s; });
    for (uint32_t s : {32u, 64u, 128u, 256u, 512u, 1024u})
        add("prefilter_samples", std::to_string(s), [&](Config& c) { c.rs.ibl.prefilter_samples = s; });
    for (uint32_t s : {32u, 64u, 128u, 256u}) add("prefilter_size", std::to_string(s), [&](Config& c) { c.rs.ibl.prefilter_size = s; });
    for (uint32_t s : {16u, 32u, 64u, 128u}) add("lut_size", std::to_string(s), [&](Config& c) { c.rs.ibl.lut_size = s; });
    for (uint32_t s : {64u, 128u, 256u, 512u, 1024u}) add("lut_samples", std::to_string(s), [&](Config& c) { c.rs.ibl.lut_samples = s; });
    // Irradiance probes (issue 35): the grid's resolution along the scene's longest axis. The
    // bake runs once per scene (its time is ProbeInfo::bake_ms, not a frame's).
    add("probes", "off", [&](Config& c) { c.rs.probes.enabled = false; });
    for (uint32_t r : {4u, 8u, 16u, 32u})
        add("probes", std::to_string(r), [&](Config& c) {
            c.rs.probes.enabled = true;
            c.rs.probes.resolution = r;
        });
    // With probes the grid holds the interreflection the multi-bounce fit stands in for, and the
    // large-scale occlusion GTAO's radius does not reach: these two say what each then adds.
    for (uint32_t r : {16u, 32u}) {
        add("probes", std::to_string(r) + "-no-multibounce", [&](Config& c) {
            c.rs.probes.enabled = true;
            c.rs.probes.resolution = r;
            c.rs.ao.multi_bounce = false;
        });
        add("probes", std::to_string(r) + "-no-ao", [&](Config& c) {
            c.rs.probes.enabled = true;
            c.rs.probes.resolution = r;
            c.rs.ao.enabled = false;
        });
    }
    // Anti-aliasing (issue 16). Counts the device lacks are skipped in main().
    for (uint32_t n : {1u, 2u, 4u, 8u}) add("msaa", std::to_string(n), [&](Config& c) { c.rs.msaa = n; });
    for (bool on : {false, true})
        add("fxaa", on ? "on" : "off", [&](Config& c) {
            c.rs.fxaa = on;
            c.ldr = true;  // "off" measured the same way: the pair isolates FXAA
        });
    if (punctual_lights) {  // issue 16: only a scene with point/spot lights has these
        for (uint32_t r : {128u, 256u, 512u, 1024u, 2048u})
            add("punctual_shadow_resolution", std::to_string(r), [&](Config& c) { c.rs.punctual_shadow.resolution = r; });
        for (uint32_t b : {0u, 6u, 12u, 18u, 24u})
            add("punctual_shadow_budget", std::to_string(b), [&](Config& c) { c.rs.punctual_shadow.budget = b; });
    }
    for (auto q : {Quality::Low, Quality::Medium, Quality::High, Quality::Reference}) {
        Config c;  // the preset alone, on default settings (as the viewer's --quality does)
        c.knob = "preset";
        c.value = to_string(q);
        apply_quality(c.rs, q);
        v.push_back(c);
    }
    return v;
}

// The reference: the "reference" preset (every knob at the highest value the sweep tries),
// rendered at 2x2 supersampling and box-downsampled.
Config reference_config() {
    Config c;
    c.knob = "reference";
    c.value = "ss2x";
    renderer::apply_quality(c.rs, renderer::Quality::Reference);
    // The presets leave the punctual shadows at their defaults; the reference takes the
    // highest values the sweep tries.
    c.rs.punctual_shadow.resolution = 2048;
    c.rs.punctual_shadow.budget = renderer::kMaxPunctualShadowLayers;
    return c;
}

// A component's name on the command line (its --maps name, kComponents' stem).
void require_component(const std::string& option, const std::string& name) {
    for (const ComponentKind& k : kComponents)
        if (name == k.stem) return;
    throw frontend::UsageError(option + ": unknown component '" + name + "' (shadow-visibility, ambient-occlusion or image-light)");
}

// The non-empty items of a comma-separated list.
std::vector<std::string> split_list(const std::string& v) {
    std::vector<std::string> items;
    std::stringstream ss(v);
    for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) items.push_back(item);
    return items;
}

void add_options(frontend::CommandLine& cl, Options& o) {
    cl.choice("--backend", "vulkan|gl", "rendering backend (default vulkan)", o.device.backend, frontend::kBackendChoices)
        .choice("--gl-context", "egl|osmesa", "GL context provider (default egl)", o.device.gl_context, frontend::kGlContextChoices)
        .text("--adapter", "TEXT", "GPU / EGL device name substring", o.device.adapter)
        .size("--size", "output size (default 320x180; the reference renders at 2x and is box-downsampled)", o.w, o.h)
        .integer("--frames", "N", "timed frames per configuration after 1 warm-up frame (default 3)", o.frames, 1u, 100000u)
        .text("--out", "PREFIX", "writes PREFIX.csv, PREFIX.md, PREFIX.gp, PREFIX.dat, PREFIX.png\n(default bench/results/sweep)", o.out)
        .integer("--truth-spp", "N", "most path-traced samples per pixel per half of the truth (default 1024)", o.truth_max_spp, 2u,
                 1u << 24)
        .real("--truth-seconds", "S", "tracing budget of the truth (default 600)", o.truth_seconds, 0.0, 1e9, true)
        .custom("--scene", "demo|demo-lights|stress[:N[:T]]",
                "the demo scene (default), it lit only by point and spot lights\n(adds the punctual_shadow_resolution and "
                "_budget knobs), or N spheres of T triangles\non a grid without ground (default 1000 x 1000)",
                [&o](const std::string& n, const std::string& v) {
                    if (v != "demo" && v != "demo-lights" && !frontend::is_stress_scene(v))
                        throw frontend::UsageError(n + ": expected demo, demo-lights or stress[:N[:T]], got '" + v + "'");
                    o.scene = v;
                })
        .flag("--components-only",
              "only the presets' components against their own truths and the presets'\nwhole image against "
              "the truth (--truth-spp per half), with their attribution (issue 35)",
              o.components_only)
        .flag("--attribute",
              "only the whole image's error split by light path and raster term, per preset (issue 35;\n"
              "--truth-spp per half of the whole truth, --component-spp of its parts)",
              o.attribute)
        .custom("--component-spp", "N|NAME=N,...",
                "samples per pixel per half of each component's truth (default 64); NAME=N\n(shadow-visibility, "
                "ambient-occlusion, image-light) sets one component's",
                [&o](const std::string& n, const std::string& v) {
                    std::stringstream ss(v);
                    for (std::string item; std::getline(ss, item, ',');) {
                        const auto eq = item.find('=');
                        const std::string name = eq == std::string::npos ? "" : item.substr(0, eq);
                        if (!name.empty()) require_component(n, name);
                        const uint32_t spp =
                            frontend::parse_integer<uint32_t>(eq == std::string::npos ? item : item.substr(eq + 1), n, 1u, 1u << 20);
                        if (name.empty())
                            o.component_spp = spp;
                        else
                            o.component_spp_for[name] = spp;
                    }
                })
        .custom("--components", "LIST",
                "comma-separated components to measure (default all: shadow-visibility,\nambient-occlusion,image-light); "
                "given, --components-only skips the whole image",
                [&o](const std::string& n, const std::string& v) {
                    o.components.clear();
                    std::stringstream ss(v);
                    for (std::string item; std::getline(ss, item, ',');) {
                        require_component(n, item);
                        o.components.push_back(item);
                    }
                })
        .text("--truth-cache", "DIR", "keep traced truths in DIR and reuse them (delete it when the tracer changes)", o.truth_cache)
        .text("--maps", "DIR", "write each preset's per-component truth, raster and error maps (PNG) into DIR", o.maps)
        .custom("--component-presets", "LIST", "comma-separated presets for the components (default low,medium,high,reference)",
                [&o](const std::string&, const std::string& v) { o.presets = split_list(v); })
        .custom("--knobs", "LIST", "comma-separated knob series to run (default all; e.g. probes,preset)",
                [&o](const std::string&, const std::string& v) { o.knobs = split_list(v); })
        .text("--shader-dir", "DIR",
              "compile the pass shaders from DIR instead of the built-in ones (e.g. an older checkout's\n"
              "shaders/, to measure the old approximation against the same truth)",
              o.shader_dir)
        .flag("--help -h", "this text", o.help);
}

std::string fmt(double v, const char* f = "%.3f") {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

// The components table of PREFIX.md and PREFIX-components.md.
void write_components_table(std::ostream& f, const std::vector<Component>& components) {
    f << "\n## Components against their own truths\n\nEach preset's raster approximation of one effect against the path "
         "tracer's truth of that effect alone (`--reference-view`), RMSE over the pixels that show geometry (no display curve) of "
         "visibility in [0, 1], or for the image light of linear radiance; truth: 2 x `spp` samples per pixel "
         "through each pixel's centre, where the raster samples (`RMSE`: the approximation's error; "
         "its noise measured the same way). `box`: against the box-filtered truth (each pixel's area, as the display shows it: "
         "the approximation's error plus the raster's aliasing), the raster at 1x and at 2x2 supersampling. `edges` = pixels "
         "whose four supersampled raster values span more than "
      << kEdgeSpan
      << " (share of the pixels / share of the squared error); `bias` = mean signed error (raster - truth) off the edges "
         "(positive: the raster too bright, too little occlusion).\n\n"
         "| preset | component | raster (debug mode) | truth | spp | RMSE | truth noise | box 1x | box ss2x | edges: pixels / error | bias "
         "|\n|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& c : components)
        f << "| " << c.preset << " | " << c.what << " | "
          << (c.what == std::string("ambient occlusion") ? "GTAO (`ao`)"
              : c.what == std::string("image light")     ? "split-sum prefiltered cube + SH irradiance (`image-light`)"
                                                         : "shadow maps + PCF + contact shadows (`shadow-visibility`)")
          << " | "
          << (c.what == std::string("ambient occlusion") ? "cosine-weighted visibility within the preset's AO radius"
              : c.what == std::string("image light")     ? "the environment through the BRDF once, no visibility (`ibl-one-bounce`)"
                                                         : "a shadow ray to the light")
          << " | " << c.spp << " | " << fmt(c.rmse, "%.5f") << " | " << fmt(c.noise, "%.5f") << " | " << fmt(c.rmse_box, "%.5f") << " | "
          << fmt(c.rmse_ss, "%.5f") << " | " << fmt(100.0 * c.edge_fraction, "%.1f") << "% / " << fmt(100.0 * c.edge_share, "%.1f")
          << "% | " << fmt(c.bias_interior, "%+.4f") << " |\n";
}

// --components-only: the components with their attribution, and each preset's whole image (1x,
// and the reference preset at 2x2) against the whole-image truth of --truth-spp per half.
int components_only(Sweep& sweep, const Options& o, const std::string& backend, float exposure) {
    struct Row {
        std::string name;
        double rmse = 0, ms = 0;
    };
    std::vector<Row> rows;
    const uint32_t spp = std::min(o.truth_max_spp, 4096u);
    // --components: those components alone, without the whole image (its truth is the dearest).
    const bool whole = o.components.empty();
    Result noise;
    if (whole) {
        double gpu = 0;
        renderer::RenderSettings rs;
        renderer::apply_quality(rs, renderer::Quality::Reference);
        const auto a = cached_trace(sweep, o, renderer::ReferenceView::Full, rs, 0, spp, gpu);
        const auto b = cached_trace(sweep, o, renderer::ReferenceView::Full, rs, 1, spp, gpu);
        sweep.release_trace();
        std::vector<float> truth(a.size());
        for (size_t i = 0; i < a.size(); ++i) truth[i] = 0.5f * (a[i] + b[i]);
        compare(a, b, exposure, noise);
        for (const auto& name : o.presets) {
            Config c;
            renderer::Quality q;
            if (!renderer::parse_quality(name, q)) throw std::runtime_error("--component-presets: unknown preset '" + name + "'");
            renderer::apply_quality(c.rs, q);
            for (uint32_t scale : {1u, 2u}) {
                if (scale == 2 && q != renderer::Quality::Reference) continue;
                Result r;
                const auto img = sweep.run(c, scale, r);
                compare(truth, img, exposure, r);
                rows.push_back({name + (scale == 2 ? " ss2x" : ""), r.rmse, r.total_ms});
                std::printf("preset %-14s total %8.3f ms | display rmse vs truth %.5f\n", rows.back().name.c_str(), r.total_ms, r.rmse);
            }
        }
    }
    const auto components = measure_components(sweep, o);
    // As the full sweep's outputs: the prefix's folder is made, and a table that could not be
    // written is an error (it used to print "wrote" for a folder that did not exist).
    const std::filesystem::path prefix(o.out);
    if (prefix.has_parent_path()) std::filesystem::create_directories(prefix.parent_path());
    const std::string path = o.out + "-components.md";
    std::ofstream f(path);
    f << "# hm_sweep --components-only: the presets against the truth, by component\n\n";
    f << "Device: " << sweep.device_name() << " (`--backend " << backend << "`), scene `" << o.scene << "`, " << o.w << "x" << o.h
      << ", median of " << o.frames << " frames after 1 warm-up.";
    if (whole) {
        f << " Whole-image truth: 2 x " << spp << " samples per pixel, display noise (halves' RMSE / 2) " << fmt(noise.rmse / 2.0, "%.5f")
          << ".\n\n| preset | total ms | display RMSE vs truth |\n|---|---:|---:|\n";
        for (const auto& r : rows) f << "| " << r.name << " | " << fmt(r.ms, "%.2f") << " | " << fmt(r.rmse, "%.5f") << " |\n";
    } else {
        f << " Components named by `--components` only (no whole image).\n";
    }
    write_components_table(f, components);
    return finish_output(f, path);
}

// --attribute (issue 35): where the whole image's error against the truth comes from. Light is
// linear in its sources, so the truth splits into the sun's and the environment's light, each
// direct (the path's first vertex: next-event estimation with visibility, ReferenceSettings::
// max_bounces 0) and indirect (every longer path: interreflection); the raster likewise into its
// sun term (shadow maps x BRDF) and its image light (split-sum + SH irradiance x AO / specular
// occlusion). Each row replaces one raster term by its truth ("oracle") and measures the display
// RMSE that is left against the whole truth; the regions split the squared error by what the
// pixel shows (the raster's base colour and screen half).
struct Image {
    std::vector<float> v;
    Image operator+(const Image& b) const {
        Image r = *this;
        for (size_t i = 0; i < v.size(); ++i) r.v[i] += b.v[i];
        return r;
    }
    Image operator-(const Image& b) const {
        Image r = *this;
        for (size_t i = 0; i < v.size(); ++i) r.v[i] -= b.v[i];
        return r;
    }
};
enum Region { kSky, kGround, kSpheres, kTorus, kGrille, kRegions };
constexpr const char* kRegionNames[kRegions] = {"sky", "ground", "spheres", "torus", "grille"};

int attribute(Sweep& sweep, const Options& o, const std::string& backend, float exposure) {
    const uint32_t spp = std::min(o.truth_max_spp, 4096u), spp_part = o.component_spp;
    renderer::RenderSettings ref_rs;
    renderer::apply_quality(ref_rs, renderer::Quality::Reference);
    double gpu = 0;
    // Two halves of every truth; their mean, and the display noise of the mean.
    auto truth = [&](uint32_t n, const Lighting& l, double& noise) {
        const auto a = cached_trace(sweep, o, renderer::ReferenceView::Full, ref_rs, 0, n, gpu, renderer::PixelFilter::Box, l);
        const auto b = cached_trace(sweep, o, renderer::ReferenceView::Full, ref_rs, 1, n, gpu, renderer::PixelFilter::Box, l);
        Result d;
        compare(a, b, exposure, d);
        noise = d.rmse / 2.0;
        Image m{a};
        for (size_t i = 0; i < a.size(); ++i) m.v[i] = 0.5f * (a[i] + b[i]);
        return m;
    };
    double n_full = 0, n_direct = 0, n_sun = 0, n_sun_direct = 0;
    const Image T = truth(spp, {}, n_full);
    const Image Td = truth(spp_part, {.bounces = 0}, n_direct);
    const Image Ts = truth(spp_part, {.env = false}, n_sun);
    const Image Tsd = truth(spp_part, {.env = false, .bounces = 0}, n_sun_direct);
    sweep.release_trace();
    const Image Te = T - Ts, Ted = Td - Tsd;  // the environment's light, all of it and direct
    const Image indirect = T - Td;            // interreflection: every path longer than one vertex

    const size_t npx = size_t(o.w) * o.h;
    std::ostringstream md;
    md << "# hm_sweep --attribute: the whole image's error by light path and raster term\n\n"
       << "Device: " << sweep.device_name() << " (`--backend " << backend << "`), scene `" << o.scene << "`, " << o.w << "x" << o.h
       << ". Truths (box-filtered, 2 halves each; display noise of the mean): whole image 2 x " << spp << " spp (" << fmt(n_full, "%.5f")
       << "), direct light only (`max_bounces` 0) 2 x " << spp_part << " (" << fmt(n_direct, "%.5f") << "), the sun alone 2 x " << spp_part
       << " (" << fmt(n_sun, "%.5f") << "), the sun alone direct 2 x " << spp_part << " (" << fmt(n_sun_direct, "%.5f") << ").\n\n";
    // Mean radiance (green, over the pixels that show geometry) of each part of the truth.
    for (const auto& name : o.presets) {
        renderer::Quality q;
        if (!renderer::parse_quality(name, q)) throw std::runtime_error("--component-presets: unknown preset '" + name + "'");
        Config c;
        renderer::apply_quality(c.rs, q);
        Result r;
        const Image R{sweep.run(c, 1, r)};
        const Image Rss{sweep.run(c, 2, r)};
        Config no_ao = c;
        no_ao.rs.ao.enabled = false;
        const Image Rnoao{sweep.run(no_ao, 1, r)};
        Config no_mb = c;
        no_mb.rs.ao.multi_bounce = false;
        const Image Rnomb{sweep.run(no_mb, 1, r)};
        sweep.set_lighting({.env = false});
        const Image Rs{sweep.run(c, 1, r)};
        const Image Rs_noao{sweep.run(no_ao, 1, r)};
        sweep.set_lighting({});
        const Image Re = R - Rs;
        // Regions from the base colour view (the sky marked by a negative background).
        Config base = c;
        base.rs.debug_mode = renderer::DebugMode::BaseColor;
        base.rs.background = glm::vec4(-1.0f, -1.0f, -1.0f, 1.0f);
        const Image B{sweep.run(base, 1, r)};
        std::vector<int> region(npx);
        for (size_t i = 0; i < npx; ++i) {
            const float* b = &B.v[i * 3];
            const bool grey = std::abs(b[0] - 0.5f) < 0.02f && std::abs(b[1] - 0.5f) < 0.02f && std::abs(b[2] - 0.5f) < 0.02f;
            const bool red = std::abs(b[0] - 0.9f) < 0.02f && std::abs(b[1] - 0.35f) < 0.02f && std::abs(b[2] - 0.25f) < 0.02f;
            region[i] = b[0] < -0.5f ? kSky : grey ? kGround : red ? kSpheres : (i % o.w) < o.w / 2 ? kTorus : kGrille;
        }
        struct Row {
            std::string what;
            double rmse = 0, bias = 0;
            double share[kRegions] = {}, region_bias[kRegions] = {};
        };
        auto measure = [&](const std::string& what, const Image& img) {
            Row row;
            row.what = what;
            double se = 0, se_r[kRegions] = {}, sum_r[kRegions] = {}, sum = 0;
            size_t n_r[kRegions] = {};
            for (size_t i = 0; i < npx; ++i) {
                double e2 = 0, es = 0;
                for (int ch = 0; ch < 3; ++ch) {
                    const double d = double(display(img.v[i * 3 + ch], exposure)) - display(T.v[i * 3 + ch], exposure);
                    e2 += d * d;
                    es += d / 3.0;
                }
                se += e2;
                se_r[region[i]] += e2;
                sum_r[region[i]] += es;
                sum += es;
                ++n_r[region[i]];
            }
            row.rmse = std::sqrt(se / double(npx * 3));
            row.bias = sum / double(npx);
            for (int k = 0; k < kRegions; ++k) {
                row.share[k] = se > 0 ? se_r[k] / se : 0.0;
                row.region_bias[k] = n_r[k] ? sum_r[k] / double(n_r[k]) : 0.0;
            }
            std::printf("attribute %-9s %-62s display rmse %.5f bias %+.5f\n", name.c_str(), what.c_str(), row.rmse, row.bias);
            std::fflush(stdout);
            return row;
        };
        std::vector<Row> rows;
        rows.push_back(measure("the raster", R));
        rows.push_back(measure("the raster at 2x2 supersampling (aliasing removed)", Rss));
        rows.push_back(measure("+ the truth's interreflection (T - T_direct)", R + indirect));
        rows.push_back(measure("sun: the raster's term replaced by the truth's direct sun", R - Rs + Tsd));
        rows.push_back(measure("image light: the raster's term replaced by the truth's direct environment", R - Re + Ted));
        rows.push_back(measure("image light replaced by the truth's environment with its interreflection", R - Re + Te));
        rows.push_back(measure("sun and image light replaced (T_direct: interreflection alone missing)", Td));
        rows.push_back(measure("interreflection and the sun replaced (image light alone the raster's)", Re + Ts));
        rows.push_back(measure("interreflection and image light replaced (the sun alone the raster's)", Rs + Te + (Ts - Tsd)));
        rows.push_back(measure("the raster without AO", Rnoao));
        rows.push_back(measure("the raster without AO + the truth's interreflection", Rnoao + indirect));
        rows.push_back(measure("the raster + the truth's interreflection, AO without multi-bounce", Rnomb + indirect));
        rows.push_back(measure("the raster without multi-bounce", Rnomb));
        rows.push_back(
            measure("the raster with its sun term rendered without AO (equal to the raster: AO leaves the sun alone)", R - Rs + Rs_noao));
        // Mean radiance (green) of each part, by region.
        constexpr int kParts = 9;
        double part[kParts][kRegions] = {};
        size_t n_r[kRegions] = {};
        const Image sun_indirect = Ts - Tsd, env_indirect = indirect - sun_indirect;
        const Image* parts[kParts] = {&T, &Tsd, &Ted, &indirect, &sun_indirect, &env_indirect, &R, &Rs, &Re};
        for (size_t i = 0; i < npx; ++i) {
            ++n_r[region[i]];
            for (int p = 0; p < kParts; ++p) part[p][region[i]] += parts[p]->v[i * 3 + 1];
        }
        md << "## Preset `" << name
           << "`\n\n| what the raster is given | display RMSE | mean signed | share of squared error: sky / ground / "
              "spheres / torus / grille | mean signed per region |\n|---|---:|---:|---|---|\n";
        for (const auto& row : rows) {
            md << "| " << row.what << " | " << fmt(row.rmse, "%.5f") << " | " << fmt(row.bias, "%+.4f") << " | ";
            for (int k = 0; k < kRegions; ++k) md << (k ? " / " : "") << fmt(100.0 * row.share[k], "%.0f") << "%";
            md << " | ";
            for (int k = 0; k < kRegions; ++k) md << (k ? " / " : "") << fmt(row.region_bias[k], "%+.3f");
            md << " |\n";
        }
        md << "\nMean radiance (linear, green) per region (pixels: ";
        for (int k = 0; k < kRegions; ++k) md << (k ? ", " : "") << kRegionNames[k] << " " << n_r[k];
        md << "):\n\n| part | sky | ground | spheres | torus | grille |\n|---|---:|---:|---:|---:|---:|\n";
        const char* part_names[kParts] = {"truth",
                                          "truth: the sun, direct",
                                          "truth: the environment, direct",
                                          "truth: interreflection",
                                          "truth: interreflection of the sun's light",
                                          "truth: interreflection of the environment's light",
                                          "the raster",
                                          "the raster: the sun",
                                          "the raster: the image light (x AO, multi-bounce, specular occlusion)"};
        for (int p = 0; p < kParts; ++p) {
            md << "| " << part_names[p];
            for (int k = 0; k < kRegions; ++k) md << " | " << fmt(n_r[k] ? part[p][k] / double(n_r[k]) : 0.0, "%.4f");
            md << " |\n";
        }
        md << "\n";
        if (!o.maps.empty()) {
            // The whole image's signed display error (red: the raster brighter), before and after the oracle interreflection.
            write_maps(o, name + "-whole-raster", true, T.v, R.v);
            write_maps(o, name + "-whole-with-interreflection", true, T.v, (R + indirect).v);
            write_maps(o, name + "-whole-direct-truth", true, T.v, Td.v);
        }
    }
    const std::filesystem::path prefix(o.out);
    if (prefix.has_parent_path()) std::filesystem::create_directories(prefix.parent_path());
    const std::string path = o.out + "-attribution.md";
    std::ofstream f(path);
    f << md.str();
    return finish_output(f, path);
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    frontend::CommandLine cl("hm_sweep",
                             "Accuracy against time, per quality knob (issue 6): the demo scene per configuration against\n"
                             "its path-traced truth; see bench/README.md.");
    add_options(cl, o);
    if (const auto status = cl.parse_for_main(argc, argv, o.help)) return *status;
    const std::string backend = rhi::to_string(o.device.backend);
    const auto t_start = std::chrono::steady_clock::now();
    Sweep sweep(o);
    std::printf("device: %s (%s)\n", sweep.device_name().c_str(), backend.c_str());
    const float exposure = 1.0f;
    if (o.attribute) return attribute(sweep, o, backend, exposure);
    if (o.components_only) return components_only(sweep, o, backend, exposure);

    // The raster configurations first: the truth's noise target is their smallest step.
    Result ref;
    ref.cfg = reference_config();
    const auto ref_img = sweep.run(ref.cfg, 2, ref);
    Result ref1;
    ref1.cfg = reference_config();
    ref1.cfg.value = "1x";
    const auto ref1_img = sweep.run(ref1.cfg, 1, ref1);
    std::vector<Result> results;
    std::vector<std::vector<float>> images;
    std::vector<std::string> skipped;
    for (const auto& c : configs(o.scene == "demo-lights")) {
        if (!o.knobs.empty() && std::find(o.knobs.begin(), o.knobs.end(), c.knob) == o.knobs.end()) continue;
        if (!(c.rs.msaa & sweep.sample_counts())) {
            skipped.push_back(c.knob + " " + c.value + " (the device has " + rhi::sample_counts_string(sweep.sample_counts()) + ")");
            std::printf("%-18s %-9s skipped: not supported by the device\n", c.knob.c_str(), c.value.c_str());
            continue;
        }
        Result r;
        r.cfg = c;
        images.push_back(sweep.run(c, 1, r));
        results.push_back(r);
        std::printf("%-18s %-9s total %8.3f ms%s\n", c.knob.c_str(), c.value.c_str(), r.total_ms,
                    (std::string(r.bake_ms > 0 ? " | bake " + fmt(r.bake_ms, "%.0f") + " ms" : "") +
                     (r.probe_bake_ms > 0 ? " | probe bake " + fmt(r.probe_bake_ms, "%.0f") + " ms (" + r.probe_grid + ")" : ""))
                        .c_str());
        std::fflush(stdout);
    }
    double min_step = 1e30;
    std::string min_step_at;
    for (size_t i = 1; i < results.size(); ++i) {
        if (results[i].cfg.knob != results[i - 1].cfg.knob || results[i].cfg.knob == "preset") continue;
        Result d;
        compare(images[i - 1], images[i], exposure, d);
        if (d.rmse > 0 && d.rmse < min_step)
            min_step = d.rmse, min_step_at = results[i].cfg.knob + " " + results[i - 1].cfg.value + "->" + results[i].cfg.value;
    }
    std::printf("smallest knob step: display RMSE %.6f (%s)\n", min_step, min_step_at.c_str());

    // The truth: two independent halves, doubling until their mean's noise is below that step.
    Truth truth;
    {
        renderer::RenderSettings rs;
        renderer::apply_quality(rs, renderer::Quality::Reference);
        const auto t0 = std::chrono::steady_clock::now();
        uint32_t spp = 16;
        std::vector<float> a, b;
        for (;;) {
            a = sweep.trace(renderer::ReferenceView::Full, rs, 0, spp, truth.gpu_ms);
            b = sweep.trace(renderer::ReferenceView::Full, rs, 1, spp, truth.gpu_ms);
            Result d;
            compare(a, b, exposure, d);
            truth.noise = d.rmse / 2.0;
            truth.spp = 2 * spp;
            truth.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            std::printf("truth: %u samples per pixel, display standard error %.6f (target %.6f), %.0f s\n", truth.spp, truth.noise,
                        min_step, truth.seconds);
            std::fflush(stdout);
            if (truth.noise < min_step) {
                truth.stop = "standard error below the smallest knob step";
                break;
            }
            if (spp * 2 > o.truth_max_spp) {
                truth.stop = "--truth-spp reached";
                break;
            }
            if (truth.seconds * 3.0 > o.truth_seconds) {
                truth.stop = "--truth-seconds would be exceeded";
                break;
            }
            spp *= 2;
        }
        // Noise falls as 1/sqrt(samples): what reaching the target would take.
        truth.spp_needed = truth.noise > min_step ? double(truth.spp) * (truth.noise / min_step) * (truth.noise / min_step) : truth.spp;
        truth.image.resize(a.size());
        for (size_t i = 0; i < a.size(); ++i) truth.image[i] = 0.5f * (a[i] + b[i]);
        truth.info = sweep.trace_info();
    }
    compare(truth.image, ref_img, exposure, ref);
    compare(truth.image, ref1_img, exposure, ref1);
    Result floor;
    compare(ref_img, ref1_img, exposure, floor);
    std::printf("%-18s %-9s total %8.3f ms | rmse(display) vs truth %.5f (2x2 supersampled, %ux%u)\n", "reference", "ss2x", ref.total_ms,
                ref.rmse, o.w * 2, o.h * 2);
    std::printf("%-18s %-9s total %8.3f ms | rmse(display) vs truth %.5f; vs ss2x %.5f: the aliasing floor\n", "reference", "1x",
                ref1.total_ms, ref1.rmse, floor.rmse);
    for (size_t i = 0; i < results.size(); ++i) {
        Result& r = results[i];
        compare(truth.image, images[i], exposure, r);
        Result k;
        compare(ref1_img, images[i], exposure, k);
        r.rmse_knob = k.rmse;
        r.frac_knob = k.frac;
        std::printf(
            "%-18s %-9s total %8.3f ms | rmse(display) %.5f psnr %6.2f dB | max %.4f | visible %.4f | vs reference preset 1x: %.5f\n",
            r.cfg.knob.c_str(), r.cfg.value.c_str(), r.total_ms, r.rmse, r.psnr, r.max_err, r.frac, r.rmse_knob);
    }

    const std::vector<Component> components = measure_components(sweep, o);

    // Pareto front over (total GPU ms, RMSE against the 1x reference preset), both minimised.
    for (auto& a : results) {
        a.pareto = true;
        for (const auto& b : results)
            if (&a != &b && b.total_ms <= a.total_ms && b.rmse <= a.rmse && (b.total_ms < a.total_ms || b.rmse < a.rmse)) {
                a.pareto = false;
                break;
            }
    }

    const auto& passes = sweep.pass_order;
    std::filesystem::path prefix(o.out);
    if (prefix.has_parent_path()) std::filesystem::create_directories(prefix.parent_path());
    // Each output is checked as it is closed; if one could not be written, none is left behind.
    bool written = true;
    {
        std::ofstream f(o.out + ".csv");
        f << "knob,value,backend,width,height,frames";
        for (const auto& p : passes) f << "," << p << "_ms";
        f << ",total_ms,bake_ms,first_frame_ms,rmse_display,psnr_db,rmse_hdr,psnr_hdr_db,max_abs_err,frac_visible,rmse_display_1x,frac_"
             "visible_1x,pareto,device\n";
        auto row = [&](const Result& r) {
            f << r.cfg.knob << "," << r.cfg.value << "," << backend << "," << (r.cfg.value == "ss2x" ? 2 * o.w : o.w) << ","
              << (r.cfg.value == "ss2x" ? 2 * o.h : o.h) << "," << o.frames;
            for (const auto& p : passes) f << "," << (r.pass_ms.count(p) ? fmt(r.pass_ms.at(p), "%.4f") : "");
            f << "," << fmt(r.total_ms, "%.4f") << "," << fmt(r.bake_ms, "%.1f") << "," << fmt(r.first_frame_ms, "%.1f") << ","
              << fmt(r.rmse, "%.6g") << "," << fmt(r.psnr, "%.3f") << "," << fmt(r.rmse_hdr, "%.6g") << "," << fmt(r.psnr_hdr, "%.3f")
              << "," << fmt(r.max_err, "%.6g") << "," << fmt(r.frac, "%.6f") << "," << fmt(r.rmse_knob, "%.6g") << ","
              << fmt(r.frac_knob, "%.6f") << "," << (r.pareto ? 1 : 0) << ",\"" << sweep.device_name() << "\"\n";
        };
        row(ref);
        row(ref1);
        for (const auto& r : results) row(r);
        // The truth's own noise and the aliasing floor, in the same columns (rmse_display).
        f << "truth_noise,path " << truth.spp << "spp," << backend << "," << o.w << "," << o.h << ",0";
        for (size_t i = 0; i < passes.size(); ++i) f << ",";
        f << "," << fmt(truth.gpu_ms, "%.1f") << ",,," << fmt(truth.noise, "%.6g") << ",,,,,,,,,0,\"" << sweep.device_name() << "\"\n";
        f << "aliasing_floor,reference 1x vs ss2x," << backend << "," << o.w << "," << o.h << ",0";
        for (size_t i = 0; i < passes.size(); ++i) f << ",";
        f << ",,,," << fmt(floor.rmse, "%.6g") << ",,,,,,,,,0,\"" << sweep.device_name() << "\"\n";
        written = close_output(f, o.out + ".csv") && written;
    }
    {
        std::ofstream f(o.out + ".md");
        f << "# hm_sweep: accuracy against time\n\n";
        f << "Device: " << sweep.device_name() << " (`--backend " << backend << "`), " << o.w << "x" << o.h << ", median of " << o.frames
          << " frames after 1 warm-up.\n\n";
        f << "**Truth**: the path-traced reference (`hm_render --reference path`) of the same camera, " << truth.spp
          << " samples per pixel (two independent halves of " << truth.spp / 2 << "), " << fmt(truth.seconds, "%.0f") << " s of tracing ("
          << fmt(truth.gpu_ms / 1000.0, "%.1f") << " s GPU time; BVH of " << truth.info.triangles << " triangles built in "
          << fmt(truth.info.bvh_build_ms, "%.1f") << " ms). Its own noise, measured as the display RMSE between the halves over 2: **"
          << fmt(truth.noise, "%.5f") << "** (stopped: " << truth.stop << "; the smallest step between adjacent values of a knob is "
          << fmt(min_step, "%.6f") << ", " << min_step_at << "; at 1/sqrt(samples) that needs about " << fmt(truth.spp_needed, "%.3g")
          << " samples per pixel). Differences below the noise row cannot be ranked.\n\n";
        f << "**Aliasing floor**: the reference preset at 1x against itself at 2x2 supersampling: display RMSE **"
          << fmt(floor.rmse, "%.5f")
          << "**. The raster samples each pixel at its centre; the path tracer box-filters the pixel, so this much of every 1x "
             "raster's error is aliasing, which only the anti-aliasing knobs (`msaa`, `fxaa`) address. The reference preset at 1x is "
          << fmt(ref1.rmse, "%.5f") << " from the truth, at 2x2 supersampling " << fmt(ref.rmse, "%.5f") << ".\n\n";
        f << "**Anti-aliasing**: `msaa N` renders N samples per pixel (the HDR buffer is the resolve); `fxaa off/on` is measured on the "
             "tonemapped 8-bit output mapped back through the display curve (FXAA runs after tonemapping), so the pair differs by FXAA "
             "alone and both carry the 8-bit rounding the other rows do not.";
        if (!skipped.empty()) {
            f << " Skipped (the renderer refuses a count the device lacks):";
            for (const auto& k : skipped) f << " " << k << ";";
        }
        f << "\n\n";
        f << "Errors against the truth: `RMSE` and `PSNR` on the display image (exposure 1, ACES "
             "Narkowicz clamped to [0, 1], sRGB encoded, peak 1); `RMSE HDR`, `max HDR` = in linear HDR radiance (dominated by specular "
             "fireflies); `visible` = fraction of pixels with a display-channel difference > 1/255. "
             "`RMSE vs ref` = display RMSE against the reference preset at 1x (the renderer's own best: the sweep's truth before the path "
             "tracer). "
             "The Pareto front `P`, the presets table and the plot use `RMSE` against the truth. "
             "`bake` = environment prefilter bake (CPU wall clock of set_scene), paid once per scene, not per frame.\n\n";
        f << "| knob | value |";
        for (const auto& p : passes) f << " " << p << " |";
        f << " total ms | bake ms | RMSE | PSNR dB | RMSE HDR | max HDR | visible | RMSE vs ref | P |\n|---|---|";
        for (size_t i = 0; i < passes.size(); ++i) f << "---:|";
        f << "---:|---:|---:|---:|---:|---:|---:|---:|---:|:-:|\n";
        for (const auto& r : results) {
            f << "| " << r.cfg.knob << " | " << r.cfg.value << " |";
            for (const auto& p : passes) f << " " << (r.pass_ms.count(p) ? fmt(r.pass_ms.at(p), "%.2f") : "-") << " |";
            f << " " << fmt(r.total_ms, "%.2f") << " | " << (r.bake_ms > 0 ? fmt(r.bake_ms, "%.0f") : "") << " | " << fmt(r.rmse, "%.5f")
              << " | " << fmt(r.psnr, "%.2f") << " | " << fmt(r.rmse_hdr, "%.2f") << " | " << fmt(r.max_err, "%.3f") << " | "
              << fmt(100.0 * r.frac, "%.2f") << "% | " << fmt(r.rmse_knob, "%.5f") << " | " << (r.pareto ? "P" : "") << " |\n";
        }
        f << "| truth noise | path " << truth.spp << " spp | ";
        for (size_t i = 0; i < passes.size(); ++i) f << " |";
        f << " " << fmt(truth.gpu_ms, "%.0f") << " (all samples) | | " << fmt(truth.noise, "%.5f") << " | | | | | | |\n";
        f << "| aliasing floor | reference 1x vs ss2x | ";
        for (size_t i = 0; i < passes.size(); ++i) f << " |";
        f << " | | " << fmt(floor.rmse, "%.5f") << " | | | | | | |\n";
        write_components_table(f, components);
        // Where each preset sits against the front: the front's best error at no more time, and
        // the front's fastest time at no more error.
        f << "\n## Presets against the Pareto front\n\n| preset | total ms | RMSE | front's best RMSE at <= its time | "
             "front's least ms at <= its RMSE | reading |\n|---|---:|---:|---:|---:|---|\n";
        for (const auto& r : results) {
            if (r.cfg.knob != "preset") continue;
            double best_rmse = r.rmse, least_ms = r.total_ms;
            for (const auto& b : results) {
                if (!b.pareto) continue;
                if (b.total_ms <= r.total_ms) best_rmse = std::min(best_rmse, b.rmse);
                if (b.rmse <= r.rmse) least_ms = std::min(least_ms, b.total_ms);
            }
            std::string reading = r.pareto ? "on the front"
                                           : "RMSE +" + fmt(100.0 * (r.rmse - best_rmse) / std::max(best_rmse, 1e-12), "%.1f") +
                                                 "% over the front, or " + fmt(r.total_ms - least_ms, "%.2f") + " ms slower than it";
            if (!r.pareto && r.rmse - best_rmse < truth.noise) reading += " (within the truth's noise)";
            f << "| " << r.cfg.value << " | " << fmt(r.total_ms, "%.2f") << " | " << fmt(r.rmse, "%.5f") << " | " << fmt(best_rmse, "%.5f")
              << " | " << fmt(least_ms, "%.2f") << " | " << reading << " |\n";
            std::printf("preset %-9s %s\n", r.cfg.value.c_str(), reading.c_str());
        }
        written = close_output(f, o.out + ".md") && written;
    }
    {
        // Plot data: one block per knob (gnuplot index), then the Pareto front, then the presets.
        std::vector<std::string> knobs;
        for (const auto& r : results)
            if (r.cfg.knob != "preset" && std::find(knobs.begin(), knobs.end(), r.cfg.knob) == knobs.end()) knobs.push_back(r.cfg.knob);
        std::ofstream d(o.out + ".dat");
        for (const auto& k : knobs) {
            d << "# " << k << "\n";
            for (const auto& r : results)
                if (r.cfg.knob == k) d << fmt(r.total_ms, "%.4f") << " " << fmt(r.rmse, "%.6g") << " " << r.cfg.value << "\n";
            d << "\n\n";
        }
        std::vector<const Result*> front;
        for (const auto& r : results)
            if (r.pareto) front.push_back(&r);
        std::sort(front.begin(), front.end(), [](auto* a, auto* b) { return a->total_ms < b->total_ms; });
        d << "# pareto\n";
        for (auto* r : front)
            d << fmt(r->total_ms, "%.4f") << " " << fmt(r->rmse, "%.6g") << " " << r->cfg.knob << "=" << r->cfg.value << "\n";
        d << "\n\n# presets\n";
        for (const auto& r : results)
            if (r.cfg.knob == "preset") d << fmt(r.total_ms, "%.4f") << " " << fmt(r.rmse, "%.6g") << " " << r.cfg.value << "\n";
        written = close_output(d, o.out + ".dat") && written;
        const std::string dat = std::filesystem::path(o.out + ".dat").filename().string();
        const std::string png = std::filesystem::path(o.out + ".png").filename().string();
        std::ofstream g(o.out + ".gp");
        g << "# gnuplot script written by hm_sweep; run from its directory: gnuplot " << prefix.filename().string() << ".gp\n";
        g << "set terminal pngcairo size 1100,700 noenhanced\nset output '" << png << "'\n";
        g << "set title \"hm_sweep: error vs GPU time per frame, demo scene " << o.w << "x" << o.h << ", " << backend << "\\n"
          << sweep.device_name() << "\"\n";
        g << "set xlabel 'total GPU time per frame (ms, median)'\nset ylabel 'display RMSE (ACES+sRGB, 0..1) vs the path-traced truth'\n";
        g << "set arrow from graph 0, first " << fmt(truth.noise, "%.6g") << " to graph 1, first " << fmt(truth.noise, "%.6g")
          << " nohead dt 3 lc rgb 'gray'\n";
        g << "set label 'truth noise' at graph 0.01, first " << fmt(truth.noise, "%.6g") << " offset 0,0.6 tc rgb 'gray'\n";
        g << "set arrow from graph 0, first " << fmt(ref1.rmse, "%.6g") << " to graph 1, first " << fmt(ref1.rmse, "%.6g")
          << " nohead dt 3 lc rgb 'blue'\n";
        g << "set label 'reference preset 1x' at graph 0.01, first " << fmt(ref1.rmse, "%.6g") << " offset 0,0.6 tc rgb 'blue'\n";
        g << "set grid\nset key outside right top\n";
        g << "plot ";
        for (size_t i = 0; i < knobs.size(); ++i)
            g << "'" << dat << "' index " << i << " using 1:2 with linespoints pt 7 ps 1.2 title '" << knobs[i] << "', ";
        g << "'" << dat << "' index " << knobs.size() << " using 1:2 with steps lw 2 lc rgb 'black' dt 2 title 'Pareto front', ";
        g << "'" << dat << "' index " << knobs.size() << " using 1:2 with points pt 6 ps 2.2 lc rgb 'black' notitle, ";
        g << "'" << dat << "' index " << knobs.size() + 1 << " using 1:2 with points pt 5 ps 1.8 lc rgb 'red' title 'presets', ";
        g << "'" << dat << "' index " << knobs.size() + 1 << " using 1:2:3 with labels offset 0,1.2 tc rgb 'red' notitle\n";
        written = close_output(g, o.out + ".gp") && written;
    }
    if (!written) {
        std::error_code ec;
        for (const char* ext : {".csv", ".md", ".dat", ".gp"})
            if (std::filesystem::is_regular_file(o.out + ext, ec)) std::filesystem::remove(o.out + ext, ec);
        std::fprintf(stderr, "hm_sweep: the sweep's outputs (%s.csv/.md/.dat/.gp) were removed\n", o.out.c_str());
        return 1;
    }
    std::printf("wrote %s.csv, %s.md, %s.gp, %s.dat\n", o.out.c_str(), o.out.c_str(), o.out.c_str(), o.out.c_str());
    if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
        const std::string dir = prefix.has_parent_path() ? prefix.parent_path().string() : ".";
        const std::string cmd = "cd '" + dir + "' && gnuplot '" + prefix.filename().string() + ".gp'";
        if (std::system(cmd.c_str()) == 0)
            std::printf("wrote %s.png\n", o.out.c_str());
        else
            std::fprintf(stderr, "gnuplot failed; the plot was not written\n");
    } else {
        std::printf("gnuplot not found: skipping the plot (%s.gp is the script)\n", o.out.c_str());
    }
    std::printf("sweep took %.0f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
    return 0;
}
