// What every pass is given: the device, the shader library, the shared bind group layouts,
// and the frame's inputs. Passes include only this and the RHI; never a backend, never each other.
#pragma once

#include <array>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hm/renderer/camera.h"
#include "hm/renderer/frame_graph.h"
#include "hm/renderer/gpu_cull.h"
#include "hm/renderer/gpu_scene.h"
#include "hm/renderer/settings.h"
#include "hm/renderer/shader_library.h"
#include "hm/rhi/device.h"

namespace hm::renderer {

struct Layouts {
    std::unique_ptr<rhi::BindGroupLayout> frame;           // set 0: GlobalUBO, instances, materials
    std::unique_ptr<rhi::BindGroupLayout> material;        // set 1: five material textures
    std::unique_ptr<rhi::BindGroupLayout> forward_inputs;  // set 2: shadow map
    std::unique_ptr<rhi::BindGroupLayout> tonemap_inputs;  // set 2: HDR colour
    std::unique_ptr<rhi::BindGroupLayout> skybox_inputs;   // set 2: environment cube
};

struct PassServices {
    rhi::Device& device;
    ShaderLibrary& shaders;
    const Layouts& layouts;
};

// One light's layers of the punctual shadow map this frame (FrameContext::frame_inputs picks them).
struct PunctualShadowSlot {
    uint32_t light = 0;        // index into scene.punctual_lights
    uint32_t first_layer = 0;  // spot: one layer; point: six, +X -X +Y -Y +Z -Z
    uint32_t layers = 1;
};

// The instances each view draws this frame (culling.h, RenderSettings::cull_views). Culled on
// the GPU (RenderSettings::culling), each view is one of gpu's views: the instance-cull pass
// records gpu->record(gpu_volumes) first in the frame, and every view's ViewDraws names its
// records (the camera is view 0, then the cascades, then the punctual layers).
struct FrameDraws {
    ViewDraws camera;                 // the depth prepass and the opaque forward pass
    std::vector<ViewDraws> cascades;  // per shadow cascade
    std::vector<ViewDraws> punctual;  // per punctual shadow layer
    ViewDraws all;                    // every instance (a layer no light gave a volume: a pass forced on)
    const ViewDraws& cascade(uint32_t c) const { return c < cascades.size() ? cascades[c] : all; }
    const ViewDraws& punctual_layer(uint32_t l) const { return l < punctual.size() ? punctual[l] : all; }
    GpuCuller* gpu = nullptr;  // null: culled on the CPU
    std::vector<CullVolume> gpu_volumes;
    std::string path;  // why this path ("GPU: 10^6 instances >= kGpuCullThreshold", "CPU: ...")
};
// "1200 of 10^6" style counts of views, for the passes' reasons (--explain-passes).
std::string draw_counts(const std::vector<ViewDraws>& views, uint64_t total);

struct FrameInputs {
    const GpuScene* scene = nullptr;
    const scene::Scene* cpu_scene = nullptr;
    const rhi::BindGroup* frame_group = nullptr;
    const rhi::Texture* environment = nullptr;  // cubemap, or null
    bool environment_visible = true;            // false: it lights the scene, the camera sees the background
    const rhi::Texture* prefiltered = nullptr;  // GGX-prefiltered cube (with environment)
    const rhi::Texture* brdf_lut = nullptr;     // split-sum LUT (with environment)
    // Generations (TexturePool::new_generation) to import them with: renewed whenever the
    // renderer replaces them (a new scene, a re-baked LUT).
    uint64_t environment_generation = 0;  // environment and prefiltered
    uint64_t lut_generation = 0;
    RenderSettings settings;
    CameraView camera;
    uint32_t width = 0, height = 0;
    int shadow_light = -1;  // index of the shadow-casting directional light, -1 = none
    // Punctual lights that get shadow-map layers this frame, and why the others do not.
    std::vector<PunctualShadowSlot> punctual_shadows;
    uint32_t punctual_shadow_layers = 0;   // layers used (sum over punctual_shadows)
    uint32_t punctual_shadow_visible = 0;  // lights whose range reaches a visible receiver
    std::array<glm::mat4, kMaxPunctualShadowLayers> punctual_shadow_vp{};
    std::shared_ptr<const FrameDraws> draws;  // set with the scene (FrameContext::frame_inputs)
    // The irradiance probe grid the forward pass lights its diffuse ambient with
    // (RenderSettings::probes; ProbeVolume bakes it), or null.
    const rhi::Buffer* probes = nullptr;
};

// A render target of the frame's size: single-sample and sampled later when samples == 1, else
// multisampled and only rendered to (its resolve is what later passes sample).
rhi::TextureDesc frame_target(const FrameInputs& in, rhi::Format format, uint32_t samples);

// Nearest filtering, clamped to the edge: the sampler of every screen-space input.
rhi::SamplerDesc nearest_clamp(std::string name);

// The vertex layout of scene::Vertex (72 bytes), shared by every geometry pipeline.
void set_scene_vertex_layout(rhi::GraphicsPipelineDesc& desc);

// Topology, cull mode and winding of a batch: double-sided draws both faces; mirrored instances
// (negative determinant) flip the front face. glTF front faces are counter-clockwise. Points
// and lines are one pixel (the scene vertex shaders write gl_PointSize = 1) and never culled.
rhi::Topology batch_topology(const DrawBatch& batch);
void set_batch_raster_state(rhi::GraphicsPipelineDesc& desc, const DrawBatch& batch);

// Records every draw of the batches for which `pick` is true, the one loop over draw batches
// of every geometry pass. Sets the batch's pipeline when it differs from the last one and then
// calls `on_pipeline` (the pass binds its other groups and pushes its constants there, since
// both belong to the pipeline's layout); binds the batch's material group at `material_set`
// when it differs from the one bound (or not at all when material_set < 0). pipeline_for is
// called only for picked batches, so a pipeline no batch needs is never built. `batch_group`
// (optional) names a group a batch needs at set 3 beyond its material group (the forward
// pass's extension textures), or null for none.
//
// Culled on the GPU, consecutive batches that share the pipeline and every group have
// consecutive records in the culler's argument buffer, so they are one multi-draw: the CPU
// records one call where it recorded one per batch. With bindless materials (one group for
// every material) a scene of many meshes of one pipeline is one call per view.
struct NoBatchGroup {
    const rhi::BindGroup* operator()(const DrawBatch&) const { return nullptr; }
};
inline constexpr uint32_t kBatchGroupSet = 3;
// `view`: the draws of one view (FrameDraws); a batch with none there is skipped.
template <class Pick, class PipelineFor, class OnPipeline, class BatchGroup = NoBatchGroup>
void draw_batches(rhi::CommandList& cmd, const GpuScene& scene, const ViewDraws& view, int material_set, Pick pick,
                  PipelineFor pipeline_for, OnPipeline on_pipeline, BatchGroup batch_group = {}) {
    const rhi::Pipeline* bound = nullptr;
    const rhi::BindGroup* bound_material = nullptr;
    const rhi::BindGroup* bound_extra = nullptr;
    // The GPU path's pending multi-draw: records [offset, offset + count * stride) of args().
    uint64_t run_offset = 0;
    uint32_t run_records = 0;
    const auto flush = [&] {
        // Culled clusters are records of zero instances: fixed slots, so the records keep the
        // CPU path's order (and the count form is not needed).
        if (run_records) cmd.draw_indexed_indirect(view.gpu->args(), run_offset, run_records);
        run_records = 0;
    };
    for (size_t b = 0; b < scene.batches().size(); ++b) {
        const DrawBatch& batch = scene.batches()[b];
        if (!pick(batch) || (view.gpu ? view.gpu->records(b) == 0 : view.batches[b].empty())) continue;
        const rhi::Pipeline& p = pipeline_for(batch);
        const rhi::BindGroup* material = material_set >= 0 ? &scene.material_group(batch.material) : nullptr;
        const rhi::BindGroup* extra = batch_group(batch);
        const bool same_state = &p == bound && material == bound_material && extra == bound_extra;
        if (view.gpu) {
            const uint64_t offset = view.gpu->args_offset(view.gpu_view, b);
            if (same_state && run_records && offset == run_offset + uint64_t(run_records) * sizeof(rhi::DrawIndexedIndirectArgs)) {
                run_records += view.gpu->records(b);
                continue;
            }
            flush();
            run_offset = offset;
            run_records = view.gpu->records(b);
        }
        if (&p != bound) {
            cmd.set_pipeline(p);
            on_pipeline();
            bound = &p;
            bound_material = bound_extra = nullptr;  // bound again below, as before a pipeline change
        }
        if (material && material != bound_material) cmd.set_bind_group(uint32_t(material_set), *material);
        if (extra && extra != bound_extra) cmd.set_bind_group(kBatchGroupSet, *extra);
        bound_material = material;
        bound_extra = extra;
        if (view.gpu) continue;  // drawn by flush, with the batches after it that share its state
        for (const auto& d : view.batches[b])
            cmd.draw_indexed(d.index_count, d.instance_count, d.first_index, d.vertex_offset, d.first_instance);
    }
    if (view.gpu) flush();
}

// A bind group kept across frames and made again only when its key changes: the generations
// of the textures in it (PassContext::generation; 0 for a stand-in). A pooled texture that is
// re-created gets a new generation even at the same address, so a kept group never points at
// a freed texture.
class CachedBindGroup {
public:
    template <class Make>
    const rhi::BindGroup& get(std::vector<uint64_t> key, Make&& make) {
        if (!group_ || key != key_) {
            group_ = make();
            key_ = std::move(key);
        }
        return *group_;
    }
    void reset() {
        group_.reset();
        key_.clear();
    }
    bool empty() const { return group_ == nullptr; }

private:
    std::vector<uint64_t> key_;
    std::unique_ptr<rhi::BindGroup> group_;
};

// Pipelines keyed by raster variant (cull, winding, topology), created on first use so that a variant
// the scene never draws is never built.
class PipelineVariants {
public:
    using Build = std::function<std::unique_ptr<rhi::Pipeline>(const DrawBatch&)>;
    const rhi::Pipeline& get(const DrawBatch& batch, const Build& build);
    // The same under a key of the pass's own (for variants beyond the batch's raster state).
    const rhi::Pipeline& get(int key, const std::function<std::unique_ptr<rhi::Pipeline>()>& build);
    void clear() { pipelines_.clear(); }
    // The key get(batch) uses (4 bits).
    static int raster_key(const DrawBatch& batch);
    // A pass's own key: the raster key in the low 4 bits, then each field above it in order, each
    // in its own `bits` (a value that does not fit throws: two variants can never share a key).
    struct Field {
        uint32_t value;
        int bits;
    };
    static int key(const DrawBatch& batch, std::initializer_list<Field> fields);
    size_t size() const { return pipelines_.size(); }

private:
    std::map<int, std::unique_ptr<rhi::Pipeline>> pipelines_;
};

}  // namespace hm::renderer
