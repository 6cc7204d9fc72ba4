// Rendering many images in one process (issue 21): jobs are hm_render's options given as JSON
// objects (one a line in a .jsonl file), a WarmRenderer keeps the device, the pipelines, the
// loaded scenes and the environment bakes between them (caches bounded by size, least recently
// used evicted first), and run_batch renders a job list with one manifest record a job. The
// command line (hm_render --jobs), hm_parity and the Python module (python/) share it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hm/frontend/options.h"

#include "hm/renderer/renderer.h"
#include "hm/rhi/device.h"
#include "hm/scene/scene.h"

namespace hm::frontend {

// Options fixed for a whole process (the device): a job that names one is refused.
inline const std::vector<std::string> kProcessOptions = {"backend", "gl-context", "adapter", "validation", "help"};

// One job of a list: what it asks for (the process's options overlaid with the job's own, made a
// request where the line is read), its name in the manifest ("id", default "job-LINE"), and
// where it was read.
struct Job {
    RenderRequest request;
    std::string id;
    std::string where;  // "FILE:LINE"
};

// A job's JSON object as the words of a command line: each key is an option of hm_render
// without its "--" ('_' may stand for '-'); a string value is given as it is, a number as its
// shortest decimal text, true gives a flag (false leaves it out), [W, H] is a size. "id" names
// the job. Throws UsageError naming `where`, the key and the problem. `device`: the object holds
// the process's options (kProcessOptions) instead, and only those.
std::vector<std::string> job_words(const std::string& json_object, const std::string& where, std::string* id = nullptr,
                                   bool device = false);
// `defaults` with the job's words parsed over them (the same table as the command line).
Options job_options(const std::vector<std::string>& words, const Options& defaults);

// A job line that could not be read, kept so the batch renders the others and reports it.
struct BadLine {
    std::string id, where, error;
};
// Reads a JSONL job file: blank lines are skipped; every other line is one job. A malformed
// line (not one JSON object, an unknown option, a bad value, a process option) becomes a BadLine
// whose error starts "FILE:LINE: ". Throws when the file cannot be read.
void read_jobs(const std::filesystem::path& file, const Options& defaults, std::vector<Job>& jobs, std::vector<BadLine>& bad);

// How much each warm cache may hold (bytes, as estimated from the CPU-side data and the
// textures' sizes); the least recently used entries go first, the one in use never.
struct CacheLimits {
    uint64_t scene_bytes = uint64_t(1) << 30;          // loaded models and their device copies
    uint64_t environment_bytes = uint64_t(512) << 20;  // decoded environment maps and their bakes
};

// A byte-bounded least-recently-used map.
template <class V>
class SizedCache {
public:
    explicit SizedCache(uint64_t limit) : limit_(limit) {}
    std::shared_ptr<V> get(const std::string& key) {
        auto it = entries_.find(key);
        if (it == entries_.end()) {
            ++misses_;
            return nullptr;
        }
        ++hits_;
        it->second.used = ++clock_;
        return it->second.value;
    }
    void put(const std::string& key, std::shared_ptr<V> value, uint64_t bytes) {
        auto& e = entries_[key];
        bytes_ = bytes_ - e.bytes + bytes;
        e = {std::move(value), bytes, ++clock_};
        while (bytes_ > limit_ && entries_.size() > 1) {
            auto oldest = entries_.end();
            for (auto i = entries_.begin(); i != entries_.end(); ++i)
                if (i->first != key && (oldest == entries_.end() || i->second.used < oldest->second.used)) oldest = i;
            bytes_ -= oldest->second.bytes;
            entries_.erase(oldest);
            ++evictions_;
        }
    }
    uint64_t bytes() const { return bytes_; }
    size_t size() const { return entries_.size(); }
    uint64_t hits() const { return hits_; }
    uint64_t misses() const { return misses_; }
    uint64_t evictions() const { return evictions_; }

private:
    struct Entry {
        std::shared_ptr<V> value;
        uint64_t bytes = 0, used = 0;
    };
    std::map<std::string, Entry> entries_;
    uint64_t limit_, bytes_ = 0, clock_ = 0, hits_ = 0, misses_ = 0, evictions_ = 0;
};

// One rendered job: the display image (RGBA8, sRGB-encoded), the linear HDR buffer when asked
// for (RGBA floats), what the frame did, and where its time went.
struct Rendered {
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba8;
    std::vector<float> hdr_rgba;  // empty unless asked for
    uint32_t hdr_width = 0, hdr_height = 0;
    renderer::FrameResult frame;
    std::vector<std::string> warnings;  // the scene loader's, for this job's scene
    double load_ms = 0, upload_ms = 0, render_ms = 0, readback_ms = 0;
    bool scene_cached = false;  // the scene was resident from an earlier job
    uint64_t triangles = 0;
};

// A scene kept loaded for the Python module's handles: the same entry the caches hold.
struct LoadedScene {
    std::string key;
    std::shared_ptr<renderer::ResidentScene> resident;
    std::vector<std::string> warnings;
};

// A job whose frames were submitted and not yet read back (WarmRenderer::submit). It holds
// the job's scene and output texture, so neither goes while its frames run.
struct PendingRender {
    LoadedScene scene;
    std::unique_ptr<rhi::Texture> output;
    renderer::FrameResult frame;
    Rendered out;  // complete already when out.rgba8 is filled (HDR and reference jobs)
    bool done = false;
};

// A device, its renderer and the warm caches. Jobs must not name a process option (the device
// is the one given at construction).
class WarmRenderer {
public:
    explicit WarmRenderer(const rhi::DeviceDesc& device, CacheLimits limits = {});
    ~WarmRenderer();
    // Loads (or finds warm) the job's scene with its environment and scene options.
    LoadedScene load(const SceneRequest& scene);
    // Renders one job; throws on any failure of the job (the caches stay valid).
    Rendered render(const RenderRequest& job, bool want_hdr);
    Rendered render(const LoadedScene& scene, const RenderRequest& job, bool want_hdr);
    // render() in two halves, so a batch overlaps one job's readback, encoding and writing
    // with the next job's frames: submit() loads the scene and submits the job's frames (the
    // last one copies the output back) and returns without waiting (with frames_in_flight
    // above 1); finish() waits for them and delivers the image. Other jobs may be submitted
    // in between. A job that wants the HDR buffer, or the reference, is finished within
    // submit() (both read renderer state the next job replaces). render_ms counts this job's
    // own time: recording and submitting its frames plus the wait for them in finish().
    PendingRender submit(const RenderRequest& job, bool want_hdr);
    PendingRender submit(const LoadedScene& scene, const RenderRequest& job, bool want_hdr);
    Rendered finish(PendingRender& pending);
    rhi::Device& device() { return *device_; }
    renderer::Renderer& renderer() { return *renderer_; }
    std::string cache_summary() const;

private:
    // The job's scene, posed and without environment, from the model cache under `key` (file,
    // memory budget, variant, light grid and pose: load() makes it once per job).
    std::shared_ptr<const scene::Scene> model(const SceneRequest& scene, const std::string& key);
    void wait_for(PendingRender& pending);  // fills pending.out, sets done
    std::shared_ptr<const scene::Environment> environment_map(const std::string& path, const std::string& key);  // key: file_key(path)
    std::unique_ptr<rhi::Device> device_;
    std::unique_ptr<renderer::Renderer> renderer_;
    SizedCache<const scene::Scene> models_;
    SizedCache<renderer::ResidentScene> resident_;
    SizedCache<const scene::Environment> env_maps_;
    SizedCache<const renderer::IblEnvironment> bakes_;
    std::map<std::string, std::vector<std::string>> warnings_;  // by model key
};

// The path-traced reference (--reference path): batches of samples sized to about half a second
// each, progress on stderr, until --spp samples or --time-limit seconds; prints its noise.
renderer::FrameResult render_reference(renderer::Renderer& r, const ReferenceRequest& ref, const renderer::CameraView& cam,
                                       const renderer::RenderSettings& settings, const rhi::Texture& output);

// A job's record in the manifest: one JSON object a line.
struct JobRecord {
    std::string id, where, status = "ok";  // "ok", "failed", "invalid"
    std::string scene, error;
    std::vector<std::string> warnings;
    struct Output {
        std::string path;
        uint64_t bytes = 0;
        std::string fnv1a64;  // of the file's bytes, 16 hex digits
    };
    std::vector<Output> outputs;
    double load_ms = 0, upload_ms = 0, render_ms = 0, readback_ms = 0, write_ms = 0, total_ms = 0;
    bool scene_cached = false;
    uint32_t width = 0, height = 0;
    std::string to_json() const;
};

// Renders one job and writes its outputs (every output or none, atomic_output.h); never
// throws for the job's own failure, which goes into the record.
JobRecord run_job(WarmRenderer& warm, const Job& job);
// The second half of run_job, on its own (run_batch runs it on a writer thread): encodes the
// image (PNG, EXR when asked for), writes every output or none, fills rec's outputs and
// write_ms, or its error. Touches no device.
void write_job(const RenderRequest& job, const Rendered& img, JobRecord& rec);

// How run_batch runs the list. overlap: job N's wait, readback, encoding and writing run while
// job N+1 is recorded and rendered (a writer thread, one job at a time); the images and the
// manifest's order are the same either way.
struct BatchOptions {
    CacheLimits limits;
    bool overlap = true;
};

// FNV-1a 64 of `bytes` as 16 hex digits (the manifest's checksum).
std::string fnv1a64(const std::vector<uint8_t>& bytes);

// hm_render --jobs: reads the list, renders it on one device (`process` holds the device
// options and the defaults of every job), appends each record to `manifest` as it finishes,
// reports progress on stderr. Returns 0 when every job succeeded, 1 otherwise. SIGINT or
// SIGTERM stops it between jobs: no new job starts, the jobs already started finish and are
// written (every output or none) and recorded, and it returns 130 (a second signal kills at
// once, as usual; atomic_output.h still leaves no partial target then).
int run_batch(const std::filesystem::path& jobs_file, const std::filesystem::path& manifest, const Options& process,
              const BatchOptions& batch = {});

}  // namespace hm::frontend
