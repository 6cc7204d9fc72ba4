// What the renderer's jobs share over one device (renderer.h's facade holds one of each): the
// shader library, the bind group layouts, the pass objects (pass_table.h), the texture pool,
// the per-frame slots and their global UBOs, and how a frame's inputs are gathered: the views
// it draws (culled on the CPU or the GPU), the shadow lights it picks, the global UBO it writes,
// and its recording and submission. The raster frame (raster_frame.h) and the path-traced
// reference (reference_renderer.h) build their graphs over it; the scene they draw is the
// residency's (scene_residency.h).
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hm/renderer/renderer.h"
#include "pass_table.h"

namespace hm::renderer {

// The pass objects, declared, built and rebuilt from the one table (pass_table.h).
struct Passes {
    explicit Passes(PassServices s) : services(s) {}
    PassServices services;
#define HM_PASS_OBJECT(Type, member, row, absent) Type member{services};
#define HM_NO_OBJECT(member, row, absent)
    HM_RENDERER_PASSES(HM_PASS_OBJECT, HM_NO_OBJECT)
#undef HM_PASS_OBJECT
    void rebuild() {
#define HM_PASS_REBUILD(Type, member, row, absent) member.rebuild_pipelines();
        HM_RENDERER_PASSES(HM_PASS_REBUILD, HM_NO_OBJECT)
#undef HM_PASS_REBUILD
    }
#undef HM_NO_OBJECT
};

class FrameContext {
public:
    // `binding`: how material textures are bound; Bindless where the device lacks it throws.
    FrameContext(rhi::Device& device, BindingPath binding);
    FrameContext(const FrameContext&) = delete;
    FrameContext& operator=(const FrameContext&) = delete;

    // The inputs of one frame of `scene` (made current by the residency; `environment_generation`
    // its environment's pool generation): the frame slot and its group, the LUT when `lit`,
    // the views and what each draws, the shadow lights.
    FrameInputs frame_inputs(ResidentScene& scene, uint64_t environment_generation, const CameraView& camera,
                             const RenderSettings& settings, const rhi::Texture& output, bool lit);
    // light_grid: the light-cull pass ran, so forward reads its tile lists.
    void write_globals(ResidentScene& scene, const FrameInputs& in, uint32_t feature_flags, bool light_grid = false);
    // Records and submits a compiled graph (plus the output's readback when asked); waits for
    // it when `wait`. cpu_start is when the frame began.
    FrameResult execute(FrameGraph& graph, std::chrono::steady_clock::time_point cpu_start, bool wait,
                        const rhi::Texture* read_back = nullptr);
    void complete(FrameResult& frame, std::chrono::milliseconds timeout = rhi::kDefaultWaitTimeout);
    // The last GPU-culled frame's visible instances per view (Renderer::gpu_cull_counts).
    std::vector<std::pair<std::string, uint32_t>> gpu_cull_counts(ResidentScene* scene);
    // Hot reload: recompiles shaders; the passes rebuild their pipelines when any changed.
    std::vector<std::string> reload_shaders(const std::filesystem::path& source_dir);

    rhi::Device& device;
    std::string binding_reason;
    const bool bindless;  // before layouts: make_layouts reads it
    ShaderLibrary shaders;
    const Layouts layouts;
    std::unique_ptr<Passes> passes;  // made once the shader library knows the binding path
    TexturePool pool;
    std::unique_ptr<rhi::Texture> brdf_lut;
    // Runs on every graph before compile(); set only by TestAccess.
    std::function<void(FrameGraph&)> graph_hook;
    // The irradiance probe grid of this frame (ProbeVolume::prepare), or null.
    const rhi::Buffer* probe_grid = nullptr;
    uint32_t gpu_cull_capacity = 0;  // slots per view of the next culler (0: one per instance; TestAccess)

private:
    void choose_punctual_shadows(FrameInputs& in) const;
    std::shared_ptr<const FrameDraws> cull_views(ResidentScene& scene, const FrameInputs& in, bool gpu, std::string path);
    // Whether this frame culls on the GPU (and why, or why not); makes the scene's culler on
    // first use. Throws for RenderSettings::culling Gpu where it cannot.
    bool use_gpu_culling(ResidentScene& scene, const RenderSettings& settings, std::string& why);
    // The per-frame slots for `count` frames in flight (made again when the count changes) and
    // the scene's frame groups for them; returns the frame group of this frame's slot, whose
    // global UBO is free to write.
    const rhi::BindGroup& begin_frame(ResidentScene& scene, uint32_t frames_in_flight);

    IblSettings lut_settings_{};
    uint64_t lut_generation_ = 0;  // TexturePool::new_generation of brdf_lut, renewed with it
    uint64_t shader_generation_ = 0;
    // Per frame in flight: the global UBO each slot's frame group binds (write_globals writes
    // the current slot's), and the ring that says which slot's submission has completed.
    std::vector<std::unique_ptr<rhi::Buffer>> global_ubos_;
    rhi::FrameRing frame_slots_{1};
    uint64_t slots_generation_ = 0;
    // Bound at set 0 binding 4 when the scene has no point or spot lights (64 bytes, never read:
    // GlobalUBO.punctual.x is 0), so such a scene allocates nothing of its own for them.
    std::unique_ptr<rhi::Buffer> no_punctual_lights_;
    // Bound at set 0 binding 5 while the scene has no culler (never read: only the GPU-culled
    // vertex shaders read it); the names of the last GPU-culled frame's views.
    std::unique_ptr<rhi::Buffer> no_visible_list_;
    std::vector<std::string> gpu_view_names_;
};

}  // namespace hm::renderer
