#include "hm/frontend/batch.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <future>
#include <memory>
#include <optional>
#include <span>
#include <system_error>

#include <nlohmann/json.hpp>

#include "hm/frontend/atomic_output.h"
#include "hm/rhi/pipeline_cache.h"
#include "hm/scene/image.h"

namespace hm::frontend {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

std::string number_text(const nlohmann::json& v) {
    if (v.is_number_unsigned()) return std::to_string(v.get<uint64_t>());
    if (v.is_number_integer()) return std::to_string(v.get<int64_t>());
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v.get<double>());  // shortest round trip
    return std::string(buf, r.ptr);
}

// Environment bakes are cached by content under ~/.cache/himalaya (HM_CACHE_DIR).
std::filesystem::path ibl_cache_dir() {
    const char* cache_env = std::getenv("HM_CACHE_DIR");
    const char* home = std::getenv("HOME");
    return cache_env ? cache_env : home ? std::filesystem::path(home) / ".cache/himalaya" : "";
}

// A file's identity for the caches: its path, size and modification time, so an edited file
// is loaded again.
std::string file_key(const std::string& path) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) return path;
    const auto time = std::filesystem::last_write_time(path, ec).time_since_epoch().count();
    return path + "|" + std::to_string(size) + "|" + std::to_string(time);
}

std::string ibl_key(const renderer::IblSettings& s) {
    return std::to_string(s.prefilter_samples) + "," + std::to_string(s.prefilter_size) + "," + std::to_string(s.lut_size) + "," +
           std::to_string(s.lut_samples);
}

uint64_t image_bytes(const scene::Image& i) { return i.rgba8.size() + i.rgba32f.size() * sizeof(float); }

uint64_t scene_bytes(const scene::Scene& s) {
    uint64_t b = sizeof(scene::Scene);
    for (const auto& m : s.meshes)
        for (const auto& p : m.primitives) b += p.vertices.size() * sizeof(scene::Vertex) + p.indices.size() * sizeof(uint32_t);
    for (const auto& i : s.images) b += image_bytes(i);
    if (s.environment) b += image_bytes(s.environment->equirect);
    return b;
}

uint64_t texture_bytes(const rhi::Texture* t) {
    if (!t) return 0;
    const auto& d = t->desc();
    const uint64_t level0 = uint64_t(d.width) * d.height * d.layers * rhi::texel_size(d.format);
    return d.mips > 1 ? level0 * 4 / 3 : level0;
}

}  // namespace

std::vector<std::string> job_words(const std::string& line, const std::string& where, std::string* id, bool device) {
    nlohmann::json obj;
    try {
        obj = nlohmann::json::parse(line);
    } catch (const nlohmann::json::parse_error& e) {
        throw UsageError(where + ": not valid JSON: " + e.what());
    }
    if (!obj.is_object()) throw UsageError(where + ": expected one JSON object on the line, got " + std::string(obj.type_name()));
    // The id first, so an error in any other key is reported under the job's own name.
    if (const auto it = obj.find("id"); it != obj.end()) {
        if (!it->is_string() || it->get<std::string>().empty()) throw UsageError(where + ": \"id\" must be a non-empty string");
        if (id) *id = it->get<std::string>();
    }
    std::vector<std::string> words;
    for (const auto& [raw_key, v] : obj.items()) {
        std::string key = raw_key;
        std::replace(key.begin(), key.end(), '_', '-');
        if (key == "id") continue;
        const bool process_key = std::find(kProcessOptions.begin(), kProcessOptions.end(), key) != kProcessOptions.end();
        if (device && !process_key)
            throw UsageError(where + ": \"" + raw_key +
                             "\" is not a device option (expected backend, gl-context, adapter, validation or binding)");
        if (!device && process_key)
            throw UsageError(where + ": \"" + raw_key + "\" is fixed for the whole process (give --" + key +
                             " on the command line, not in a job)");
        const std::string name = "--" + key;
        if (v.is_boolean()) {
            if (v.get<bool>()) words.push_back(name);
        } else if (v.is_string()) {
            words.insert(words.end(), {name, v.get<std::string>()});
        } else if (v.is_number()) {
            words.insert(words.end(), {name, number_text(v)});
        } else if (v.is_array() && !v.empty() && std::all_of(v.begin(), v.end(), [](const auto& e) { return e.is_number(); })) {
            std::string text;
            for (size_t i = 0; i < v.size(); ++i) text += (i ? (key == "size" ? "x" : ",") : "") + number_text(v[i]);
            words.insert(words.end(), {name, text});
        } else {
            throw UsageError(where + ": \"" + raw_key + "\": expected a string, a number, true/false or an array of numbers, got " +
                             v.dump());
        }
    }
    return words;
}

Options job_options(const std::vector<std::string>& words, const Options& defaults) {
    Options o = defaults;
    CommandLine cl("job", "");
    add_options(cl, o);
    std::vector<char*> argv{const_cast<char*>("job")};
    for (const auto& w : words) argv.push_back(const_cast<char*>(w.c_str()));
    cl.parse(int(argv.size()), argv.data());
    return o;
}

void read_jobs(const std::filesystem::path& file, const Options& defaults, std::vector<Job>& jobs, std::vector<BadLine>& bad) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error(file.string() + ": cannot read the job list");
    std::string line;
    for (size_t n = 1; std::getline(in, line); ++n) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const std::string where = file.string() + ":" + std::to_string(n);
        std::string id = "job-" + std::to_string(n);
        try {
            auto words = job_words(line, where, &id);
            if (std::find(words.begin(), words.end(), "--output") == words.end())
                words.insert(words.end(), {"--output", "out/" + id + ".png"});
            Options o;
            try {
                o = job_options(words, defaults);
            } catch (const UsageError& e) {
                throw UsageError(where + ": " + e.what());
            }
            jobs.push_back({render_request(o), id, where});  // the edge: Options go no further
        } catch (const UsageError& e) {
            bad.push_back({id, where, e.what()});
        }
    }
}

WarmRenderer::WarmRenderer(const rhi::DeviceDesc& device, CacheLimits limits, renderer::BindingPath binding)
    : models_(limits.scene_bytes), resident_(limits.scene_bytes), env_maps_(limits.environment_bytes), bakes_(limits.environment_bytes) {
    device_ = rhi::create_device(device);
    renderer_ = std::make_unique<renderer::Renderer>(*device_, binding);
    renderer_->set_ibl_cache(ibl_cache_dir(), [](const std::string& step) { std::fprintf(stderr, "[ibl bake] %s\n", step.c_str()); });
}

WarmRenderer::~WarmRenderer() = default;

std::shared_ptr<const scene::Scene> WarmRenderer::model(const SceneRequest& job, const std::string& key) {
    if (auto m = models_.get(key)) return m;
    SceneRequest no_env = job;
    no_env.environment = "none";  // the environment is added per job (load), the default one too
    auto m = std::make_shared<const scene::Scene>(load_scene(no_env));
    models_.put(key, m, scene_bytes(*m));
    return m;
}

std::shared_ptr<const scene::Environment> WarmRenderer::environment_map(const std::string& path, const std::string& key) {
    if (auto e = env_maps_.get(key)) return e;
    auto e = std::make_shared<const scene::Environment>(scene::load_environment(path));
    env_maps_.put(key, e, image_bytes(e->equirect));
    return e;
}

LoadedScene WarmRenderer::load(const SceneRequest& job) {
    const renderer::SceneOptions& so = job.options;
    // Everything load_scene applies to the model: the file, budget and variant, the added light
    // grid and the pose (two jobs that differ only in --lights or --time are two models).
    const std::string model_key = file_key(job.source) + "|" + std::to_string(job.memory_budget) + "|" + job.variant + "|" +
                                  std::to_string(job.lights) + "|" + std::to_string(job.animation) + "|" + number_text(job.animation_time);
    const bool file_env = !job.environment.empty() && job.environment != "none";
    // No job environment: a model with no lights gets the built-in neutral one, as hm_render
    // gives it (add_default_environment); its bake is cached like a file's, under its own key.
    const std::string env_file_key = file_env ? file_key(job.environment) : "";
    const std::string env_key = file_env                  ? env_file_key + "|" + ibl_key(so.ibl)
                                : job.environment.empty() ? "default|" + ibl_key(so.ibl)
                                                          : "";
    const std::string key = model_key + "|" + env_key + "|" + (so.bc5_normal_maps ? "bc5" : "") + "|" + number_text(so.max_anisotropy) +
                            (job.no_sky ? "|no-sky" : "");
    LoadedScene out{key, resident_.get(key), {}};
    if (!out.resident) {
        auto m = model(job, model_key);
        std::shared_ptr<const renderer::IblEnvironment> bake;
        scene::Scene s = *m;
        if (file_env) s.environment = *environment_map(job.environment, env_file_key);
        if (job.environment.empty()) add_default_environment(s);
        if (job.no_sky && s.environment) s.environment->visible = false;
        if (!env_key.empty()) bake = bakes_.get(env_key);
        out.resident = renderer_->upload_scene(s, so, bake);
        if (!env_key.empty() && !bake && out.resident->ibl)
            bakes_.put(env_key, out.resident->ibl,
                       texture_bytes(out.resident->ibl->cube.get()) + texture_bytes(out.resident->ibl->prefiltered.get()));
        resident_.put(key, out.resident, scene_bytes(s));
        warnings_[key] = s.warnings;
    }
    out.warnings = warnings_[key];
    return out;
}

Rendered WarmRenderer::render(const RenderRequest& job, bool want_hdr) {
    PendingRender p = submit(job, want_hdr);
    return finish(p);
}

Rendered WarmRenderer::render(const LoadedScene& s, const RenderRequest& job, bool want_hdr) {
    PendingRender p = submit(s, job, want_hdr);
    return finish(p);
}

PendingRender WarmRenderer::submit(const RenderRequest& job, bool want_hdr) {
    const auto t0 = Clock::now();
    const uint64_t hits = resident_.hits();
    LoadedScene s = load(job.scene);
    const double load_ms = ms_since(t0);
    PendingRender p = submit(s, job, want_hdr);
    p.out.scene_cached = resident_.hits() > hits;
    p.out.load_ms = load_ms;
    return p;
}

PendingRender WarmRenderer::submit(const LoadedScene& s, const RenderRequest& job, bool want_hdr) {
    PendingRender p;
    p.scene = s;
    Rendered& out = p.out;
    auto t = Clock::now();
    renderer_->use_scene(s.resident);
    out.upload_ms = ms_since(t);
    const renderer::RenderSettings& settings = job.settings;
    const scene::Scene& cpu = *s.resident->cpu;
    const renderer::CameraView cam = pick_camera(job, cpu);
    p.output = device_->create_texture({.format = rhi::Format::RGBA8_SRGB,
                                        .width = job.view.width,
                                        .height = job.view.height,
                                        .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                        .name = "output"});
    out.width = job.view.width;
    out.height = job.view.height;
    out.warnings = s.warnings;
    out.triangles = triangle_count(cpu);
    t = Clock::now();
    if (job.reference) {
        p.frame = render_reference(*renderer_, *job.reference, cam, settings, *p.output);
        p.frame.complete = true;
    } else {
        const uint32_t frames = std::max(1u, job.frames);
        for (uint32_t i = 0; i < frames; ++i) p.frame = renderer_->render(cam, settings, *p.output, i + 1 == frames);
    }
    out.render_ms = ms_since(t);
    // The HDR buffer and the reference's accumulation belong to the renderer, and the next job
    // replaces them: such a job is finished here.
    if (want_hdr || job.reference) {
        wait_for(p);
        t = Clock::now();
        if (want_hdr) {
            p.out.hdr_rgba = read_hdr_rgba(*device_, *renderer_);
            p.out.hdr_width = renderer_->hdr()->width();
            p.out.hdr_height = renderer_->hdr()->height();
        }
        p.out.readback_ms += ms_since(t);
    }
    return p;
}

void WarmRenderer::wait_for(PendingRender& p) {
    if (p.done) return;
    Rendered& out = p.out;
    auto t = Clock::now();
    renderer_->complete(p.frame);
    out.render_ms += ms_since(t);
    t = Clock::now();
    std::vector<std::byte> pixels = p.frame.pixels.empty() ? device_->read_texture(*p.output) : std::move(p.frame.pixels);
    out.frame = std::move(p.frame);
    out.rgba8.resize(pixels.size());
    std::memcpy(out.rgba8.data(), pixels.data(), pixels.size());
    out.readback_ms = ms_since(t);
    for (const auto& m : device_->take_messages()) out.warnings.push_back("validation: " + m.text);
    p.output.reset();
    p.done = true;
}

Rendered WarmRenderer::finish(PendingRender& p) {
    wait_for(p);
    return std::move(p.out);
}

std::string WarmRenderer::cache_summary() const {
    char buf[256];
    std::snprintf(buf, sizeof buf, "resident scenes %zu (%.1f MiB, %llu hits, %llu evicted), environment bakes %zu (%.1f MiB, %llu hits)",
                  resident_.size(), double(resident_.bytes()) / (1 << 20), (unsigned long long)resident_.hits(),
                  (unsigned long long)resident_.evictions(), bakes_.size(), double(bakes_.bytes()) / (1 << 20),
                  (unsigned long long)bakes_.hits());
    return buf;
}

renderer::FrameResult render_reference(renderer::Renderer& r, const ReferenceRequest& opt, const renderer::CameraView& cam,
                                       const renderer::RenderSettings& settings, const rhi::Texture& output) {
    using clock = std::chrono::steady_clock;
    renderer::ReferenceSettings ref = opt.settings;
    ref.ao_radius = settings.ao.radius;
    const auto start = clock::now();
    uint32_t done = 0, batch = 1;
    uint64_t rays = 0;
    renderer::FrameResult last;
    std::vector<rhi::TimerResult> timers;
    // Per batch (one render_reference call, one or more dispatches): samples, path_trace GPU
    // time and rays, so the rate of the batches after the first (the shader's steady pace) is
    // told apart from whatever a first dispatch pays inside its timer (a driver's deferred
    // compile or JIT, issue 34).
    struct Batch {
        uint32_t samples;
        double gpu_ms;
        uint64_t rays;
    };
    std::vector<Batch> batches;
    while (done < opt.spp) {
        ref.samples = std::min(batch, opt.spp - done);
        const auto t0 = clock::now();
        last = r.render_reference(cam, settings, ref, output);
        uint64_t batch_rays = 0;
        if (opt.report_rate) batch_rays = r.reference_rays();
        rays += batch_rays;
        const double batch_s = std::chrono::duration<double>(clock::now() - t0).count();
        done += ref.samples;
        double batch_gpu_ms = 0;
        for (const auto& t : last.timers)
            if (t.name == "path_trace") batch_gpu_ms += t.ms;
        batches.push_back({ref.samples, batch_gpu_ms, batch_rays});
        for (const auto& t : last.timers) {
            auto it = std::find_if(timers.begin(), timers.end(), [&](const rhi::TimerResult& x) { return x.name == t.name; });
            if (it == timers.end())
                timers.push_back(t);
            else
                it->ms += t.ms;
        }
        const double elapsed = std::chrono::duration<double>(clock::now() - start).count();
        std::fprintf(stderr, "[reference] %u/%u samples per pixel, %.1f s\n", done, opt.spp, elapsed);
        if (opt.time_limit_s > 0 && elapsed >= opt.time_limit_s) break;
        // Aim at about 0.5 s per batch, never past the time limit.
        const double per_sample = batch_s / ref.samples;
        double target = 0.5;
        if (opt.time_limit_s > 0) target = std::min(target, opt.time_limit_s - elapsed);
        batch = std::clamp(uint32_t(target / std::max(per_sample, 1e-6)), 1u, 256u);
    }
    const double seconds = std::chrono::duration<double>(clock::now() - start).count();
    const auto noise = r.reference_noise();
    const auto info = r.reference_info();
    std::printf("reference: %s, %u samples per pixel in %.2f s, BVH of %llu triangles (%llu nodes, depth %u) built in %.1f ms, %.1f MiB\n",
                renderer::to_string(ref.view), noise.samples, seconds, (unsigned long long)info.triangles,
                (unsigned long long)info.bvh_nodes, info.bvh_depth, info.bvh_build_ms, double(info.gpu_bytes) / (1 << 20));
    if (!info.note.empty()) std::fprintf(stderr, "hm_render: note: %s\n", info.note.c_str());
    std::printf(
        "reference noise: mean luminance %.5g, standard error %.3g (%.2f %%), 99th percentile %.3g, %llu non-finite samples dropped\n",
        noise.mean_luminance, noise.mean_std_error, 100.0 * noise.relative_std_error, noise.p99_std_error,
        (unsigned long long)noise.rejected);
    if (opt.report_rate) {
        double gpu_ms = 0;
        for (const auto& t : timers)
            if (t.name == "path_trace") gpu_ms += t.ms;
        const double pixels = double(output.width()) * output.height();
        std::printf("reference rate: %.3g samples/s, %.3g rays/s (over the GPU time of path_trace; %llu rays)\n",
                    pixels * done / (gpu_ms * 1e-3), double(rays) / (gpu_ms * 1e-3), (unsigned long long)rays);
        std::string per_batch;
        for (const Batch& b : batches) {
            char item[96];
            std::snprintf(item, sizeof item, "%s%u spp %.3f ms %.3g rays/s", per_batch.empty() ? "" : ", ", b.samples, b.gpu_ms,
                          b.gpu_ms > 0 ? double(b.rays) / (b.gpu_ms * 1e-3) : 0.0);
            per_batch += item;
        }
        std::printf("reference batches (path_trace GPU time each): %s\n", per_batch.c_str());
        if (batches.size() > 1) {
            double later_ms = 0;
            uint64_t later_rays = 0;
            uint32_t later_samples = 0;
            for (size_t i = 1; i < batches.size(); ++i) {
                later_ms += batches[i].gpu_ms;
                later_rays += batches[i].rays;
                later_samples += batches[i].samples;
            }
            std::printf(
                "reference rate after the first batch: %.3g samples/s, %.3g rays/s (%u samples, %llu rays in %.3f ms; the first "
                "batch, %u spp, took %.3f ms)\n",
                pixels * later_samples / (later_ms * 1e-3), double(later_rays) / (later_ms * 1e-3), later_samples,
                (unsigned long long)later_rays, later_ms, batches[0].samples, batches[0].gpu_ms);
        }
    }
    last.timers = timers;
    return last;
}

std::string fnv1a64(const std::vector<uint8_t>& bytes) {
    const uint64_t h = rhi::fnv1a64(std::as_bytes(std::span(bytes)));
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
    return buf;
}

std::string JobRecord::to_json() const {
    nlohmann::ordered_json j;
    j["id"] = id;
    j["where"] = where;
    j["status"] = status;
    j["scene"] = scene;
    if (width) j["size"] = {width, height};
    if (!error.empty()) j["error"] = error;
    j["warnings"] = warnings;
    j["outputs"] = nlohmann::ordered_json::array();
    for (const auto& o : outputs) j["outputs"].push_back({{"path", o.path}, {"bytes", o.bytes}, {"fnv1a64", o.fnv1a64}});
    j["scene_cached"] = scene_cached;
    const auto r = [](double v) { return std::round(v * 1000.0) / 1000.0; };
    j["ms"] = {{"load", r(load_ms)},         {"upload", r(upload_ms)}, {"render", r(render_ms)},
               {"readback", r(readback_ms)}, {"write", r(write_ms)},   {"total", r(total_ms)}};
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

namespace {

// The record's fields that come from the rendered image.
void fill_record(const Rendered& img, JobRecord& rec) {
    rec.width = img.width;
    rec.height = img.height;
    rec.load_ms = img.load_ms;
    rec.upload_ms = img.upload_ms;
    rec.render_ms = img.render_ms;
    rec.readback_ms = img.readback_ms;
    rec.scene_cached = img.scene_cached;
    rec.warnings = img.warnings;
}

JobRecord new_record(const Job& job) {
    JobRecord rec;
    rec.id = job.id;
    rec.where = job.where;
    rec.scene = job.request.scene.source;
    return rec;
}

}  // namespace

void write_job(const RenderRequest& o, const Rendered& img, JobRecord& rec) {
    const auto t_write = Clock::now();
    try {
        // Every output or none (atomic_output.h): encoded first, then written and renamed.
        std::vector<OutputFile> files{{o.output, encode_png(img.rgba8.data(), img.width, img.height)}};
        if (!o.exr_output.empty()) files.push_back({o.exr_output, encode_exr(img.hdr_rgba.data(), img.hdr_width, img.hdr_height)});
        write_outputs(files);
        for (const auto& f : files) rec.outputs.push_back({f.path.string(), f.bytes.size(), fnv1a64(f.bytes)});
    } catch (const std::exception& e) {
        rec.status = "failed";
        rec.error = e.what();
    }
    rec.write_ms = ms_since(t_write);
}

JobRecord run_job(WarmRenderer& warm, const Job& job) {
    const auto t0 = Clock::now();
    JobRecord rec = new_record(job);
    try {
        const Rendered img = warm.render(job.request, !job.request.exr_output.empty());
        fill_record(img, rec);
        write_job(job.request, img, rec);
    } catch (const std::exception& e) {
        rec.status = "failed";
        rec.error = e.what();
    }
    rec.total_ms = ms_since(t0);
    return rec;
}

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) {
    g_stop_signal = sig;
    std::signal(sig, SIG_DFL);  // a second one ends the process at once
}

// SIGINT and SIGTERM set g_stop_signal while a batch runs; the previous handlers come back after.
class StopSignals {
public:
    StopSignals() {
        g_stop_signal = 0;
        int_ = std::signal(SIGINT, on_stop_signal);
        if (int_ == SIG_IGN) std::signal(SIGINT, SIG_IGN);  // started ignoring it (a background job): keep so
        term_ = std::signal(SIGTERM, on_stop_signal);
    }
    ~StopSignals() {
        std::signal(SIGINT, int_);
        std::signal(SIGTERM, term_);
    }
    int caught() const { return g_stop_signal; }

private:
    void (*int_)(int) = SIG_DFL;
    void (*term_)(int) = SIG_DFL;
};

}  // namespace

int run_batch(const std::filesystem::path& jobs_file, const std::filesystem::path& manifest, const Options& process,
              const BatchOptions& batch) {
    std::vector<Job> jobs;
    std::vector<BadLine> bad;
    read_jobs(jobs_file, process, jobs, bad);
    const size_t total = jobs.size() + bad.size();
    if (total == 0) throw std::runtime_error(jobs_file.string() + ": no jobs in the file");
    if (!manifest.parent_path().empty()) std::filesystem::create_directories(manifest.parent_path());
    std::ofstream out(manifest, std::ios::trunc);
    if (!out) throw std::runtime_error(manifest.string() + ": cannot write the manifest");
    // Records are appended and flushed as each job ends: a manifest of a batch cut short
    // still holds every job that finished.
    const auto emit = [&](const JobRecord& rec) {
        out << rec.to_json() << '\n';
        out.flush();
        if (!out) throw std::runtime_error(manifest.string() + ": writing the manifest failed");
    };
    size_t done = 0, failed = 0;
    for (const auto& b : bad) {
        JobRecord rec;
        rec.id = b.id;
        rec.where = b.where;
        rec.status = "invalid";
        rec.error = b.error;
        emit(rec);
        ++done;
        ++failed;
        std::fprintf(stderr, "[%zu/%zu] %s: invalid job: %s\n", done, total, b.id.c_str(), b.error.c_str());
    }
    const auto t0 = Clock::now();
    WarmRenderer warm(device_desc(process), batch.limits, process.binding);
    print_device(warm.device());
    for (const auto& note : warm.device().info().driver_notes) std::fprintf(stderr, "hm_render: note: %s\n", note.c_str());
    const double device_ms = ms_since(t0);
    const auto t_jobs = Clock::now();
    const auto report = [&](const Job& job, const JobRecord& rec) {
        emit(rec);
        ++done;
        if (rec.status == "ok") {
            std::fprintf(stderr, "[%zu/%zu] %s: ok in %.1f ms (render %.1f ms%s) -> %s\n", done, total, job.id.c_str(), rec.total_ms,
                         rec.render_ms, rec.scene_cached ? ", scene warm" : "", rec.outputs.front().path.c_str());
            for (const auto& w : rec.warnings) std::fprintf(stderr, "  warning: %s\n", w.c_str());
        } else {
            ++failed;
            std::fprintf(stderr, "[%zu/%zu] %s (%s): failed: %s\n", done, total, job.id.c_str(), job.where.c_str(), rec.error.c_str());
        }
    };
    // A pipeline of three stages, one job in each: the job being recorded and submitted (this
    // loop), the job submitted before it (`gpu`: its frames run meanwhile), and the job before
    // that being encoded and written (`writing`, on a writer thread). Records are emitted in
    // the list's order. A job's total is the sum of its own parts (load, upload, its frames'
    // recording and the wait for them, readback, write): with overlap those parts of
    // neighbouring jobs run at the same time, so the totals add up to more than the wall time.
    struct Submitted {
        const Job* job;
        JobRecord rec;
        PendingRender pending;
    };
    std::optional<Submitted> gpu;
    struct Writing {
        const Job* job;
        std::future<JobRecord> rec;
    };
    std::optional<Writing> writing;
    const auto finish_write = [&] {
        if (!writing) return;
        Writing w = std::move(*writing);
        writing.reset();
        report(*w.job, w.rec.get());
    };
    const auto retire_gpu = [&] {
        if (!gpu) return;
        Submitted s = std::move(*gpu);
        gpu.reset();
        auto img = std::make_shared<Rendered>();
        try {
            *img = warm.finish(s.pending);
            fill_record(*img, s.rec);
        } catch (const std::exception& e) {
            s.rec.status = "failed";
            s.rec.error = e.what();
        }
        s.pending = {};
        finish_write();  // one write at a time, records in order
        if (s.rec.status != "ok") {
            report(*s.job, s.rec);
            return;
        }
        const Job* job = s.job;
        writing = Writing{job, std::async(std::launch::async, [job, img, rec = std::move(s.rec)]() mutable {
                              write_job(job->request, *img, rec);
                              rec.total_ms = rec.load_ms + rec.upload_ms + rec.render_ms + rec.readback_ms + rec.write_ms;
                              return rec;
                          })};
    };
    const StopSignals signals;
    size_t started = 0;
    for (const auto& job : jobs) {
        if (signals.caught()) break;
        ++started;
        Submitted s{&job, new_record(job), {}};
        const auto t_job = Clock::now();
        try {
            s.pending = warm.submit(job.request, !job.request.exr_output.empty());
        } catch (const std::exception& e) {
            s.rec.status = "failed";
            s.rec.error = e.what();
            s.rec.total_ms = ms_since(t_job);
            retire_gpu();
            finish_write();
            report(job, s.rec);
            continue;
        }
        retire_gpu();  // the job before: its frames ran while this one was recorded
        gpu = std::move(s);
        if (!batch.overlap) {
            retire_gpu();
            finish_write();
        }
    }
    retire_gpu();
    finish_write();
    const double jobs_ms = ms_since(t_jobs);
    if (signals.caught()) {
        std::fprintf(stderr, "batch: stopped by signal %d after %zu of %zu jobs (%zu succeeded); the rest did not start\n",
                     signals.caught(), started + bad.size(), total, done - failed);
        std::printf("manifest %s: %zu records\n", manifest.string().c_str(), done);
        return 130;
    }
    std::fprintf(stderr, "batch: %zu of %zu jobs succeeded; device %.1f ms, jobs %.1f ms (%.1f ms per job); %s\n", total - failed, total,
                 device_ms, jobs_ms, jobs.empty() ? 0.0 : jobs_ms / double(jobs.size()), warm.cache_summary().c_str());
    std::printf("manifest %s: %zu records\n", manifest.string().c_str(), total);
    return failed == 0 ? 0 : 1;
}

}  // namespace hm::frontend
