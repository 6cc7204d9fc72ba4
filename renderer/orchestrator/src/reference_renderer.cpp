// ReferenceRenderer (reference_renderer.h): the path-traced reference's frames.
#include "reference_renderer.h"

#include <chrono>
#include <cstring>

#include "hm/scene/animation.h"

#include "frame_context.h"
#include "scene_residency.h"

namespace hm::renderer {

FrameResult ReferenceRenderer::render(const CameraView& camera, const RenderSettings& settings, const ReferenceSettings& ref,
                                      const rhi::Texture& output) {
    const auto cpu_start = std::chrono::steady_clock::now();
    ResidentScene& scene = scenes_.require("Renderer::render");
    const FrameInputs in = frame_.frame_inputs(scene, scenes_.environment_generation(), camera, settings, output, true);
    frame_.passes->path_trace.prepare(traced_scene(scene), scene.ibl ? scene.ibl->cube.get() : nullptr, scenes_.scene_generation());
    // Restart the accumulation whenever anything the estimate depends on changed.
    Key key{};
    key.view = camera.view;
    key.projection = camera.projection;
    key.position = camera.position;
    key.size = glm::uvec2(in.width, in.height);
    key.mode = glm::uvec4(uint32_t(ref.view) | uint32_t(ref.pixel) << 8, ref.max_bounces, ref.seed, settings.multiscatter ? 1u : 0u);
    key.params = glm::vec4(ref.ao_radius, settings.env_rotation, settings.env_intensity, camera.znear);
    key.ambient = glm::vec4(settings.ambient, 0.0f);
    key.background = settings.background;
    key.lut = glm::uvec2(settings.ibl.lut_size, settings.ibl.lut_samples);
    key.probe_dims = glm::uvec4(ref.probes.dims[0], ref.probes.dims[1], ref.probes.dims[2], 0u);
    key.probe_origin = glm::vec4(ref.probes.origin[0], ref.probes.origin[1], ref.probes.origin[2], 0.0f);
    key.probe_step = glm::vec4(ref.probes.step[0], ref.probes.step[1], ref.probes.step[2], 0.0f);
    const bool restart = frame_.passes->path_trace.samples() == 0 || std::memcmp(&key, &key_, sizeof(key)) != 0;
    key_ = key;

    // One graph per dispatch until every pixel holds the new samples (PathTracePass::advance:
    // a dispatch adds at most chunk() samples per pixel); the timers of every dispatch add up.
    frame_.passes->path_trace.begin(ref, restart);
    frame_.write_globals(scene, in, in.environment ? kFeatureIbl : 0u);
    FrameResult result;
    for (bool done = false; !done;) {
        FrameGraph graph(frame_.pool);
        const FgTexture out = graph.import("output", output);
        const auto trace = frame_.passes->path_trace.add(graph, in, ref);
        graph.mark_output(frame_.passes->tonemap.add(graph, in, trace->hdr, out, output.desc().format)->output);
        if (frame_.graph_hook) frame_.graph_hook(graph);
        graph.compile();
        FrameResult step = frame_.execute(graph, cpu_start, true);
        done = frame_.passes->path_trace.advance();
        if (result.passes.empty()) {
            result = std::move(step);
            continue;
        }
        for (const rhi::TimerResult& t : step.timers)
            for (rhi::TimerResult& sum : result.timers)
                if (sum.name == t.name) sum.ms += t.ms;
        result.passes = std::move(step.passes);
        result.cpu_submit_ms = step.cpu_submit_ms;
    }
    return result;
}

uint32_t ReferenceRenderer::samples() const { return frame_.passes->path_trace.samples(); }
ReferenceNoise ReferenceRenderer::noise() { return frame_.passes->path_trace.noise(); }
std::vector<std::vector<float>> ReferenceRenderer::sums() { return frame_.passes->path_trace.read_sums(); }
ReferenceInfo ReferenceRenderer::info() const { return frame_.passes->path_trace.info(); }
uint64_t ReferenceRenderer::rays() { return frame_.passes->path_trace.last_rays(); }
uint32_t ReferenceRenderer::dispatch_limit() const { return frame_.passes->path_trace.chunk(); }
bool ReferenceRenderer::allocated() const { return frame_.passes->path_trace.prepared(); }
void ReferenceRenderer::reset() { frame_.passes->path_trace.restart(); }
void ReferenceRenderer::release() {
    frame_.device.wait_idle();
    frame_.passes->path_trace.release();
    traced_.reset();
}
void ReferenceRenderer::scene_changed() { frame_.passes->path_trace.release(); }

// The path tracer's BVH is built on the CPU, so it takes the CPU pose (scene::deform_instances)
// of a scene that the raster passes pose themselves: the same equations as the skinning pass,
// computed only when the reference is the view and the pose changed (docs/animation.md).
const scene::Scene& ReferenceRenderer::traced_scene(ResidentScene& scene) {
    if (!scene.gpu->deformation()) return *scene.cpu;
    if (!traced_ || traced_generation_ != scenes_.scene_generation()) {
        traced_ = std::make_unique<scene::Scene>(*scene.cpu);
        scene::deform_instances(*traced_);
        traced_generation_ = scenes_.scene_generation();
    }
    return *traced_;
}

}  // namespace hm::renderer
