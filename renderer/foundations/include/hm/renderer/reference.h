// The path-traced reference: settings, and what it reports about itself. The tracer is a
// compute pass on every backend (renderer/passes/path_trace_pass.*, shaders/path_trace.comp);
// Renderer::render_reference drives it.
#pragma once

#include <cstdint>
#include <string>

namespace hm::renderer {

// What the reference integrates. Full is the image; the others are the truth of one raster
// approximation each, so that approximation can be measured on its own.
enum class ReferenceView : uint32_t {
    Full = 0,              // every light, environment, emission; multiple bounces
    ShadowVisibility = 1,  // visibility of the shadow-casting light at the primary hit (0..1)
    AmbientOcclusion = 2,  // cosine-weighted visibility within ReferenceSettings::ao_radius
    IblOneBounce = 3,      // environment light reflected once, no visibility (what split-sum + SH approximate)
};
const char* to_string(ReferenceView v);
bool parse_reference_view(const std::string& name, ReferenceView& out);

// Where a camera ray crosses its pixel. Box: a uniform point (the pixel box-filtered: what a
// display pixel shows, the truth of the whole image). Centre: the pixel's centre, where the
// raster samples, so a component's truth measures the approximation and not the raster's
// aliasing (issue 35: at the demo's 320x180, 81 % of the shadow visibility's and 74 % of the
// image light's squared error against a box-filtered truth lay on edges). Each sample still
// draws the same random numbers, so the paths after the camera hit keep their sequence.
enum class PixelFilter : uint32_t { Box = 0, Centre = 1 };

struct ReferenceSettings {
    ReferenceView view = ReferenceView::Full;
    uint32_t samples = 1;      // samples per pixel this call adds to the accumulation
    uint32_t max_bounces = 8;  // path vertices after the camera hit (Russian roulette from bounce 3)
    float ao_radius = 0.75f;   // AmbientOcclusion only: world units (the raster AO radius to compare with)
    uint32_t seed = 0;         // the sample sequence; equal seeds give equal images
    PixelFilter pixel = PixelFilter::Box;
    // At most this many samples per pixel in one dispatch. Lower on Mesa's drivers by itself:
    // their loop limiter (65535 iterations per invocation) makes the tracer retry a cut
    // dispatch with half as many, and remember that for the scene. Results do not depend on it.
    uint32_t dispatch_samples = 16;
    // The probe atlas (irradiance probes, RenderSettings::probes): dims.x > 0 traces, instead of
    // the camera's rays, the light arriving at each probe of a grid from every direction. The
    // output is then kProbeTile * dims.x wide and kProbeTile * dims.y * dims.z high: one tile per
    // probe (x along the tile row, then y and z down the rows), each pixel a cell of equal solid
    // angle (shaders/path_trace.comp, probe_ray). Only ReferenceView::Full and PixelFilter::Box.
    struct ProbeAtlas {
        uint32_t dims[3] = {0, 0, 0};
        float origin[3] = {0, 0, 0};  // the first probe
        float step[3] = {0, 0, 0};    // the spacing
    } probes;
};
inline constexpr uint32_t kProbeTile = 16;  // shaders/path_trace.comp's PT_PROBE_TILE

// Renderer::reference_dispatch_limit() when the loop limiter never fired.
inline constexpr uint32_t kNoDispatchLimit = 0xFFFFFFFFu;

// The reference's estimate of its own noise from the per-pixel sample variance.
struct ReferenceNoise {
    uint32_t samples = 0;             // per pixel
    double mean_luminance = 0.0;      // over pixels, of the accumulated mean
    double mean_std_error = 0.0;      // mean over pixels of the luminance's standard error
    double relative_std_error = 0.0;  // mean_std_error / mean_luminance
    double p99_std_error = 0.0;       // 99th percentile over pixels
    uint64_t rejected = 0;            // non-finite samples dropped (counted as zero)
};

// What the reference built for the current scene (exists only while the reference is used).
struct ReferenceInfo {
    uint64_t triangles = 0;
    uint64_t bvh_nodes = 0;
    uint32_t bvh_depth = 0;
    double bvh_build_ms = 0.0;
    uint64_t gpu_bytes = 0;  // scene data for the tracer (BVH, triangles, texels, environment CDF)
    // Point and line primitives (per instance) left out: a path never hits what has no area;
    // the raster draws them. `note` says so in a line (empty when there are none).
    uint64_t skipped_points_lines = 0;
    std::string note;
};

}  // namespace hm::renderer
