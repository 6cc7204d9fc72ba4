// hm_bench: renders the demo and stress scenes through the Renderer on Vulkan and GL, and the
// grid micro benchmark through the RHI and as raw Vulkan / raw GL loops; writes one CSV row per
// (case, pass) with GPU time median / p10 / p90, CPU record+submit time, frame time and peak
// GPU memory. See bench/README.md for the commands (GPU machine and CPU baseline).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <deque>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "hm/frontend/cli_parse.h"
#include "hm/frontend/options.h"

#include "grid.h"
#include "hm/renderer/renderer.h"
#include "hm/rhi/device.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/geometry.h"
#include "stats.h"

using namespace hm;
using bench::summarize;

namespace {

struct Size {
    uint32_t w, h;
};
struct Spec {
    uint32_t instances, tris;
};

struct Options {
    bool help = false;
    std::vector<rhi::Backend> backends = {rhi::Backend::Vulkan, rhi::Backend::GL};
    rhi::DeviceDesc device{.gl_context = rhi::GlContext::Egl};  // .backend: each of `backends` in turn
    std::vector<Size> sizes = {{1920, 1080}, {3840, 2160}};
    std::vector<Spec> scaling = {{100, 1000}, {1000, 1000}, {4000, 1000}, {16000, 1000}, {1000, 100}, {1000, 4000}, {1000, 16000}};
    Spec stress = {1000, 1000};
    std::vector<Spec> grid = {{10000, 100}};
    // Which grid loops and modes run (a profiler run picks one: bench/run_device.sh's glprofile).
    std::vector<std::string> grid_impls = {"rhi", "raw", "raw-rhicalls", "raw-rhishader", "rhi-nodriver", "raw-nodriver"},
                             grid_modes = {"per-draw", "instanced"};
    uint32_t warmup = 20, frames = 200, scaling_frames = 60, grid_frames = 100, throughput_frames = 60;
    renderer::Quality throughput_quality = renderer::Quality::High;
    std::vector<std::string> sections = {"scene", "scaling", "grid", "lights", "materials", "throughput", "instances"};
    // Point/spot light counts of the lights section (scene::add_light_grid on the stress scene);
    // counts up to unculled_max also run with light culling off, for the ratio.
    std::vector<uint32_t> lights = {1, 16, 256, 1024};
    uint32_t unculled_max = 256;
    std::string csv = "bench-results.csv";
    std::string label;  // free text copied into every row (e.g. "nvidia" or "cpu-baseline")
    // MSAA sample counts of the scene section (RenderSettings::msaa); a count other than 1 is
    // named in the scene column ("demo-msaa4"). Counts the device lacks are skipped, and said so.
    std::vector<uint32_t> msaa = {1};
    // Where every section's views are culled (RenderSettings::culling; --culling).
    renderer::GpuCulling culling = renderer::GpuCulling::Auto;
    renderer::BindingPath binding = renderer::BindingPath::Auto;  // --binding
    // The instances section (issue 31): instance counts of one small mesh, and the material
    // counts the 10^4-instance case runs with; each scene has one point light.
    std::vector<uint32_t> instance_counts = {1000, 10000, 100000, 1000000};
    std::vector<uint32_t> instance_materials = {1, 100, 10000};
    uint32_t instance_warmup = 2, instance_frames = 10;
    // The materials section's sphere grids (material_grid), in this order.
    std::vector<std::string> materials = {"core",
                                          "ior-specular",
                                          "clearcoat",
                                          "sheen",
                                          "unlit",
                                          "all-lit",
                                          "iridescence",
                                          "anisotropy",
                                          "core-wall",
                                          "transmission",
                                          "volume-dispersion",
                                          "diffuse-transmission",
                                          "specular-glossiness",
                                          "volume-scatter",
                                          "extension-textures"};
};

std::vector<std::string> split(const std::string& s, char c) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string x;
    while (std::getline(ss, x, c))
        if (!x.empty()) out.push_back(x);
    return out;
}
// "I:T,I:T,...": one stress size or more.
std::vector<Spec> parse_specs(const std::string& s, const std::string& what) {
    std::vector<Spec> out;
    for (const auto& p : split(s, ',')) {
        const auto q = split(p, ':');
        if (q.size() != 2) throw frontend::UsageError(what + ": expected INSTANCES:TRIANGLES, got '" + p + "'");
        out.push_back({frontend::parse_integer<uint32_t>(q[0], what + " instances", 1, 1000000),
                       frontend::parse_integer<uint32_t>(q[1], what + " triangles", 1, 10000000)});
    }
    if (out.empty()) throw frontend::UsageError(what + ": expected INSTANCES:TRIANGLES, got '" + s + "'");
    return out;
}
// "a,b,...": each a word of `choices`.
template <class T>
std::vector<T> parse_list(const std::string& s, const std::string& what, const std::vector<std::pair<std::string, T>>& choices) {
    std::vector<T> out;
    for (const auto& word : split(s, ',')) out.push_back(frontend::CommandLine::pick(choices, what, word));
    return out;
}

// hm_bench's backends: every backend of backends.def (the null backend: grid only).
const std::vector<std::pair<std::string, rhi::Backend>> kBenchBackends = [] {
    std::vector<std::pair<std::string, rhi::Backend>> choices;
#define HM_BACKEND(Enum, name, ns, build, programs) choices.push_back({#name, rhi::Backend::Enum});
#include "hm/rhi/backends.def"
#undef HM_BACKEND
    return choices;
}();

void add_options(frontend::CommandLine& cl, Options& o) {
    std::string words;
    for (const auto& [word, backend] : kBenchBackends) words += (words.empty() ? "" : ",") + word;
    cl.custom("--backends", words,
              "which backends (default vulkan,gl; webgpu: Dawn, --adapter picks its adapter; null: the grid through the validation layer "
              "and the null backend, no raw loop, for "
              "the layer's own cost)",
              [&o](const std::string& n, const std::string& v) { o.backends = parse_list(v, n, kBenchBackends); })
        .choice("--gl-context", "egl|osmesa", "GL context provider (default egl: the GPU machine has only EGL)", o.device.gl_context,
                frontend::kGlContextChoices)
        .text("--adapter", "TEXT", "GPU / EGL device name substring", o.device.adapter)
        .custom("--sizes", "WxH,...", "scene sizes (default 1920x1080,3840x2160)",
                [&o](const std::string& n, const std::string& v) {
                    o.sizes.clear();
                    for (const auto& s : split(v, ',')) {
                        const auto [w, h] = frontend::parse_size(s, n);
                        o.sizes.push_back({w, h});
                    }
                })
        .custom("--stress", "I:T", "stress scene of the main table (default 1000:1000)",
                [&o](const std::string& n, const std::string& v) { o.stress = parse_specs(v, n).front(); })
        .custom("--scaling", "I:T,...", "stress sizes for the scaling sweep, rendered at the first size",
                [&o](const std::string& n, const std::string& v) { o.scaling = parse_specs(v, n); })
        .custom("--grid", "I:T,...", "grid micro benchmark cases (per-draw and instanced each)",
                [&o](const std::string& n, const std::string& v) { o.grid = parse_specs(v, n); })
        .custom("--grid-impls", "LIST",
                "grid loops, any of rhi,raw,raw-rhicalls,raw-rhishader,rhi-nodriver,raw-nodriver (default all; all but the first two: GL "
                "per draw only; the nodriver pair: GL's entry points as no-op stubs, our own cost alone)",
                [&o](const std::string& n, const std::string& v) {
                    o.grid_impls = parse_list<std::string>(v, n,
                                                           {{"rhi", "rhi"},
                                                            {"raw", "raw"},
                                                            {"raw-rhicalls", "raw-rhicalls"},
                                                            {"raw-rhishader", "raw-rhishader"},
                                                            {"rhi-nodriver", "rhi-nodriver"},
                                                            {"raw-nodriver", "raw-nodriver"}});
                })
        .custom("--grid-modes", "LIST", "grid modes, any of per-draw,instanced (default both)",
                [&o](const std::string& n, const std::string& v) {
                    o.grid_modes = parse_list<std::string>(v, n, {{"per-draw", "per-draw"}, {"instanced", "instanced"}});
                })
        .custom("--sections", "LIST", "any of scene,scaling,grid,lights,materials,throughput,instances (default all)",
                [&o](const std::string& n, const std::string& v) {
                    o.sections = parse_list<std::string>(v, n,
                                                         {{"scene", "scene"},
                                                          {"scaling", "scaling"},
                                                          {"grid", "grid"},
                                                          {"lights", "lights"},
                                                          {"materials", "materials"},
                                                          {"throughput", "throughput"},
                                                          {"instances", "instances"}});
                })
        .custom("--instances", "N,...", "instance counts of the instances section (default 1000,10000,100000,1000000)",
                [&o](const std::string& n, const std::string& v) {
                    o.instance_counts.clear();
                    for (const auto& x : split(v, ',')) o.instance_counts.push_back(frontend::parse_integer<uint32_t>(x, n, 1, 1000000));
                })
        .custom("--instance-materials", "M,...", "material counts of the instances section's 10^4-instance case (default 1,100,10000)",
                [&o](const std::string& n, const std::string& v) {
                    o.instance_materials.clear();
                    for (const auto& x : split(v, ',')) o.instance_materials.push_back(frontend::parse_integer<uint32_t>(x, n, 1, 10000));
                })
        .choice("--culling", "auto|gpu|cpu",
                "where the views' instances are culled (RenderSettings::culling; default auto:\n"
                "on the GPU from 4096 instances where the device can)",
                o.culling, frontend::culling_choices())
        .choice("--binding", "auto|groups|bindless",
                "how material textures are bound (hm_render --binding; default auto: one texture\n"
                "array where the device has descriptor indexing)",
                o.binding, frontend::binding_choices())
        .custom("--instance-frames", "W:F",
                "warm-up and timed frames per instances case (default 2:10; 10^6 instances cost seconds a frame on a CPU)",
                [&o](const std::string& n, const std::string& v) {
                    const auto q = split(v, ':');
                    if (q.size() != 2) throw frontend::UsageError(n + ": expected WARMUP:FRAMES, got '" + v + "'");
                    o.instance_warmup = frontend::parse_integer<uint32_t>(q[0], n + " warm-up", 0, 1000);
                    o.instance_frames = frontend::parse_integer<uint32_t>(q[1], n + " frames", 1, 10000);
                })
        .custom("--materials", "LIST",
                "materials section grids, any of core,ior-specular,clearcoat,sheen,unlit,all-lit,iridescence,anisotropy,core-wall,"
                "transmission,volume-dispersion,diffuse-transmission,specular-glossiness,volume-scatter,extension-textures (default all)",
                [&o](const std::string& n, const std::string& v) {
                    o.materials = parse_list<std::string>(v, n,
                                                          {{"core", "core"},
                                                           {"ior-specular", "ior-specular"},
                                                           {"clearcoat", "clearcoat"},
                                                           {"sheen", "sheen"},
                                                           {"unlit", "unlit"},
                                                           {"all-lit", "all-lit"},
                                                           {"iridescence", "iridescence"},
                                                           {"anisotropy", "anisotropy"},
                                                           {"core-wall", "core-wall"},
                                                           {"transmission", "transmission"},
                                                           {"volume-dispersion", "volume-dispersion"},
                                                           {"diffuse-transmission", "diffuse-transmission"},
                                                           {"specular-glossiness", "specular-glossiness"},
                                                           {"volume-scatter", "volume-scatter"},
                                                           {"extension-textures", "extension-textures"}});
                })
        .custom("--lights", "N,...", "point/spot light counts of the lights section on the stress scene (default 1,16,256,1024)",
                [&o](const std::string& n, const std::string& v) {
                    o.lights.clear();
                    for (const auto& x : split(v, ',')) o.lights.push_back(frontend::parse_integer<uint32_t>(x, n, 1, 65536));
                })
        .integer("--unculled-max", "N", "light counts up to N also run with light culling off (default 256)", o.unculled_max, 0u, 65536u)
        .integer("--warmup", "N", "untimed frames before each case (default 20)", o.warmup, 0u, 100000u)
        .integer("--frames", "N", "timed frames of each scene case (default 200)", o.frames, 1u, 100000u)
        .integer("--scaling-frames", "N", "timed frames of each scaling case (default 60)", o.scaling_frames, 1u, 100000u)
        .integer("--grid-frames", "N", "timed frames of each grid case (default 100)", o.grid_frames, 1u, 100000u)
        .integer("--throughput-frames", "N", "timed frames of each throughput case (default 60)", o.throughput_frames, 1u, 100000u)
        .custom("--throughput-quality", "PRESET", "quality preset of the throughput cases: low, medium, high (default)",
                [&o](const std::string& n, const std::string& v) {
                    if (!renderer::parse_quality(v, o.throughput_quality) || o.throughput_quality == renderer::Quality::Reference)
                        throw frontend::UsageError(n + ": expected low, medium or high, got '" + v + "'");
                })
        .text("--csv", "FILE", "append rows here (header written when the file is new)", o.csv)
        .text("--label", "TEXT", "copied into every row's label column", o.label)
        .custom("--msaa", "N,...",
                "MSAA sample counts of the scene section, any of 1,2,4,8 (default 1);\n"
                "rows of a count N > 1 are named SCENE-msaaN, counts the device lacks are skipped",
                [&o](const std::string& n, const std::string& v) {
                    o.msaa = parse_list<uint32_t>(v, n, {{"1", 1u}, {"2", 2u}, {"4", 4u}, {"8", 8u}});
                })
        .flag("--help -h", "this text", o.help);
}

// The RGBA8 output a bench frame renders into, and the view it looks through: the scene's first
// camera, or one framing its bounds.
std::unique_ptr<rhi::Texture> make_output(rhi::Device& device, Size size) {
    return device.create_texture({.format = rhi::Format::RGBA8_SRGB,
                                  .width = size.w,
                                  .height = size.h,
                                  .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                  .name = "output"});
}

renderer::CameraView scene_view(const scene::Scene& s, Size size) {
    const float aspect = float(size.w) / float(size.h);
    return s.cameras.empty() ? renderer::frame_bounds(s.bounds_min, s.bounds_max, aspect)
                             : renderer::from_scene_camera(s.cameras[0], aspect, s.bounds_min, s.bounds_max);
}

struct Row {
    std::string section, backend, impl, scene;
    uint32_t width = 0, height = 0, instances = 0, tris_per_instance = 0;
    uint64_t triangles = 0;
    uint32_t draws = 0;
    std::string pass;
    bench::Summary gpu, cpu, frame;
    double peak_mib = 0;
    std::string timer_source, device;
};

class Csv {
public:
    Csv(const std::string& path, std::string label) : label_(std::move(label)) {
        const bool fresh = !std::filesystem::exists(path) || std::filesystem::file_size(path) == 0;
        f_.open(path, std::ios::app);
        if (!f_) throw std::runtime_error(path + ": cannot open");
        if (fresh)
            f_ << "label,section,backend,impl,scene,width,height,instances,tris_per_instance,triangles,draws,frames,pass,"
                  "gpu_median_ms,gpu_p10_ms,gpu_p90_ms,cpu_median_ms,cpu_p10_ms,cpu_p90_ms,frame_median_ms,frame_p10_ms,"
                  "frame_p90_ms,peak_mem_mib,timer_source,device\n";
    }
    void add(const Row& r) {
        char buf[1024];
        std::snprintf(buf, sizeof buf,
                      "%s,%s,%s,%s,%s,%u,%u,%u,%u,%llu,%u,%zu,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.2f,%s,\"%s\"\n",
                      label_.c_str(), r.section.c_str(), r.backend.c_str(), r.impl.c_str(), r.scene.c_str(), r.width, r.height, r.instances,
                      r.tris_per_instance, (unsigned long long)r.triangles, r.draws, r.gpu.n, r.pass.c_str(), r.gpu.median, r.gpu.p10,
                      r.gpu.p90, r.cpu.median, r.cpu.p10, r.cpu.p90, r.frame.median, r.frame.p10, r.frame.p90, r.peak_mib,
                      r.timer_source.c_str(), r.device.c_str());
        f_ << buf;
        f_.flush();
    }

private:
    std::ofstream f_;
    std::string label_;
};

// One scene at one size on one backend: a fresh device (so the peak memory is this case's),
// warm-up frames, then `frames` timed frames of Renderer::render.
// Returns each pass's GPU median (ms) by pass name; empty when skipped.
std::map<std::string, double> run_scene(const Options& o, Csv& csv, const std::string& section, rhi::Backend api,
                                        const std::string& scene_name, const scene::Scene& s, Spec spec, Size size, uint32_t frames,
                                        uint32_t msaa = 1, bool light_culling = true) {
    using clock = std::chrono::steady_clock;
    rhi::DeviceDesc desc = o.device;
    desc.backend = api;
    auto device = rhi::create_device(desc);
    const std::string backend = rhi::to_string(api), dev_name = frontend::device_label(*device);
    const std::string name = msaa == 1 ? scene_name : scene_name + "-msaa" + std::to_string(msaa);
    if (!(msaa & device->info().color_sample_counts & device->info().depth_sample_counts)) {
        std::printf("%-7s %-6s %-22s skipped: %s has no %ux MSAA (it has %s)\n", section.c_str(), backend.c_str(), name.c_str(),
                    dev_name.c_str(), msaa,
                    rhi::sample_counts_string(device->info().color_sample_counts & device->info().depth_sample_counts).c_str());
        return {};
    }
    renderer::Renderer r(*device, o.binding);
    r.set_scene(s);
    auto output = make_output(*device, size);
    const renderer::CameraView cam = scene_view(s, size);
    renderer::RenderSettings settings;
    renderer::apply_quality(settings, renderer::Quality::High);
    settings.msaa = msaa;
    settings.light_culling = light_culling;
    settings.culling = o.culling;
    settings.frames_in_flight = 1;  // per-frame timers, as before (the throughput section overlaps)

    std::map<std::string, std::vector<double>> pass_ms;
    std::vector<std::string> order;
    std::vector<double> total, cpu, frame;
    std::string source = "none";
    for (uint32_t f = 0; f < o.warmup + frames; ++f) {
        const auto t0 = clock::now();
        const renderer::FrameResult fr = r.render(cam, settings, *output);
        const auto t1 = clock::now();
        if (f < o.warmup) continue;
        double sum = 0;
        for (const auto& t : fr.timers) {
            if (!pass_ms.count(t.name)) order.push_back(t.name);
            pass_ms[t.name].push_back(t.ms);
            sum += t.ms;
            source = rhi::to_string(t.source);
        }
        total.push_back(sum);
        cpu.push_back(fr.cpu_submit_ms);
        frame.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    for (const auto& m : device->take_messages()) std::fprintf(stderr, "%s: message: %s\n", backend.c_str(), m.text.c_str());
    const uint64_t tris = frontend::triangle_count(s);
    Row base{.section = section,
             .backend = backend,
             .impl = "renderer",
             .scene = name,
             .width = size.w,
             .height = size.h,
             .instances = uint32_t(s.instances.size()),
             .tris_per_instance = spec.tris,
             .triangles = tris,
             .draws = 0,
             .cpu = summarize(cpu),
             .frame = summarize(frame),
             .peak_mib = double(device->peak_allocated_bytes()) / (1024.0 * 1024.0),
             .timer_source = source,
             .device = dev_name};
    std::printf("%-7s %-6s %-22s %4ux%-4u %9llu tris | cpu %7.3f ms | frame %8.3f ms | peak %7.1f MiB\n", section.c_str(), backend.c_str(),
                name.c_str(), size.w, size.h, (unsigned long long)tris, base.cpu.median, base.frame.median, base.peak_mib);
    std::map<std::string, double> medians;
    for (const auto& p : order) {
        Row row = base;
        row.pass = p;
        row.gpu = summarize(pass_ms[p]);
        medians[p] = row.gpu.median;
        csv.add(row);
        std::printf("    %-10s gpu median %8.3f  p10 %8.3f  p90 %8.3f ms\n", p.c_str(), row.gpu.median, row.gpu.p10, row.gpu.p90);
    }
    Row row = base;
    row.pass = "total";
    row.gpu = summarize(total);
    csv.add(row);
    std::printf("    %-10s gpu median %8.3f  p10 %8.3f  p90 %8.3f ms (%s)\n", "total", row.gpu.median, row.gpu.p10, row.gpu.p90,
                source.c_str());
    // Culled on the GPU: what each view drew in the last frame, so that a pass's time can be
    // read as a rate (triangles drawn per ms) and not only against the scene's triangle count.
    if (const auto counts = r.gpu_cull_counts(); !counts.empty()) {
        uint64_t drawn = 0;
        std::printf("    visible instances per view:");
        for (size_t i = 0; i < counts.size(); ++i) {
            std::printf("%s %s %u", i ? "," : "", counts[i].first.c_str(), counts[i].second);
            drawn += counts[i].second;
        }
        std::printf(" (%llu instances, %llu triangles drawn over all views)\n", (unsigned long long)drawn,
                    (unsigned long long)(drawn * spec.tris));
    }
    std::fflush(stdout);
    return medians;
}

// Frames per second at 1, 2 and 3 frames in flight (issue 29): `frames` frames rendered back to
// back, each completed (timers taken) only once `frames_in_flight` later frames were submitted,
// as the viewer and hm_render --frames do. frame = wall time per frame over the run (1000 / fps),
// cpu = record + submit time per frame, gpu = the frame's pass timers summed.
void run_throughput(const Options& o, Csv& csv, rhi::Backend api, const std::string& scene_name, const scene::Scene& s, Spec spec,
                    Size size, uint32_t frames_in_flight) {
    using clock = std::chrono::steady_clock;
    rhi::DeviceDesc desc = o.device;
    desc.backend = api;
    auto device = rhi::create_device(desc);
    const std::string backend = rhi::to_string(api), dev_name = frontend::device_label(*device);
    renderer::Renderer r(*device, o.binding);
    r.set_scene(s);
    auto output = make_output(*device, size);
    const renderer::CameraView cam = scene_view(s, size);
    renderer::RenderSettings settings;
    renderer::apply_quality(settings, o.throughput_quality);
    settings.frames_in_flight = frames_in_flight;
    std::deque<renderer::FrameResult> pending;
    std::vector<double> cpu, gpu;
    std::string source = "none";
    auto take = [&](bool timed) {
        renderer::FrameResult& f = pending.front();
        r.complete(f);
        double sum = 0;
        for (const auto& t : f.timers) {
            sum += t.ms;
            source = rhi::to_string(t.source);
        }
        if (timed) {
            gpu.push_back(sum);
            cpu.push_back(f.cpu_submit_ms);
        }
        pending.pop_front();
    };
    for (uint32_t f = 0; f < o.warmup; ++f) {
        renderer::FrameResult warm = r.render(cam, settings, *output);
        r.complete(warm);
    }
    const auto t0 = clock::now();
    for (uint32_t f = 0; f < o.throughput_frames; ++f) {
        pending.push_back(r.render(cam, settings, *output));
        if (pending.size() > frames_in_flight) take(true);
    }
    while (!pending.empty()) take(true);
    const double total_ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
    for (const auto& m : device->take_messages()) std::fprintf(stderr, "%s: message: %s\n", backend.c_str(), m.text.c_str());
    const double per_frame = total_ms / o.throughput_frames;
    Row row{.section = "throughput",
            .backend = backend,
            .impl = "fif" + std::to_string(frames_in_flight) + "-" + renderer::to_string(o.throughput_quality),
            .scene = scene_name,
            .width = size.w,
            .height = size.h,
            .instances = uint32_t(s.instances.size()),
            .tris_per_instance = spec.tris,
            .triangles = frontend::triangle_count(s),
            .pass = "total",
            .gpu = summarize(gpu),
            .cpu = summarize(cpu),
            .frame = {.median = per_frame, .p10 = per_frame, .p90 = per_frame, .mean = per_frame, .n = gpu.size()},
            .peak_mib = double(device->peak_allocated_bytes()) / (1024.0 * 1024.0),
            .timer_source = source,
            .device = dev_name};
    csv.add(row);
    std::printf("%-10s %-6s %-22s %4ux%-4u %s fif %u | %7.2f fps | cpu %7.3f ms | gpu %8.3f ms (%s)\n", "throughput", backend.c_str(),
                scene_name.c_str(), size.w, size.h, renderer::to_string(o.throughput_quality), frames_in_flight, 1000.0 / per_frame,
                row.cpu.median, row.gpu.median, source.c_str());
    std::fflush(stdout);
}

// The instances section (issue 31): `count` unit boxes (12 triangles) on a square grid, 2 apart
// on the ground plane, instance i of material i % `materials` (one mesh per material, as a glTF
// file with per-material meshes has), and one point light above the centre. The camera frames
// the bounds, so every instance is in view: culling saves nothing, the CPU cost per instance is
// what grows.
scene::Scene instance_grid(uint32_t count, uint32_t materials) {
    scene::Scene s;
    s.name = "instances-" + std::to_string(count) + "-m" + std::to_string(materials);
    for (uint32_t m = 0; m < materials; ++m) {
        scene::Material mat;
        const float t = materials > 1 ? float(m) / float(materials - 1) : 0.0f;
        mat.base_color_factor = glm::vec4(0.3f + 0.6f * t, 0.5f, 0.9f - 0.6f * t, 1.0f);
        mat.metallic = 0.0f;
        mat.roughness = 0.6f;
        s.materials.push_back(mat);
        scene::Primitive box = scene::make_box(glm::vec3(0.5f));
        box.material = int(m);
        s.meshes.push_back({"box " + std::to_string(m), {box}});
    }
    const auto side = uint32_t(std::ceil(std::sqrt(double(count))));
    const float half = float(side - 1);
    s.instances.reserve(count);
    for (uint32_t i = 0; i < count; ++i) {
        const glm::vec3 at(2.0f * float(i % side) - half, 0.0f, 2.0f * float(i / side) - half);
        s.instances.push_back({int(i % materials), glm::translate(glm::mat4(1.0f), at)});
    }
    scene::PunctualLight light;
    light.position = {0.0f, 4.0f + 0.25f * half, 0.0f};
    light.intensity = 50.0f * (1.0f + half * half * 0.01f);
    s.punctual_lights.push_back(light);
    scene::compute_bounds(s);
    return s;
}

// The material-extension cost (issue 17): an 8 x 8 grid of spheres filling the view, every
// sphere of one material, lit by one directional light; one scene per feature plus the core
// material as the baseline the forward pass's time is divided by.
scene::Scene material_grid(const std::string& feature) {
    using X = scene::MaterialExtensions;
    scene::Scene s;
    s.name = "materials-" + feature;
    scene::Material m;
    m.base_color_factor = glm::vec4(0.7f, 0.3f, 0.2f, 1.0f);
    m.metallic = 0.0f;
    m.roughness = 0.5f;
    if (feature == "ior-specular")
        m.ext = {.used = X::kIor | X::kSpecular, .ior = 1.7f, .specular = 0.8f, .specular_color = glm::vec3(1.0f, 0.8f, 0.6f)};
    if (feature == "clearcoat") m.ext = {.used = X::kClearcoat, .clearcoat = 1.0f, .clearcoat_roughness = 0.1f};
    if (feature == "sheen") m.ext = {.used = X::kSheen, .sheen_color = glm::vec3(0.8f), .sheen_roughness = 0.5f};
    if (feature == "unlit") m.ext = {.used = X::kUnlit};
    // The film (400 nm, the text's default maximum) on the dielectric: one film Fresnel per
    // light and one for the image light; a metal or half-metal base doubles it.
    if (feature == "iridescence") m.ext = {.used = X::kIridescence, .iridescence = 1.0f, .iridescence_ior = 1.3f};
    if (feature == "anisotropy") m.ext = {.used = X::kAnisotropy, .anisotropy = 0.6f, .anisotropy_rotation = 0.5f};
    // Diffuse transmission (issue 32): the unlit hemispheres take the light from behind through
    // the BTDF, the image light from -N; no copy of the scene (no wall).
    if (feature == "diffuse-transmission")
        m.ext = {.used = X::kDiffuseTransmission, .diffuse_transmission = 0.5f, .diffuse_transmission_color = glm::vec3(0.9f, 0.5f, 0.2f)};
    // Issue 32: KHR_materials_pbrSpecularGlossiness as the loader converts it (a dielectric of
    // ior 0 whose F0 is the specular colour, roughness 1 - glossiness: docs/gltf-extensions.md).
    if (feature == "specular-glossiness") {
        m.roughness = 1.0f - 0.6f;
        m.ext = {.used = X::kIor | X::kSpecular, .ior = 0.0f, .specular = 1.0f, .specular_color = glm::vec3(0.3f, 0.25f, 0.2f)};
    }
    // KHR_materials_volume_scatter: the refracting volume of volume-dispersion with a scattering
    // medium (the raster's in-scatter term over the copy of the wall).
    if (feature == "volume-scatter")
        m.ext = {.used = X::kTransmission | X::kVolume | X::kVolumeScatter,
                 .transmission = 1.0f,
                 .thickness = 0.5f,
                 .attenuation_distance = 0.3f,
                 .attenuation_color = glm::vec3(0.9f, 0.6f, 0.3f),
                 .multiscatter_color = glm::vec3(0.8f, 0.5f, 0.3f),
                 .scatter_anisotropy = 0.4f};
    // The extension textures (set 3 of forward_ext_tex.frag; the path tracer's texel buffer):
    // clearcoat, clearcoat roughness, sheen colour and specular colour, each a 64 x 64 image.
    if (feature == "extension-textures") {
        m.ext = {.used = X::kClearcoat | X::kSheen | X::kSpecular,
                 .clearcoat = 1.0f,
                 .clearcoat_roughness = 0.3f,
                 .sheen_color = glm::vec3(0.8f),
                 .sheen_roughness = 0.5f};
        scene::Image img;
        img.width = img.height = 64;
        img.rgba8.resize(64 * 64 * 4);
        for (uint32_t i = 0; i < 64 * 64; ++i) {
            const uint8_t c = uint8_t(((i % 64) / 8 + (i / 64) / 8) % 2 ? 230 : 90);  // an 8-texel checker
            img.rgba8[i * 4 + 0] = c;
            img.rgba8[i * 4 + 1] = uint8_t(255 - c);
            img.rgba8[i * 4 + 2] = c;
            img.rgba8[i * 4 + 3] = 255;
        }
        img.source = "bench checker";
        s.images.push_back(img);
        for (scene::TextureRef* t :
             {&m.ext.clearcoat_tex, &m.ext.clearcoat_roughness_tex, &m.ext.sheen_color_tex, &m.ext.specular_color_tex})
            t->image = 0;
    }
    if (feature == "all-lit")
        m.ext = {.used = X::kIor | X::kSpecular | X::kClearcoat | X::kSheen,
                 .ior = 1.7f,
                 .specular = 0.8f,
                 .specular_color = glm::vec3(1.0f),
                 .clearcoat = 1.0f,
                 .clearcoat_roughness = 0.1f,
                 .sheen_color = glm::vec3(0.8f),
                 .sheen_roughness = 0.5f};
    // Transmission (issue 17): the spheres in front of an opaque wall (the scene they transmit),
    // thin-walled or with a refracting, dispersive volume; "core-wall" is their baseline.
    if (feature == "transmission") m.ext = {.used = X::kTransmission, .transmission = 1.0f};
    if (feature == "volume-dispersion")
        m.ext = {.used = X::kTransmission | X::kVolume | X::kDispersion,
                 .transmission = 1.0f,
                 .thickness = 0.5f,
                 .attenuation_distance = 1.0f,
                 .attenuation_color = glm::vec3(0.9f, 0.6f, 0.3f),
                 .dispersion = 0.5f};
    const bool wall = feature == "core-wall" || feature == "transmission" || feature == "volume-dispersion" || feature == "volume-scatter";
    s.materials.push_back(m);
    scene::Primitive sphere = scene::make_uv_sphere(0.5f, 48, 24);
    sphere.material = 0;
    s.meshes.push_back({"sphere", {sphere}});
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
            s.instances.push_back({0, glm::translate(glm::mat4(1.0f), glm::vec3(float(x) - 3.5f, float(y) - 3.5f, 0.0f))});
    if (wall) {
        scene::Material w;
        w.base_color_factor = glm::vec4(0.3f, 0.5f, 0.7f, 1.0f);
        s.materials.push_back(w);
        scene::Primitive plane = scene::make_plane({20.0f, 20.0f});
        plane.material = 1;
        s.meshes.push_back({"wall", {plane}});
        s.instances.push_back({1, glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, -1.5f)) *
                                      glm::rotate(glm::mat4(1.0f), glm::half_pi<float>(), glm::vec3(1.0f, 0.0f, 0.0f))});
    }
    s.directional_lights.push_back({glm::normalize(glm::vec3(-0.4f, -0.6f, -0.7f)), glm::vec3(1.0f), 3.0f, true});
    scene::Camera cam;
    cam.world = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 11.0f));
    cam.yfov = 0.75f;
    s.cameras.push_back(cam);
    scene::compute_bounds(s);
    return s;
}

// rhi_calls: the raw GL loop with the GL backend's entry points (impl "raw-rhicalls"); rhi_shader:
// also with the shader features of the RHI's translated GLSL (impl "raw-rhishader"); no_driver:
// GL's entry points as no-op stubs ("rhi-nodriver", "raw-nodriver").
void run_grid(const Options& o, Csv& csv, rhi::Backend api, Spec spec, bool per_draw, bool raw, bool rhi_calls = false,
              bool rhi_shader = false, bool no_driver = false) {
    bench::GridCase c{.instances = spec.instances,
                      .triangles = spec.tris,
                      .per_draw = per_draw,
                      .rhi_calls = rhi_calls,
                      .rhi_shader = rhi_shader,
                      .no_driver = no_driver,
                      .width = o.sizes.at(0).w,
                      .height = o.sizes.at(0).h,
                      .warmup = o.warmup,
                      .frames = o.grid_frames,
                      .device = o.device};
    const std::string backend = rhi::to_string(api);
    const bool vk = api == rhi::Backend::Vulkan;
    const bench::GridResult g = !raw                          ? bench::run_rhi_grid(c, api)
                                : no_driver                   ? bench::run_raw_stubs(c)
                                : vk                          ? bench::run_raw_vulkan(c)
                                : api == rhi::Backend::WebGPU ? bench::run_raw_webgpu(c)
                                                              : bench::run_raw_gl(c);
    Row row{.section = "grid",
            .backend = backend,
            .impl = no_driver    ? (raw ? "raw-nodriver" : "rhi-nodriver")
                    : !raw       ? "rhi"
                    : rhi_shader ? "raw-rhishader"
                    : rhi_calls  ? "raw-rhicalls"
                                 : "raw",
            .scene = per_draw ? "grid-per-draw" : "grid-instanced",
            .width = c.width,
            .height = c.height,
            .instances = spec.instances,
            .tris_per_instance = spec.tris,
            .triangles = g.triangles,
            .draws = g.draws,
            .pass = "grid",
            .gpu = summarize(g.gpu_ms),
            .cpu = summarize(g.cpu_ms),
            .frame = summarize(g.frame_ms),
            .timer_source = g.gpu_wall_clock ? "wall-clock-finish" : "gpu-timestamp",
            .device = g.device};
    csv.add(row);
    std::printf("grid    %-6s %-3s %-14s %6u draws %9llu tris | cpu %8.3f ms (p10 %7.3f p90 %7.3f) | gpu %8.3f ms (p10 %7.3f p90 %7.3f)\n",
                backend.c_str(), row.impl.c_str(), row.scene.c_str(), g.draws, (unsigned long long)g.triangles, row.cpu.median, row.cpu.p10,
                row.cpu.p90, row.gpu.median, row.gpu.p10, row.gpu.p90);
    if (!g.record_ms.empty()) {
        // cpu = record + submit: where the RHI's own time goes (GL: the submit is the replay).
        std::vector<double> submit_ms(g.cpu_ms.size());
        for (size_t i = 0; i < submit_ms.size(); ++i) submit_ms[i] = g.cpu_ms[i] - g.record_ms[i];
        const bench::Summary rec = summarize(g.record_ms), sub = summarize(submit_ms);
        std::printf("    record     cpu median %8.3f  p10 %8.3f  p90 %8.3f ms\n    submit     cpu median %8.3f  p10 %8.3f  p90 %8.3f ms\n",
                    rec.median, rec.p10, rec.p90, sub.median, sub.p10, sub.p90);
    }
    if (no_driver) {
        // Our own cost per draw: cpu / draws (the record and the replay apart for the RHI), and the
        // stubbed GL calls the replay made per frame.
        const double per = 1e6 / double(std::max(1u, g.draws));
        std::printf("    per draw   %8.1f ns", row.cpu.median * per);
        if (!g.record_ms.empty()) {
            std::vector<double> submit_ms(g.cpu_ms.size());
            for (size_t i = 0; i < submit_ms.size(); ++i) submit_ms[i] = g.cpu_ms[i] - g.record_ms[i];
            std::printf(" (record %.1f ns, replay + submit %.1f ns)", summarize(g.record_ms).median * per,
                        summarize(submit_ms).median * per);
        }
        std::printf("\n");
        // The stubbed GL calls per draw (those made at least once a draw) and the rest per frame.
        if (!g.calls_per_frame.empty()) {
            double other = 0;
            std::printf("    calls per draw:");
            for (const auto& [name, n] : g.calls_per_frame)
                if (n >= g.draws)
                    std::printf(" %s %.2f", name.c_str(), n / g.draws);
                else
                    other += n;
            std::printf("; other calls per frame: %.0f\n", other);
        }
    }
    std::fflush(stdout);
}

bool has(const std::vector<std::string>& v, const char* x) { return std::find(v.begin(), v.end(), x) != v.end(); }

}  // namespace

int main(int argc, char** argv) {
    Options o;
    frontend::CommandLine cl("hm_bench",
                             "Times the demo and stress scenes through the Renderer and the grid micro benchmark through\n"
                             "the RHI and as raw Vulkan / raw GL loops, one CSV row per (case, pass); see bench/README.md.");
    add_options(cl, o);
    if (const auto status = cl.parse_for_main(argc, argv, o.help)) return *status;
    try {
        Csv csv(o.csv, o.label);
        int failures = 0;
        // Each case is independent: a failure is reported and the rest still run.
        auto guarded = [&](const std::string& what, auto&& fn) {
            try {
                fn();
            } catch (const std::exception& e) {
                ++failures;
                std::fprintf(stderr, "hm_bench: %s: error: %s\n", what.c_str(), e.what());
            }
        };
        for (const rhi::Backend api : o.backends) {
            const std::string backend = rhi::to_string(api);
            if (has(o.sections, "scene")) {
                const scene::Scene demo = scene::make_demo_scene();
                const scene::Scene stress = scene::make_stress_scene(o.stress.instances, o.stress.tris);
                const std::string stress_name = "stress-" + std::to_string(o.stress.instances) + "x" + std::to_string(o.stress.tris);
                for (const Size sz : o.sizes)
                    for (const uint32_t n : o.msaa) {
                        guarded(backend + " demo", [&] { run_scene(o, csv, "scene", api, "demo", demo, {0, 0}, sz, o.frames, n); });
                        guarded(backend + " stress",
                                [&] { run_scene(o, csv, "scene", api, stress_name, stress, o.stress, sz, o.frames, n); });
                    }
            }
            if (has(o.sections, "scaling"))
                for (const Spec sp : o.scaling) {
                    const std::string name = "stress-" + std::to_string(sp.instances) + "x" + std::to_string(sp.tris);
                    guarded(backend + " " + name, [&] {
                        const scene::Scene s = scene::make_stress_scene(sp.instances, sp.tris);
                        run_scene(o, csv, "scaling", api, name, s, sp, o.sizes.at(0), o.scaling_frames);
                    });
                }
            if (has(o.sections, "lights"))
                for (const uint32_t n : o.lights)
                    for (const bool culled : {true, false}) {
                        if (!culled && n > o.unculled_max) continue;
                        const std::string name = "stress-" + std::to_string(o.stress.instances) + "x" + std::to_string(o.stress.tris) +
                                                 "+" + std::to_string(n) + (culled ? "-lights" : "-lights-unculled");
                        guarded(backend + " " + name, [&] {
                            scene::Scene s = scene::make_stress_scene(o.stress.instances, o.stress.tris);
                            scene::add_light_grid(s, n);
                            run_scene(o, csv, "lights", api, name, s, o.stress, o.sizes.at(0), o.frames, 1, culled);
                        });
                    }
            if (has(o.sections, "materials")) {
                // Each lobe's cost (issue 34): the shading passes' GPU time (forward, and for the
                // transmissive grids the copy and the transparent node) over the core material's
                // (core-wall's for the grids in front of the wall), printed once every case ran.
                std::vector<std::pair<std::string, double>> shading;
                for (const std::string& f : o.materials)
                    guarded(backend + " materials " + f, [&] {
                        const auto m = run_scene(o, csv, "materials", api, "materials-" + f, material_grid(f), {64, 48 * 24 * 2},
                                                 o.sizes.at(0), o.scaling_frames);
                        double ms = 0;
                        for (const char* p : {"forward", "transmission_copy", "transparent"})
                            if (auto it = m.find(p); it != m.end()) ms += it->second;
                        if (!m.empty()) shading.emplace_back(f, ms);
                    });
                const auto shading_of = [&](const std::string& f) {
                    for (const auto& [name, ms] : shading)
                        if (name == f) return ms;
                    return 0.0;
                };
                if (!shading.empty())
                    std::printf("materials %s: shading (forward + transmission copy + transparent) over the baseline's\n", backend.c_str());
                for (const auto& [f, ms] : shading) {
                    const bool wall = f == "core-wall" || f == "transmission" || f == "volume-dispersion" || f == "volume-scatter";
                    const double baseline = shading_of(wall ? "core-wall" : "core");
                    if (baseline > 0)
                        std::printf("    %-22s %7.3f ms  %5.2fx %s\n", f.c_str(), ms, ms / baseline, wall ? "core-wall" : "core");
                    else
                        std::printf("    %-22s %7.3f ms  (no %s case run)\n", f.c_str(), ms, wall ? "core-wall" : "core");
                }
                std::fflush(stdout);
            }
            if (has(o.sections, "throughput")) {
                const scene::Scene demo = scene::make_demo_scene();
                const scene::Scene stress = scene::make_stress_scene(o.stress.instances, o.stress.tris);
                const std::string stress_name = "stress-" + std::to_string(o.stress.instances) + "x" + std::to_string(o.stress.tris);
                for (const uint32_t k : {1u, 2u, 3u}) {
                    guarded(backend + " throughput demo", [&] { run_throughput(o, csv, api, "demo", demo, {0, 0}, o.sizes.at(0), k); });
                    guarded(backend + " throughput stress",
                            [&] { run_throughput(o, csv, api, stress_name, stress, o.stress, o.sizes.at(0), k); });
                }
            }
            if (has(o.sections, "instances")) {
                Options io = o;  // fewer frames: a 10^6-instance frame costs seconds on a CPU device
                io.warmup = o.instance_warmup;
                auto one = [&](uint32_t count, uint32_t materials) {
                    const std::string name = "instances-" + std::to_string(count) + "-m" + std::to_string(materials);
                    guarded(backend + " " + name, [&] {
                        run_scene(io, csv, "instances", api, name, instance_grid(count, materials), {count, 12}, o.sizes.at(0),
                                  o.instance_frames);
                    });
                };
                for (const uint32_t n : o.instance_counts) one(n, 1);
                for (const uint32_t m : o.instance_materials)
                    if (m != 1) one(10000, m);
            }
            if (has(o.sections, "grid"))
                for (const Spec sp : o.grid)
                    for (bool per_draw : {true, false}) {
                        if (!has(o.grid_modes, per_draw ? "per-draw" : "instanced")) continue;
                        for (bool raw : {false, true})
                            if (!raw || api != rhi::Backend::Null) {  // the null backend has no raw loop
                                if (has(o.grid_impls, raw ? "raw" : "rhi"))
                                    guarded(backend + " grid", [&] { run_grid(o, csv, api, sp, per_draw, raw); });
                                // GL per draw: also the raw loop with the GL backend's own calls,
                                // which splits RHI/raw into record-and-replay and entry-point cost.
                                if (raw && per_draw && api == rhi::Backend::GL && has(o.grid_impls, "raw-rhicalls"))
                                    guarded(backend + " grid", [&] { run_grid(o, csv, api, sp, per_draw, raw, true); });
                                if (raw && per_draw && api == rhi::Backend::GL && has(o.grid_impls, "raw-rhishader"))
                                    guarded(backend + " grid", [&] { run_grid(o, csv, api, sp, per_draw, raw, true, true); });
                                // And both without the driver: GL's entry points as no-op stubs.
                                if (per_draw && api == rhi::Backend::GL && has(o.grid_impls, raw ? "raw-nodriver" : "rhi-nodriver"))
                                    guarded(backend + " grid", [&] { run_grid(o, csv, api, sp, per_draw, raw, false, false, true); });
                            }
                    }
        }
        std::printf("wrote %s%s\n", o.csv.c_str(), failures ? " (with failures, see stderr)" : "");
        return failures ? 1 : 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hm_bench: %s\n", e.what());
        return 2;
    }
}
