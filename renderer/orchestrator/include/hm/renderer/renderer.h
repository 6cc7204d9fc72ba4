// The renderer: owns the passes, the GPU scene and the per-frame data, builds the frame graph
// each frame from what the scene calls for, and records it. Backend-neutral: it sees only rhi/.
#pragma once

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

// A scene as one renderer holds it on its device (buffers, textures, bind groups, environment
// bake): made by Renderer::upload_scene, made current by use_scene as often as wanted, so a
// batch of jobs switches between loaded scenes without uploading or baking again (frontend/batch).
// It belongs to the renderer that made it; the bake may be shared between scenes.
struct ResidentScene {
    const Renderer* owner = nullptr;
    std::unique_ptr<scene::Scene> cpu;
    std::unique_ptr<GpuScene> gpu;
    std::shared_ptr<const IblEnvironment> ibl;  // null without an environment
    // One per frame in flight, each binding that slot's global UBO (Renderer::frame_slots_);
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
    const GpuScene* gpu_scene() const { return current_ ? current_->gpu.get() : nullptr; }
    const scene::Scene* scene() const { return current_ ? current_->cpu.get() : nullptr; }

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
    bool bindless() const { return bindless_; }
    const std::string& binding_reason() const { return binding_reason_; }

    // The HDR buffer of the last frame (null if the forward pass did not run).
    const rhi::Texture* hdr() const;
    // Textures the frame graph currently holds (names), to show that culled passes allocate nothing.
    std::vector<std::string> allocated_targets() const { return pool_.names(); }

    // Hot reload: recompiles shaders from `source_dir`; failed shaders keep the old pipeline.
    std::vector<std::string> reload_shaders(const std::filesystem::path& source_dir);

    rhi::Device& device() { return device_; }

    // Where environment bakes are cached (empty: no cache, always bake). Progress of long
    // bakes goes to `progress` when set.
    void set_ibl_cache(std::filesystem::path dir, ProgressFn progress = {}) {
        ibl_cache_dir_ = std::move(dir);
        ibl_progress_ = std::move(progress);
    }
    // The last environment bake (null without an environment).
    const IblEnvironment* environment() const { return current_ && current_->ibl ? current_->ibl.get() : nullptr; }
    const rhi::Texture* brdf_lut() const { return brdf_lut_.get(); }

private:
    friend struct TestAccess;  // hm/renderer/test_access.h
    FrameInputs frame_inputs(const CameraView& camera, const RenderSettings& settings, const rhi::Texture& output, bool lit);
    void choose_punctual_shadows(FrameInputs& in) const;
    std::shared_ptr<const FrameDraws> cull_views(const FrameInputs& in, bool gpu, std::string path);
    // Whether this frame culls on the GPU (and why, or why not); makes the scene's culler on
    // first use. Throws for RenderSettings::culling Gpu where it cannot.
    bool use_gpu_culling(const RenderSettings& settings, std::string& why);
    // Whether the skinning pass runs this frame; poses on the CPU instead under Skinning::Cpu.
    PassNeed skinning_need(const RenderSettings& settings);
    // What the path tracer builds its BVH from: the current scene, posed on the CPU when the
    // raster passes pose it on the GPU.
    const scene::Scene& traced_scene();
    // light_grid: the light-cull pass ran, so forward reads its tile lists.
    void write_globals(const FrameInputs& in, uint32_t feature_flags, bool light_grid = false);
    // Records and submits a compiled graph (plus the output's readback when asked); waits for
    // it when `wait`. cpu_start is when the frame began.
    FrameResult execute(FrameGraph& graph, std::chrono::steady_clock::time_point cpu_start, bool wait,
                        const rhi::Texture* read_back = nullptr);
    // The per-frame slots for `count` frames in flight (made again when the count changes) and
    // the current scene's frame groups for them; returns the frame group of this frame's slot,
    // whose global UBO is free to write.
    const rhi::BindGroup& begin_frame(uint32_t frames_in_flight);
    struct ReferenceKey {
        glm::mat4 view, projection;
        glm::vec3 position;
        glm::uvec2 size;
        glm::uvec4 mode;
        glm::vec4 params, ambient, background;
        glm::uvec2 lut;
    };
    struct Passes;
    rhi::Device& device_;
    std::string binding_reason_;
    bool bindless_ = false;  // before layouts_: make_layouts reads it
    ShaderLibrary shaders_;
    struct LayoutsHolder;
    std::unique_ptr<LayoutsHolder> layouts_;
    std::unique_ptr<Passes> passes_;
    TexturePool pool_;
    std::shared_ptr<ResidentScene> current_;
    std::unique_ptr<rhi::Texture> brdf_lut_;
    IblSettings lut_settings_{};
    std::filesystem::path ibl_cache_dir_;
    ProgressFn ibl_progress_;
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
    uint32_t gpu_cull_capacity_ = 0;  // slots per view of the next culler (0: one per instance; TestAccess)
    uint64_t shader_generation_ = 0;
    uint64_t scene_generation_ = 0;
    // Generations (TexturePool::new_generation) of the environment textures (ibl_) and the
    // BRDF LUT, renewed whenever they are replaced, so passes can keep bind groups on them.
    uint64_t ibl_generation_ = 0, lut_generation_ = 0;
    // Runs on every graph before compile(); set only by TestAccess.
    std::function<void(FrameGraph&)> graph_hook_;
    ReferenceKey reference_key_{};
    std::unique_ptr<scene::Scene> traced_;  // traced_scene()'s posed copy, while the reference is the view
    uint64_t traced_generation_ = 0;
};

}  // namespace hm::renderer
