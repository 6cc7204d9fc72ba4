// Renderer (renderer.h): a facade over the renderer's jobs, each in its own class and file over
// one FrameContext (frame_context.h: the device, shaders, layouts, passes, pool and per-frame
// data): SceneResidency (scene_residency.h), RasterFrame (raster_frame.h) and ReferenceRenderer
// (reference_renderer.h).
#include "hm/renderer/renderer.h"

#include <algorithm>
#include <chrono>

#include "hm/renderer/test_access.h"

#include "frame_context.h"
#include "probe_volume.h"
#include "raster_frame.h"
#include "reference_renderer.h"
#include "scene_residency.h"

namespace hm::renderer {

Renderer::Renderer(rhi::Device& device, BindingPath binding)
    : frame_(std::make_unique<FrameContext>(device, binding)),
      scenes_(std::make_unique<SceneResidency>(*frame_)),
      raster_(std::make_unique<RasterFrame>(*frame_, *scenes_)),
      reference_(std::make_unique<ReferenceRenderer>(*frame_, *scenes_)),
      probes_(std::make_unique<ProbeVolume>(*frame_, *scenes_, *reference_)) {}

Renderer::~Renderer() { frame_->device.wait_idle(); }

void Renderer::set_scene(const scene::Scene& s, const SceneOptions& options) { use_scene(upload_scene(s, options)); }
void Renderer::set_scene(scene::Scene&& s, const SceneOptions& options) { use_scene(upload_scene(std::move(s), options)); }

std::shared_ptr<ResidentScene> Renderer::upload_scene(const scene::Scene& s, const SceneOptions& options,
                                                      std::shared_ptr<const IblEnvironment> environment) {
    return scenes_->upload(scene::Scene(s), options, std::move(environment));
}

std::shared_ptr<ResidentScene> Renderer::upload_scene(scene::Scene&& s, const SceneOptions& options,
                                                      std::shared_ptr<const IblEnvironment> environment) {
    return scenes_->upload(std::move(s), options, std::move(environment));
}

void Renderer::use_scene(std::shared_ptr<ResidentScene> s) {
    if (scenes_->use(std::move(s))) reference_->scene_changed();
}

void Renderer::update_pose(const scene::Scene& posed) { scenes_->update_pose(posed); }

const GpuScene* Renderer::gpu_scene() const {
    const ResidentScene* r = scenes_->current();
    return r ? r->gpu.get() : nullptr;
}

const scene::Scene* Renderer::scene() const {
    const ResidentScene* r = scenes_->current();
    return r ? r->cpu.get() : nullptr;
}

FrameResult Renderer::render(const CameraView& camera, const RenderSettings& settings, const rhi::Texture& output, bool read_output) {
    const auto cpu_start = std::chrono::steady_clock::now();
    // The probe grid first: its bake runs the path tracer, whose BVH and accumulation then go
    // with the reference's, which exist only while it is the view.
    frame_->probe_grid = probes_->prepare(camera, settings);
    if (reference_->allocated()) reference_->release();
    return raster_->render(cpu_start, camera, settings, output, read_output);
}

void Renderer::complete(FrameResult& frame, std::chrono::milliseconds timeout) { frame_->complete(frame, timeout); }

FrameResult Renderer::render_reference(const CameraView& camera, const RenderSettings& settings, const ReferenceSettings& ref,
                                       const rhi::Texture& output) {
    return reference_->render(camera, settings, ref, output);
}

uint32_t Renderer::reference_samples() const { return reference_->samples(); }
ReferenceNoise Renderer::reference_noise() { return reference_->noise(); }
ReferenceInfo Renderer::reference_info() const { return reference_->info(); }
uint64_t Renderer::reference_rays() { return reference_->rays(); }
uint32_t Renderer::reference_dispatch_limit() const { return reference_->dispatch_limit(); }
bool Renderer::reference_allocated() const { return reference_->allocated(); }
void Renderer::release_reference() { reference_->release(); }
void Renderer::reset_reference() { reference_->reset(); }

std::vector<std::pair<std::string, uint32_t>> Renderer::gpu_cull_counts() { return frame_->gpu_cull_counts(scenes_->current()); }

bool Renderer::bindless() const { return frame_->bindless; }
const std::string& Renderer::binding_reason() const { return frame_->binding_reason; }
ProbeInfo Renderer::probe_info() const { return probes_->info(); }
const rhi::Texture* Renderer::hdr() const { return frame_->pool.find("hdr"); }
std::vector<std::string> Renderer::allocated_targets() const { return frame_->pool.names(); }
std::vector<std::string> Renderer::reload_shaders(const std::filesystem::path& source_dir) { return frame_->reload_shaders(source_dir); }
rhi::Device& Renderer::device() { return frame_->device; }
void Renderer::set_ibl_cache(std::filesystem::path dir, ProgressFn progress) {
    scenes_->set_ibl_cache(std::move(dir), std::move(progress));
}
const IblEnvironment* Renderer::environment() const { return scenes_->environment(); }
const rhi::Texture* Renderer::brdf_lut() const { return frame_->brdf_lut.get(); }

void TestAccess::force_passes(Renderer& renderer, std::set<std::string> names) {
    renderer.frame_->graph_hook = [names = std::move(names)](FrameGraph& graph) {
        for (const auto& n : names) force_pass(graph, n);
    };
}

void TestAccess::set_gpu_cull_capacity(Renderer& renderer, uint32_t slots) { renderer.frame_->gpu_cull_capacity = slots; }

uint64_t TestAccess::gpu_culler_bytes(const Renderer& renderer) {
    const ResidentScene* r = renderer.scenes_->current();
    return r && r->culler ? r->culler->bytes() : 0;
}

uint32_t TestAccess::max_target_samples(const Renderer& renderer) {
    uint32_t most = 1;
    const TexturePool& pool = renderer.frame_->pool;
    for (const auto& n : pool.names()) most = std::max(most, pool.find(n)->desc().samples);
    return most;
}

}  // namespace hm::renderer
