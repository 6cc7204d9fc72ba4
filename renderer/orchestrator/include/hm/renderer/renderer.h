// The renderer: owns the passes, the GPU scene and the per-frame data, builds the frame graph
// each frame from what the scene calls for, and records it. Backend-neutral: it sees only rhi/.
// Renderer is a facade over its jobs, each a class of its own in renderer/orchestrator/src/ over
// one FrameContext (the device, shaders, layouts, the passes of pass_table.h, the texture pool,
// the per-frame slots): SceneResidency (uploads, the current scene, poses, the environment
// cache), RasterFrame (the raster frame's graph) and ReferenceRenderer (the path-traced
// reference's accumulation and BVH scene).
#pragma once

#include <array>
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hm/renderer/camera.h"
#include "hm/renderer/frame_graph.h"
#include "hm/renderer/gpu_cull.h"
#include "hm/renderer/gpu_scene.h"
#include "hm/renderer/ibl.h"
#include "hm/renderer/reference.h"
#include "hm/renderer/settings.h"
#include "hm/renderer/shader_library.h"
#include "hm/rhi/device.h"
#include "hm/scene/scene.h"

namespace hm::renderer {

struct FrameInputs;  // renderer/passes/pass_common.h
struct FrameDraws;

struct FrameResult {
    std::vector<PassReport> passes;        // every pass, ran or culled with the reason
    std::vector<rhi::TimerResult> timers;  // per kept pass
    // CPU time of the frame from the start of render() until submit() returned (graph build,
    // uniform upload, recording, submission), before the wait for the GPU. Benchmarks report it.
    // render_reference: until the last dispatch's submit() returned, so it includes the waits
    // for the dispatches before it.
    double cpu_submit_ms = 0.0;
    // The submission that renders the frame, and whether its results below have arrived
    // (Renderer::complete; at once with frames_in_flight 1).
    rhi::SubmissionId submission = 0;
    bool complete = false;
    // render(..., read_output = true): the output texture's bytes as this frame left them
    // (tightly packed rows, row 0 = top), once complete.
    std::vector<std::byte> pixels;
};

// What the grid is and what its bake cost (Renderer::probe_info; RenderSettings::probes).
struct ProbeInfo {
    std::array<uint32_t, 3> dims{0, 0, 0};  // probes along x, y, z (0: none baked)
    glm::vec3 origin{0.0f}, step{0.0f};     // the first probe and the spacing
    uint32_t invalid = 0;                   // probes inside geometry (more than 10 % back-face hits), left out
    uint32_t bakes = 0;                     // bakes since the renderer was made
    double bake_ms = 0.0;                   // wall time of the last bake (trace, read back, project, upload)
    uint64_t rays = 0;                      // rays the last bake traced
    uint64_t gpu_bytes = 0;                 // the grid's buffer
};

struct CascadeData {
    uint32_t count = 0;
    glm::mat4 view_projection[kMaxCascades]{};
    float split_far[kMaxCascades]{};
    float texel_world[kMaxCascades]{};
};

// Practical split scheme (lambda blend of uniform and logarithmic), each cascade's frustum
// slice enclosed in a sphere (rotation-stable size) and snapped to whole shadow texels in
// light space, so the map does not shimmer as the camera moves.
CascadeData compute_cascades(const CameraView& cam, glm::vec3 light_dir, const ShadowSettings& s, glm::vec3 scene_min, glm::vec3 scene_max);

class Renderer;
class FrameContext;
class SceneResidency;
class RasterFrame;
class ReferenceRenderer;
class ProbeVolume;

// A scene as one renderer holds it on its device (buffers, textures, bind groups, environment
// bake): made by Renderer::upload_scene, made current by use_scene as often as wanted, so a
// batch of jobs switches between loaded scenes without uploading or baking again (frontend/batch).
// It belongs to the renderer that made it; the bake may be shared between scenes.
struct ResidentScene {
    const SceneResidency* owner = nullptr;  // the residency of the renderer that made it
    uint64_t upload_serial = 0;             // which upload of its renderer made it (1, 2, ...): names it across poses
    std::unique_ptr<scene::Scene> cpu;
    std::unique_ptr<GpuScene> gpu;
    std::shared_ptr<const IblEnvironment> ibl;  // null without an environment
    // One per frame in flight, each binding that slot's global UBO (FrameContext's frame slots);
    // made for the renderer's slot generation.
    std::vector<std::unique_ptr<rhi::BindGroup>> frame_groups;
    uint64_t frame_groups_generation = 0;
    // Skinned / morphed scenes (GpuScene::deformation): the pose the vertex buffer's posed
    // ranges hold (GpuScene::pose_serial; 0: the rest vertices) and who posed it.
    uint64_t posed_serial = 0;
    Skinning posed_by = Skinning::Gpu;
    // The GPU culling of its views (RenderSettings::culling), made on the first frame that culls
    // on the GPU and dropped by a new pose; the frame groups bind its visible list (set 0
    // binding 5). culler_serial counts the cullers made, frame_groups_culler is the one the
    // frame groups bind.
    std::unique_ptr<GpuCuller> culler;
    uint64_t culler_serial = 0, frame_groups_culler = 0;
};

class Renderer {
public:
    // `binding`: how material textures are bound (BindingPath), fixed for this renderer.
    // Bindless on a device without DeviceInfo::bindless throws rhi::Error (Unsupported).
    explicit Renderer(rhi::Device& device, BindingPath binding = BindingPath::Auto);
    ~Renderer();

    // Uploads a scene (and its environment) and makes it current. On failure throws and keeps
    // the previous scene.
    void set_scene(const scene::Scene& scene, const SceneOptions& options = {});
    // The same, keeping `scene` itself as the CPU copy (no copy of 10^6 nodes; scene() reads it).
    void set_scene(scene::Scene&& scene, const SceneOptions& options = {});
    // Uploads a scene without making it current. `environment`: a bake of this scene's
    // environment with options.ibl to use instead of baking again (null: bake).
    std::shared_ptr<ResidentScene> upload_scene(const scene::Scene& scene, const SceneOptions& options = {},
                                                std::shared_ptr<const IblEnvironment> environment = {});
    std::shared_ptr<ResidentScene> upload_scene(scene::Scene&& scene, const SceneOptions& options = {},
                                                std::shared_ptr<const IblEnvironment> environment = {});
    // Makes a scene of this renderer current (waits for the device first).
    void use_scene(std::shared_ptr<ResidentScene> scene);
    // A new pose of the current scene (animation.h: evaluate + deform_instances on a copy of
    // the same rest scene): vertices, instance matrices and bounds are replaced in place, no
    // texture or environment work; the path tracer rebuilds its BVH from the posed triangles.
    void update_pose(const scene::Scene& posed);
    const GpuScene* gpu_scene() const;
    const scene::Scene* scene() const;

    // Renders one frame into `output` (a render target of RGBA8_SRGB or similar) and returns
    // which passes ran. With settings.frames_in_flight 1 it waits for the frame and returns its
    // timers (and pixels); with more it returns once the frame is submitted, and waits only
    // for the frame that used this frame's per-frame buffers (frames_in_flight frames ago).
    // read_output: the frame's list also copies `output` for the CPU (FrameResult::pixels).
    FrameResult render(const CameraView& camera, const RenderSettings& settings, const rhi::Texture& output, bool read_output = false);
    // Waits (bounded: rhi::Error names the submission) for the frame's submission and fills
    // its timers and pixels. Frames may be completed in any order; a complete frame is left as is.
    void complete(FrameResult& frame, std::chrono::milliseconds timeout = rhi::kDefaultWaitTimeout);

    // The path-traced reference of the same camera (reference.h): adds ref.samples samples per
    // pixel to the accumulation, which restarts whenever the camera, size or anything the
    // estimate depends on changed, and tonemaps the mean into `output`. The BVH and the
    // accumulation are built on first use and freed by the next raster render() (or
    // release_reference()), so a raster frame never carries them.
    FrameResult render_reference(const CameraView& camera, const RenderSettings& settings, const ReferenceSettings& ref,
                                 const rhi::Texture& output);
    uint32_t reference_samples() const;
    // Reads the accumulation back (waits) and estimates the mean's standard error.
    ReferenceNoise reference_noise();
    ReferenceInfo reference_info() const;
    // Rays the last render_reference call traced (camera, bounce and shadow rays).
    uint64_t reference_rays();
    // The most samples per pixel one dispatch may add on this device and scene, as learned from
    // Mesa's loop limiter (kNoDispatchLimit: none met). ReferenceSettings::dispatch_samples
    // caps it further.
    uint32_t reference_dispatch_limit() const;
    bool reference_allocated() const;
    void release_reference();
    // Starts the accumulation over at the next render_reference (keeps the BVH).
    void reset_reference();

    // Culled on the GPU (RenderSettings::culling), the visible instances each view of the last
    // frame found, by view name ("camera", "cascade 0", "punctual layer 0"); empty when it
    // culled on the CPU. Waits for the device (reads the culler's counters back).
    std::vector<std::pair<std::string, uint32_t>> gpu_cull_counts();

    // The binding path this renderer uses (true: bindless) and why (--explain-passes).
    bool bindless() const;
    const std::string& binding_reason() const;

    // The irradiance probe grid of the current scene (RenderSettings::probes) and its last bake.
    ProbeInfo probe_info() const;

    // The HDR buffer of the last frame (null if the forward pass did not run).
    const rhi::Texture* hdr() const;
    // Textures the frame graph currently holds (names), to show that culled passes allocate nothing.
    std::vector<std::string> allocated_targets() const;

    // Hot reload: recompiles shaders from `source_dir`; failed shaders keep the old pipeline.
    std::vector<std::string> reload_shaders(const std::filesystem::path& source_dir);

    rhi::Device& device();

    // Where environment bakes are cached (empty: no cache, always bake). Progress of long
    // bakes goes to `progress` when set.
    void set_ibl_cache(std::filesystem::path dir, ProgressFn progress = {});
    // The last environment bake (null without an environment).
    const IblEnvironment* environment() const;
    const rhi::Texture* brdf_lut() const;

private:
    friend struct TestAccess;  // hm/renderer/test_access.h
    // Each job's state lives in its own class (renderer/orchestrator/src/); frame_ first: the
    // others hold references to it and go before it.
    std::unique_ptr<FrameContext> frame_;
    std::unique_ptr<SceneResidency> scenes_;
    std::unique_ptr<RasterFrame> raster_;
    std::unique_ptr<ReferenceRenderer> reference_;
    std::unique_ptr<ProbeVolume> probes_;
};

}  // namespace hm::renderer
