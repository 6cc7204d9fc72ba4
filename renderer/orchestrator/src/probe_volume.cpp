// ProbeVolume (probe_volume.h): the irradiance probe grid's bake.
#include "probe_volume.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "hm/renderer/gpu_data.h"
#include "hm/renderer/ibl.h"

#include "frame_context.h"
#include "reference_renderer.h"
#include "scene_residency.h"

namespace hm::renderer {
namespace {

// A probe whose rays hit back faces first more often than this lies inside geometry: it sees
// the dark inside of a closed mesh, so the forward pass leaves it out.
constexpr double kMaxBackFaceShare = 0.1;
constexpr uint32_t kMaxResolution = 32;
constexpr uint32_t kProbeSeed = 0x9e3779b9u;

}  // namespace

std::array<glm::vec4, 9> project_probe_cells(const std::vector<glm::vec3>& cells) {
    constexpr uint32_t n = kProbeTile;
    std::array<glm::dvec3, 9> sh{};
    const double dw = 4.0 * M_PI / double(n * n);  // every cell has the same solid angle
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
            // The cell's centre direction, as path_trace.comp's probe_ray maps it.
            const double phi = 2.0 * M_PI * (x + 0.5) / n, z = 1.0 - 2.0 * (y + 0.5) / n;
            const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
            const glm::dvec3 d(r * std::cos(phi), z, r * std::sin(phi));
            const glm::dvec3 L(cells[size_t(y) * n + x]);
            const std::array<double, 9> Y = sh9_basis(d);
            for (int i = 0; i < 9; ++i) sh[i] += L * Y[i] * dw;
        }
    std::array<glm::vec4, 9> out{};
    for (int i = 0; i < 9; ++i) out[i] = glm::vec4(glm::vec3(sh[i] * kShIrradianceBand[i]), 0.0f);
    return out;
}

void ProbeVolume::release() {
    if (buffer_) frame_.device.wait_idle();
    buffer_.reset();
    key_ = {};
    info_.dims = {0, 0, 0};
    info_.gpu_bytes = 0;
}

const rhi::Buffer* ProbeVolume::prepare(const CameraView& camera, const RenderSettings& settings) {
    if (!settings.probes.enabled) {
        release();
        return nullptr;
    }
    // Only the image and its diffuse and specular views light with the probes; the other debug
    // views neither bake nor bind them (a grid baked already is kept).
    const DebugMode m = settings.debug_mode;
    if (m != DebugMode::None && m != DebugMode::DiffuseOnly && m != DebugMode::SpecularOnly) return nullptr;
    const ProbeSettings& ps = settings.probes;
    if (ps.resolution < 1 || ps.resolution > kMaxResolution)
        throw rhi::Error("RenderSettings::probes.resolution " + std::to_string(ps.resolution) + " is outside 1.." +
                         std::to_string(kMaxResolution));
    if (ps.samples < 1) throw rhi::Error("RenderSettings::probes.samples must be at least 1");
    ResidentScene& scene = scenes_.require("Renderer::render");
    // The scene by its upload, not its pose: the grid is static light, baked for the pose of
    // its first frame; an animation does not trace it again every frame.
    const Key key{
        .scene = scene.upload_serial,
        .environment = scenes_.environment_generation(),
        .env = glm::vec4(settings.env_rotation, settings.env_intensity, settings.multiscatter ? 1.0f : 0.0f, float(settings.ibl.lut_size)),
        .ambient = glm::vec4(settings.ambient, 0.0f),
        .probes = glm::uvec4(ps.resolution, ps.samples, ps.max_bounces, settings.ibl.lut_samples)};
    if (buffer_ && key == key_) return buffer_.get();
    const auto start = std::chrono::steady_clock::now();

    // The grid: cells of the bounds, the longest axis cut into `resolution`, the others into as
    // many of about the same size; a probe at each cell's centre.
    const scene::Scene& cpu = *scene.cpu;
    const glm::vec3 lo = cpu.bounds_min, extent = cpu.bounds_max - cpu.bounds_min;
    if (!std::isfinite(extent.x + extent.y + extent.z) || extent.x < 0.0f || extent.y < 0.0f || extent.z < 0.0f)
        throw rhi::Error("irradiance probes: the scene's bounds are not finite");
    const float longest = std::max({extent.x, extent.y, extent.z});
    const float cell = longest > 0.0f ? longest / float(ps.resolution) : 1.0f;
    std::array<uint32_t, 3> dims{};
    glm::vec3 step{}, origin{};
    for (int a = 0; a < 3; ++a) {
        dims[a] = extent[a] > 0.0f ? std::clamp(uint32_t(std::ceil(extent[a] / cell - 1e-3f)), 1u, ps.resolution) : 1u;
        step[a] = extent[a] > 0.0f ? extent[a] / float(dims[a]) : cell;
        origin[a] = lo[a] + (extent[a] > 0.0f ? 0.5f * step[a] : 0.0f);
    }
    const uint32_t width = kProbeTile * dims[0], height = kProbeTile * dims[1] * dims[2];
    auto atlas = frame_.device.create_texture({.format = rhi::Format::RGBA8,
                                               .width = width,
                                               .height = height,
                                               .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                               .name = "probe atlas"});
    ReferenceSettings ref;
    ref.view = ReferenceView::Full;
    ref.samples = ps.samples;
    ref.max_bounces = ps.max_bounces;
    ref.seed = kProbeSeed;
    ref.pixel = PixelFilter::Box;
    // A dispatch of about the work of a 320x180 truth's (16 samples per pixel), so one
    // submission stays within the device wait's bound on a CPU device.
    ref.dispatch_samples = std::clamp(uint32_t(320u * 180u * 16u / (uint64_t(width) * height)), 1u, 16u);
    for (int a = 0; a < 3; ++a) {
        ref.probes.dims[a] = dims[a];
        ref.probes.origin[a] = origin[a];
        ref.probes.step[a] = step[a];
    }
    reference_.reset();
    reference_.render(camera, settings, ref, *atlas);
    const uint64_t rays = reference_.rays();
    const std::vector<std::vector<float>> sums = reference_.sums();
    if (sums.size() < 7 || sums[0].size() != size_t(width) * height)
        throw rhi::Error("irradiance probes: the path tracer returned no sums for the probe atlas");

    const uint32_t count = dims[0] * dims[1] * dims[2];
    std::vector<glm::vec4> data(3 + size_t(count) * 9);
    data[0] = glm::vec4(origin, float(dims[0]));
    data[1] = glm::vec4(step, float(dims[1]));
    data[2] = glm::vec4(0.0f, 0.0f, 0.0f, float(dims[2]));
    static_assert(sizeof(GPUProbeGridHeader) == 3 * sizeof(glm::vec4));
    uint32_t invalid = 0;
    std::vector<glm::vec3> cells(kProbeTile * kProbeTile);
    for (uint32_t k = 0; k < dims[2]; ++k)
        for (uint32_t j = 0; j < dims[1]; ++j)
            for (uint32_t i = 0; i < dims[0]; ++i) {
                const uint32_t tx = i, ty = j + dims[1] * k;
                double back = 0.0, samples = 0.0;
                for (uint32_t cy = 0; cy < kProbeTile; ++cy)
                    for (uint32_t cx = 0; cx < kProbeTile; ++cx) {
                        const size_t px = size_t(ty * kProbeTile + cy) * width + tx * kProbeTile + cx;
                        const float n = std::max(1.0f, sums[5][px]);
                        cells[cy * kProbeTile + cx] = glm::vec3(sums[0][px], sums[1][px], sums[2][px]) / n;
                        back += sums[6][px];
                        samples += sums[5][px];
                    }
                std::array<glm::vec4, 9> sh = project_probe_cells(cells);
                const bool valid = samples > 0.0 && back <= kMaxBackFaceShare * samples;
                if (!valid) ++invalid;
                sh[0].w = valid ? 1.0f : 0.0f;
                std::copy(sh.begin(), sh.end(), data.begin() + 3 + (size_t(i) + dims[0] * (size_t(j) + dims[1] * k)) * 9);
            }
    const auto bytes = std::as_bytes(std::span(data));
    auto buffer = frame_.device.create_buffer({.size = bytes.size(), .usage = rhi::kBufferStorage, .name = "irradiance probes"});
    frame_.device.write_buffer(*buffer, 0, bytes);
    frame_.device.wait_idle();
    buffer_ = std::move(buffer);
    key_ = key;
    info_.dims = dims;
    info_.origin = origin;
    info_.step = step;
    info_.invalid = invalid;
    info_.bakes += 1;
    info_.rays = rays;
    info_.gpu_bytes = bytes.size();
    info_.bake_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return buffer_.get();
}

}  // namespace hm::renderer
