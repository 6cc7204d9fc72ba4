#include "hm/renderer/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>

#include "hm/scene/animation.h"

#include "pass_table.h"

namespace hm::renderer {

struct Renderer::LayoutsHolder {
    Layouts layouts;
};

// The pass objects, declared, built and rebuilt from the one table (pass_table.h).
struct Renderer::Passes {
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

namespace {

// Whether a renderer of `path` on `d` binds material textures as one array, and why.
bool choose_bindless(const rhi::Device& d, BindingPath path, std::string& why) {
    const bool can = d.info().bindless;
    if (path == BindingPath::Groups) {
        why = "material groups (BindingPath::Groups, hm_render --binding groups): one group of five textures per material";
        return false;
    }
    if (!can) {
        const std::string lacks = d.info().backend == rhi::Backend::Vulkan
                                      ? "the device has no descriptor indexing (DeviceInfo::bindless false)"
                                      : "the backend has no texture arrays (DeviceInfo::bindless false; GL: no ARB_bindless_texture path)";
        if (path == BindingPath::Bindless)
            throw rhi::Error(rhi::ErrorCode::Unsupported, "Renderer: binding bindless: " + lacks + "; use --binding groups or auto",
                             "bindless texture arrays");
        why = "material groups: " + lacks;
        return false;
    }
    why = std::string(path == BindingPath::Bindless ? "bindless (BindingPath::Bindless)" : "bindless: the device has descriptor indexing") +
          ": every material texture in one array of " + std::to_string(std::min(d.info().max_bindless_textures, kBindlessTextureCapacity)) +
          " (set 1), indexed by GPUMaterialData";
    return true;
}

Layouts make_layouts(rhi::Device& d, bool bindless) {
    using rhi::BindingType;
    Layouts l;
    l.frame = d.create_bind_group_layout({.entries = {{.binding = 0, .type = BindingType::UniformBuffer, .stages = rhi::kStageAll},
                                                      {.binding = 1, .type = BindingType::StorageBuffer, .stages = rhi::kStageAll},
                                                      {.binding = 2, .type = BindingType::StorageBuffer, .stages = rhi::kStageAll},
                                                      {.binding = 3, .type = BindingType::StorageBuffer, .stages = rhi::kStageAll},
                                                      {.binding = 4, .type = BindingType::StorageBuffer, .stages = rhi::kStageAll},
                                                      // The GPU-culled vertex shaders' visible list (gpu_cull.h).
                                                      {.binding = 5, .type = BindingType::StorageBuffer, .stages = rhi::kStageVertex}},
                                          .name = "frame (set 0)"});
    std::vector<rhi::BindingLayoutEntry> mat;
    for (uint32_t i = 0; i < 5; ++i) mat.push_back({.binding = i, .type = BindingType::SampledTexture, .stages = rhi::kStageFragment});
    if (bindless)
        mat = {{.binding = 0,
                .type = BindingType::SampledTexture,
                .stages = rhi::kStageFragment,
                .array_count = std::min(d.info().max_bindless_textures, kBindlessTextureCapacity)}};
    l.material =
        d.create_bind_group_layout({.entries = mat, .name = bindless ? "material textures (set 1, bindless)" : "material (set 1)"});
    l.forward_inputs = d.create_bind_group_layout(
        {.entries =
             {{.binding = 0,
               .type = BindingType::SampledTexture,
               .stages = rhi::kStageFragment,
               .texture_type = rhi::TextureType::Tex2DArray},
              {.binding = 3, .type = BindingType::SampledTexture, .stages = rhi::kStageFragment, .texture_type = rhi::TextureType::Cube},
              {.binding = 4, .type = BindingType::SampledTexture, .stages = rhi::kStageFragment},
              {.binding = 5, .type = BindingType::SampledTexture, .stages = rhi::kStageFragment},
              {.binding = 6, .type = BindingType::SampledTexture, .stages = rhi::kStageFragment},
              {.binding = 7, .type = BindingType::SampledTexture, .stages = rhi::kStageFragment},
              {.binding = 8,
               .type = BindingType::SampledTexture,
               .stages = rhi::kStageFragment,
               .texture_type = rhi::TextureType::Tex2DArray}},
         .name = "forward inputs (set 2)"});
    l.tonemap_inputs =
        d.create_bind_group_layout({.entries = {{.binding = 1, .type = BindingType::SampledTexture, .stages = rhi::kStageFragment}},
                                    .name = "tonemap inputs (set 2)"});
    l.skybox_inputs = d.create_bind_group_layout(
        {.entries =
             {{.binding = 2, .type = BindingType::SampledTexture, .stages = rhi::kStageFragment, .texture_type = rhi::TextureType::Cube}},
         .name = "skybox inputs (set 2)"});
    return l;
}

int find_shadow_light(const scene::Scene& s) {
    for (size_t i = 0; i < s.directional_lights.size() && i < kMaxDirectionalLights; ++i)
        if (s.directional_lights[i].casts_shadows && s.directional_lights[i].visible && s.directional_lights[i].intensity > 0.0f)
            return int(i);
    return -1;
}

// Sphere against the six planes of a view-projection (reverse-Z clip space: 0 <= z <= w).
bool sphere_in_frustum(const glm::mat4& vp, glm::vec3 c, float r) {
    const glm::mat4 t = glm::transpose(vp);
    const glm::vec4 planes[6] = {t[3] + t[0], t[3] - t[0], t[3] + t[1], t[3] - t[1], t[2], t[3] - t[2]};
    for (const glm::vec4& p : planes) {
        const float len = glm::length(glm::vec3(p));
        if (len <= 0.0f) continue;  // an infinite far plane
        if ((glm::dot(glm::vec3(p), c) + p.w) / len < -r) return false;
    }
    return true;
}

bool sphere_meets_box(glm::vec3 c, float r, glm::vec3 lo, glm::vec3 hi) {
    const glm::vec3 q = glm::clamp(c, lo, hi) - c;
    return glm::dot(q, q) <= r * r;
}

// The view-projections of a light's layers: a spot's perspective over its outer cone, a
// point's six cube faces (+X -X +Y -Y +Z -Z), each widened so the PCF footprint of a receiver
// at a face's edge stays inside that face. Reverse-Z, infinite far plane.
uint32_t punctual_shadow_matrices(const scene::PunctualLight& l, const PunctualShadowSettings& ps, float tan_half_margin, glm::mat4* out) {
    const glm::vec3 p = l.position;
    if (l.type == scene::PunctualLightType::Spot) {
        const float outer = std::clamp(l.outer_cone, 1e-3f, 1.5f);
        const float tan_half = std::tan(outer) * tan_half_margin;
        const glm::vec3 dir = glm::length(l.direction) > 0.0f ? glm::normalize(l.direction) : glm::vec3(0, 0, -1);
        const glm::vec3 up = std::abs(dir.y) > 0.99f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
        out[0] = perspective_reverse_z(2.0f * std::atan(tan_half), 1.0f, ps.znear, 0.0f) * glm::lookAt(p, p + dir, up);
        return 1;
    }
    const glm::vec3 dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    const glm::vec3 ups[6] = {{0, 1, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {0, 1, 0}, {0, 1, 0}};
    const glm::mat4 proj = perspective_reverse_z(2.0f * std::atan(tan_half_margin), 1.0f, ps.znear, 0.0f);
    for (int f = 0; f < 6; ++f) out[f] = proj * glm::lookAt(p, p + dirs[f], ups[f]);
    return 6;
}

}  // namespace

// Which punctual lights get shadow layers this frame (PunctualShadowSettings): those whose
// range sphere meets the view frustum and the scene bounds, most important first, while the
// budget lasts; a light that does not fit is skipped and a smaller one may still fit.
void Renderer::choose_punctual_shadows(FrameInputs& in) const {
    const scene::Scene& s = *current_->cpu;
    const PunctualShadowSettings& ps = in.settings.punctual_shadow;
    if (s.punctual_lights.empty() || !ps.enabled || !in.settings.shadow.enabled || debug_mode_skips_lighting(in.settings.debug_mode))
        return;
    const glm::mat4 vp = in.camera.projection * in.camera.view;
    struct Candidate {
        uint32_t light;
        float importance;
    };
    std::vector<Candidate> candidates;
    for (uint32_t i = 0; i < s.punctual_lights.size(); ++i) {
        const auto& l = s.punctual_lights[i];
        const float power = l.intensity * std::max({l.color.r, l.color.g, l.color.b});
        if (power <= 0.0f || !l.visible) continue;
        const float r = l.range > 0.0f ? l.range : 1e30f;
        if (l.range > 0.0f && (!sphere_in_frustum(vp, l.position, r) || !sphere_meets_box(l.position, r, s.bounds_min, s.bounds_max)))
            continue;
        const float d = std::max(glm::length(l.position - in.camera.position) - (l.range > 0.0f ? l.range : 0.0f), 0.0f);
        candidates.push_back({i, power / (1.0f + d * d)});
    }
    in.punctual_shadow_visible = uint32_t(candidates.size());
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.importance > b.importance; });
    const uint32_t budget = std::min(ps.budget, kMaxPunctualShadowLayers);
    // tan of a layer's half angle, widened by the PCF footprint (radius + 2 texels) at the edge.
    const float margin = 1.0f + 2.0f * float(ps.pcf_radius + 2) / float(std::max(ps.resolution, 8u));
    for (const Candidate& c : candidates) {
        const auto& l = s.punctual_lights[c.light];
        const uint32_t need = l.type == scene::PunctualLightType::Spot ? 1u : 6u;
        if (in.punctual_shadow_layers + need > budget) continue;
        glm::mat4 m[6];
        punctual_shadow_matrices(l, ps, margin, m);
        for (uint32_t k = 0; k < need; ++k) in.punctual_shadow_vp[in.punctual_shadow_layers + k] = m[k];
        in.punctual_shadows.push_back({c.light, in.punctual_shadow_layers, need});
        in.punctual_shadow_layers += need;
    }
}

// What each view draws (culling.h): with RenderSettings::cull_views, the instances that meet
// the camera's frustum and cover a pixel centre, and for each shadow layer the casters in its
// volume; without it, every instance in every view. `gpu`: the views' volumes go to the
// scene's GpuCuller (the instance-cull pass) instead, and each view names its records.
std::shared_ptr<const FrameDraws> Renderer::cull_views(const FrameInputs& in, bool gpu, std::string path) {
    auto out = std::make_shared<FrameDraws>();
    const GpuScene& g = *in.scene;
    const scene::Scene& s = *in.cpu_scene;
    const bool cull = in.settings.cull_views;
    out->path = std::move(path);
    if (gpu) {
        out->gpu = current_->culler.get();
        gpu_view_names_.clear();
    }
    const auto draws = [&](const CullVolume& v, std::string name) {
        if (!gpu) return g.view_draws(cull ? &v : nullptr);
        ViewDraws d{.draws = out->gpu->clusters(), .gpu = out->gpu, .gpu_view = uint32_t(out->gpu_volumes.size())};
        out->gpu_volumes.push_back(v);
        gpu_view_names_.push_back(std::move(name));
        return d;
    };
    // Multisampled targets sample off the pixel centres: no sub-pixel test there.
    const glm::vec2 screen = in.settings.msaa == 1 ? glm::vec2(in.width, in.height) : glm::vec2(0.0f);
    out->camera = draws(camera_volume(in.camera.projection * in.camera.view, screen), "camera");
    if (!gpu) out->all = g.view_draws(nullptr);
    if (in.shadow_light >= 0 && in.settings.shadow.enabled && !debug_mode_skips_lighting(in.settings.debug_mode)) {
        const CascadeData cd =
            compute_cascades(in.camera, s.directional_lights[in.shadow_light].direction, in.settings.shadow, s.bounds_min, s.bounds_max);
        const float res = float(in.settings.shadow.resolution);
        for (uint32_t c = 0; c < in.settings.shadow.cascades; ++c)
            out->cascades.push_back(
                draws(caster_volume(cd.view_projection[std::min(c, cd.count - 1)], glm::vec2(res)), "cascade " + std::to_string(c)));
    }
    const float pres = float(in.settings.punctual_shadow.resolution);
    out->punctual.resize(in.punctual_shadow_layers);
    for (const PunctualShadowSlot& slot : in.punctual_shadows) {
        const scene::PunctualLight& l = s.punctual_lights[slot.light];
        for (uint32_t k = 0; k < slot.layers; ++k)
            out->punctual[slot.first_layer + k] =
                draws(caster_volume(in.punctual_shadow_vp[slot.first_layer + k], glm::vec2(pres), l.position, l.range),
                      "punctual layer " + std::to_string(slot.first_layer + k));
    }
    // A view the GPU did not cull this frame (a pass forced on without a light): every instance.
    if (gpu) out->all = g.view_draws(nullptr);
    return out;
}

namespace {

// The views a scene's culler must hold: the camera, the cascades of a directional light (any:
// an animated intensity may make one cast), and the punctual layers its point and spot lights
// can take.
uint32_t gpu_cull_views(const scene::Scene& s) {
    uint32_t punctual = 0;
    for (const auto& l : s.punctual_lights) punctual += l.type == scene::PunctualLightType::Spot ? 1u : 6u;
    return 1 + (s.directional_lights.empty() ? 0u : kMaxCascades) + std::min(punctual, kMaxPunctualShadowLayers);
}

// The clusters GpuCuller would make of the scene's draws (of at most kCullClusterSize instances).
uint64_t gpu_cull_clusters(const GpuScene& g) {
    uint64_t n = 0;
    for (const DrawBatch& b : g.batches())
        for (const DrawCall& d : b.draws) n += (d.instance_count + kCullClusterSize - 1) / kCullClusterSize;
    return n;
}

}  // namespace

bool Renderer::use_gpu_culling(const RenderSettings& settings, std::string& why) {
    const GpuScene& g = *current_->gpu;
    const std::string n = std::to_string(g.instance_count()) + " instances";
    bool gpu = false;
    if (g.empty()) {
        why = "no geometry to cull";
    } else if (settings.culling == GpuCulling::Cpu) {
        why = "culling on the CPU (RenderSettings::culling cpu, hm_render --culling cpu)";
    } else if (!settings.cull_views) {
        why = "no culling (RenderSettings::cull_views off, hm_render --no-culling): every instance in every view";
        if (settings.culling == GpuCulling::Gpu)
            throw rhi::Error("Renderer::render: culling gpu with cull_views off: the GPU path culls; turn one of them off");
    } else if (!gpu_cull_supported(device_.info()) || !g.cullable()) {
        const std::string cannot = !g.cullable()
                                       ? "the scene's skinned or morphed instances have bounds only their posed vertices give"
                                       : "device '" + device_.info().device_name +
                                             "' does not read first_instance from indirect records (DeviceInfo::indirect_first_instance)";
        if (settings.culling == GpuCulling::Gpu) throw rhi::Error("Renderer::render: culling gpu: " + cannot);
        why = "culling on the CPU: " + cannot;
    } else if (settings.culling == GpuCulling::Auto && g.instance_count() < kGpuCullThreshold) {
        why = "culling on the CPU: " + n + ", fewer than kGpuCullThreshold (" + std::to_string(kGpuCullThreshold) + ")";
    } else if (const uint64_t clusters = gpu_cull_clusters(g);
               settings.culling == GpuCulling::Auto && clusters * kGpuCullMinClusterFill > g.instance_count()) {
        why = "culling on the CPU: " + n + " in " + std::to_string(clusters) + " clusters, fewer than kGpuCullMinClusterFill (" +
              std::to_string(kGpuCullMinClusterFill) + ") per cluster on average (each costs the GPU a workgroup)";
    } else {
        gpu = true;
        why = settings.culling == GpuCulling::Gpu
                  ? "culling on the GPU (RenderSettings::culling gpu), " + n
                  : "culling on the GPU: " + n + ", at least kGpuCullThreshold (" + std::to_string(kGpuCullThreshold) + ")";
    }
    if (gpu && !current_->culler) {
        std::vector<std::vector<DrawCall>> batches;
        for (const DrawBatch& b : g.batches()) batches.push_back(b.draws);
        current_->culler = std::make_unique<GpuCuller>(device_, shaders_.get("instance_cull.comp"), g.instance_bounds(), batches,
                                                       gpu_cull_views(*current_->cpu), gpu_cull_capacity_);
        ++current_->culler_serial;
    }
    return gpu;
}

std::vector<std::pair<std::string, uint32_t>> Renderer::gpu_cull_counts() {
    std::vector<std::pair<std::string, uint32_t>> out;
    if (!current_ || !current_->culler || gpu_view_names_.empty()) return out;
    device_.wait_idle();
    const std::vector<uint32_t> counts = current_->culler->last_counts();
    for (size_t v = 0; v < counts.size() && v < gpu_view_names_.size(); ++v) out.emplace_back(gpu_view_names_[v], counts[v]);
    return out;
}

CascadeData compute_cascades(const CameraView& cam, glm::vec3 light_dir, const ShadowSettings& s, glm::vec3 smin, glm::vec3 smax) {
    CascadeData out;
    out.count = std::clamp(s.cascades, 1u, kMaxCascades);
    const float scene_radius = std::max(glm::length(smax - smin) * 0.5f, 1e-3f);
    const glm::vec3 scene_center = (smin + smax) * 0.5f;
    const float cam_to_center = glm::length(scene_center - cam.position);
    const float near = cam.znear;
    float far = s.max_distance > 0.0f ? s.max_distance : cam_to_center + scene_radius;
    if (cam.zfar > 0.0f) far = std::min(far, cam.zfar);
    far = std::max(far, near * 2.0f);
    const glm::mat4 inv_view = glm::inverse(cam.view);
    const glm::vec3 L = glm::normalize(light_dir);
    const glm::vec3 up = std::abs(L.y) > 0.99f ? glm::vec3(0, 0, 1) : glm::vec3(0, 1, 0);
    float prev = near;
    for (uint32_t c = 0; c < out.count; ++c) {
        const float t = float(c + 1) / float(out.count);
        const float log_split = near * std::pow(far / near, t);
        const float uni_split = near + (far - near) * t;
        const float split = s.split_lambda * log_split + (1.0f - s.split_lambda) * uni_split;
        // Bounding sphere of the frustum slice [prev, split] (view space, looking down -Z).
        const float tan_y = cam.perspective ? std::tan(cam.yfov * 0.5f) : 0.0f;
        const float tan_x = tan_y * cam.aspect;
        glm::vec3 corners[8];
        int k = 0;
        for (float d : {prev, split})
            for (float sx : {-1.0f, 1.0f})
                for (float sy : {-1.0f, 1.0f}) corners[k++] = glm::vec3(inv_view * glm::vec4(sx * tan_x * d, sy * tan_y * d, -d, 1.0f));
        glm::vec3 center(0.0f);
        for (const auto& p : corners) center += p / 8.0f;
        float radius = 0.0f;
        for (const auto& p : corners) radius = std::max(radius, glm::length(p - center));
        radius = std::ceil(radius * 16.0f) / 16.0f;  // quantised so the size never jitters
        const float texel = 2.0f * radius / float(s.resolution);
        // Snap the centre to the texel grid in light space.
        const glm::mat4 light_rot = glm::lookAt(glm::vec3(0.0f), L, up);
        glm::vec3 lc = glm::vec3(light_rot * glm::vec4(center, 1.0f));
        lc.x = std::floor(lc.x / texel) * texel;
        lc.y = std::floor(lc.y / texel) * texel;
        const glm::vec3 snapped = glm::vec3(glm::inverse(light_rot) * glm::vec4(lc, 1.0f));
        // The light looks along L from far enough back to include every caster of the scene.
        const float back = glm::length(snapped - scene_center) + scene_radius;
        const glm::vec3 eye = snapped - L * back;
        const glm::mat4 view = glm::lookAt(eye, snapped, up);
        const glm::mat4 proj = ortho_reverse_z(-radius, radius, -radius, radius, 0.0f, back + radius + scene_radius);
        out.view_projection[c] = proj * view;
        out.split_far[c] = split;
        out.texel_world[c] = texel;
        prev = split;
    }
    return out;
}

Renderer::Renderer(rhi::Device& device, BindingPath binding)
    : device_(device),
      bindless_(choose_bindless(device, binding, binding_reason_)),
      shaders_(device),
      layouts_(std::make_unique<LayoutsHolder>(LayoutsHolder{make_layouts(device, bindless_)})),
      pool_(device) {
    shaders_.set_bindless(bindless_);
    passes_ = std::make_unique<Passes>(PassServices{device_, shaders_, layouts_->layouts});
    no_punctual_lights_ =
        device_.create_buffer({.size = sizeof(GPUPunctualLight), .usage = rhi::kBufferStorage, .name = "no punctual lights"});
    no_visible_list_ = device_.create_buffer({.size = 4, .usage = rhi::kBufferStorage, .name = "no visible-instance list"});
}

Renderer::~Renderer() { device_.wait_idle(); }

void Renderer::set_scene(const scene::Scene& s, const SceneOptions& options) { use_scene(upload_scene(s, options)); }
void Renderer::set_scene(scene::Scene&& s, const SceneOptions& options) { use_scene(upload_scene(std::move(s), options)); }

std::shared_ptr<ResidentScene> Renderer::upload_scene(const scene::Scene& s, const SceneOptions& options,
                                                      std::shared_ptr<const IblEnvironment> environment) {
    return upload_scene(scene::Scene(s), options, std::move(environment));
}

std::shared_ptr<ResidentScene> Renderer::upload_scene(scene::Scene&& s, const SceneOptions& options,
                                                      std::shared_ptr<const IblEnvironment> environment) {
    auto r = std::make_shared<ResidentScene>();
    r->owner = this;
    SceneOptions scene_options = options;
    scene_options.bindless = bindless_;
    r->gpu = std::make_unique<GpuScene>(device_, s, *layouts_->layouts.material, scene_options);
    // Scenes without an environment skip every IBL resource.
    if (s.environment && s.environment->equirect.width > 0)
        r->ibl = environment ? std::move(environment)
                             : std::make_shared<const IblEnvironment>(
                                   bake_environment(device_, shaders_, *s.environment, options.ibl, ibl_cache_dir_, ibl_progress_));
    r->cpu = std::make_unique<scene::Scene>(std::move(s));
    if (const GpuDeformation* d = r->gpu->deformation()) {
        // Cascades and light selection see the posed extent (posed_bounds), not the rest one.
        r->cpu->bounds_min = d->layout().bounds_min;
        r->cpu->bounds_max = d->layout().bounds_max;
    }
    return r;
}

void Renderer::use_scene(std::shared_ptr<ResidentScene> s) {
    if (!s || s->owner != this) throw rhi::Error("Renderer::use_scene: the scene was not uploaded by this renderer");
    if (s == current_) return;
    device_.wait_idle();
    current_ = std::move(s);
    ibl_generation_ = pool_.new_generation();
    ++scene_generation_;
    passes_->path_trace.release();
}

void Renderer::update_pose(const scene::Scene& posed) {
    if (!current_) throw rhi::Error("Renderer::update_pose: no scene; call set_scene first");
    device_.wait_idle();  // frames in flight read the vertex and instance buffers
    current_->gpu->update_pose(device_, posed);
    // Boxes and batches moved: the next GPU-culled frame makes a culler for the new pose.
    current_->culler.reset();
    // Only what a pose changes is copied (images stay as set_scene copied them): geometry,
    // nodes, skins, the cameras and lights that nodes place, and material factors.
    scene::Scene& cpu = *current_->cpu;
    // Animation pointers change material factors, lights and cameras, with or without skins.
    cpu.materials = posed.materials;
    cpu.cameras = posed.cameras;
    cpu.directional_lights = posed.directional_lights;
    cpu.punctual_lights = posed.punctual_lights;
    if (const GpuDeformation* d = current_->gpu->deformation()) {
        // Posed in the next frame (skinning_need): the rest meshes stay as uploaded.
        cpu.instances = posed.instances;
        cpu.nodes = posed.nodes;
        cpu.skins = posed.skins;
        cpu.bounds_min = d->layout().bounds_min;
        cpu.bounds_max = d->layout().bounds_max;
        ++scene_generation_;
        return;
    }
    cpu.meshes = posed.meshes;
    cpu.instances = posed.instances;
    cpu.nodes = posed.nodes;
    cpu.skins = posed.skins;
    cpu.bounds_min = posed.bounds_min;
    cpu.bounds_max = posed.bounds_max;
    ++scene_generation_;
}

const rhi::Texture* Renderer::hdr() const { return pool_.find("hdr"); }

std::vector<std::string> Renderer::reload_shaders(const std::filesystem::path& source_dir) {
    auto errors = shaders_.reload(source_dir);
    if (shaders_.generation() != shader_generation_) {
        shader_generation_ = shaders_.generation();
        passes_->rebuild();
    }
    return errors;
}

const rhi::BindGroup& Renderer::begin_frame(uint32_t frames_in_flight) {
    if (frames_in_flight < 1 || frames_in_flight > 3)
        throw rhi::Error("Renderer::render: frames_in_flight " + std::to_string(frames_in_flight) + " is not 1, 2 or 3");
    if (global_ubos_.size() != frames_in_flight) {
        // A new count: the old slots may still be read by frames in flight.
        device_.wait_idle();
        global_ubos_.clear();
        for (uint32_t i = 0; i < frames_in_flight; ++i)
            global_ubos_.push_back(device_.create_buffer({.size = sizeof(GlobalUBO),
                                                          .usage = rhi::kBufferUniform,
                                                          .memory = rhi::Memory::Upload,
                                                          .name = "global UBO (frame slot " + std::to_string(i) + ")"}));
        frame_slots_ = rhi::FrameRing(frames_in_flight);
        ++slots_generation_;
    }
    ResidentScene& r = *current_;
    const uint64_t culler = r.culler ? r.culler_serial : 0;
    if (r.frame_groups_generation != slots_generation_ || r.frame_groups_culler != culler) {
        if (!r.frame_groups.empty()) device_.wait_idle();  // a frame in flight may still bind them
        r.frame_groups.clear();
        for (uint32_t i = 0; i < frames_in_flight; ++i)
            r.frame_groups.push_back(device_.create_bind_group(
                {.layout = layouts_->layouts.frame.get(),
                 .entries = {{.binding = 0, .buffer = global_ubos_[i].get()},
                             {.binding = 1, .buffer = &r.gpu->instance_buffer()},
                             {.binding = 2, .buffer = &r.gpu->material_buffer()},
                             {.binding = 3, .buffer = &r.gpu->texture_transform_buffer()},
                             {.binding = 4,
                              .buffer = r.gpu->punctual_light_buffer() ? r.gpu->punctual_light_buffer() : no_punctual_lights_.get()},
                             {.binding = 5, .buffer = r.culler ? &r.culler->visible() : no_visible_list_.get()}},
                 .name = "frame (slot " + std::to_string(i) + ")"}));
        r.frame_groups_generation = slots_generation_;
        r.frame_groups_culler = culler;
    }
    // Waits for the frame that last read this slot's UBO (frames_in_flight frames ago).
    return *r.frame_groups[frame_slots_.next(device_)];
}

FrameInputs Renderer::frame_inputs(const CameraView& camera, const RenderSettings& settings, const rhi::Texture& output, bool lit) {
    if (!current_) throw rhi::Error("Renderer::render: no scene; call set_scene first");
    FrameInputs in;
    in.scene = current_->gpu.get();
    in.cpu_scene = current_->cpu.get();
    std::string cull_path;
    const bool gpu_cull = use_gpu_culling(settings, cull_path);  // before the frame groups, which bind its list
    in.frame_group = &begin_frame(settings.frames_in_flight);
    in.environment = environment() ? environment()->cube.get() : nullptr;
    in.environment_visible = !in.cpu_scene->environment || in.cpu_scene->environment->visible;
    // The split-sum LUT serves every lit frame, not only IBL: its E(NdotV, roughness) is the
    // multiple-scattering compensation of direct light too, and the specular albedo that
    // weights the ambient diffuse term.
    if (lit) {
        if (!brdf_lut_ || lut_settings_.lut_size != settings.ibl.lut_size || lut_settings_.lut_samples != settings.ibl.lut_samples) {
            brdf_lut_ = bake_brdf_lut(device_, shaders_, settings.ibl);
            lut_settings_ = settings.ibl;
            lut_generation_ = pool_.new_generation();
        }
        in.brdf_lut = brdf_lut_.get();
        in.lut_generation = lut_generation_;
    }
    if (const auto* env = environment()) in.prefiltered = env->prefiltered.get();
    in.environment_generation = ibl_generation_;
    in.settings = settings;
    in.settings.shadow.cascades = std::clamp(settings.shadow.cascades, 1u, kMaxCascades);
    // MSAA: a count the device lacks is an error, never a silent clamp (settings.h). Asked before
    // anything is made, through the RHI's one check of sample counts.
    rhi::check_sample_count(device_.info(), settings.msaa, true, true, "Renderer::render: msaa " + std::to_string(settings.msaa));
    in.camera = camera;
    in.width = output.width();
    in.height = output.height();
    in.shadow_light = find_shadow_light(*current_->cpu);
    choose_punctual_shadows(in);
    in.draws = cull_views(in, gpu_cull, std::move(cull_path));
    return in;
}

void Renderer::write_globals(const FrameInputs& in, uint32_t feature_flags, bool light_grid) {
    const scene::Scene& s = *current_->cpu;
    const CameraView& camera = in.camera;
    const RenderSettings& settings = in.settings;
    GlobalUBO g{};
    g.view = camera.view;
    g.projection = camera.projection;
    g.view_projection = camera.projection * camera.view;
    g.inv_view_projection = glm::inverse(g.view_projection);
    g.camera_position = glm::vec4(camera.position, 1.0f);
    g.screen_size = glm::vec4(in.width, in.height, 1.0f / in.width, 1.0f / in.height);
    g.light_count = uint32_t(std::min<size_t>(s.directional_lights.size(), kMaxDirectionalLights));
    for (uint32_t i = 0; i < g.light_count; ++i) {
        const auto& l = s.directional_lights[i];
        g.lights[i].direction_intensity = glm::vec4(glm::normalize(l.direction), l.visible ? l.intensity : 0.0f);  // KHR_node_visibility
        g.lights[i].color_shadow = glm::vec4(l.color, l.casts_shadows ? 1.0f : 0.0f);
    }
    if (in.shadow_light >= 0) {
        const CascadeData cd =
            compute_cascades(camera, s.directional_lights[in.shadow_light].direction, settings.shadow, s.bounds_min, s.bounds_max);
        for (uint32_t c = 0; c < kMaxCascades; ++c) {
            g.cascade_view_projection[c] = cd.view_projection[std::min(c, cd.count - 1)];
            g.cascade_splits[c] = c < cd.count ? cd.split_far[c] : 1e30f;
            g.cascade_texel_world[c] = cd.texel_world[std::min(c, cd.count - 1)];
        }
        g.shadow_light = uint32_t(in.shadow_light);
    }
    g.shadow_params = glm::vec4(settings.shadow.normal_offset, float(settings.shadow.pcf_radius), 1.0f / float(settings.shadow.resolution),
                                float(settings.shadow.cascades));
    g.ambient = glm::vec4(settings.ambient, 0.0f);
    g.exposure = settings.exposure;
    g.debug_mode = uint32_t(settings.debug_mode);
    g.feature_flags = feature_flags | (settings.multiscatter ? kFeatureMultiscatter : 0u) |
                      (settings.multiscatter && settings.multiscatter_direct ? kFeatureMultiscatterDirect : 0u) |
                      (settings.ibl_rough_fresnel ? kFeatureIblRoughFresnel : 0u) |
                      (settings.iridescence_view_angle ? kFeatureIridescenceView : 0u) |
                      (settings.multiscatter_fdez_aguera ? kFeatureMsFdezAguera : 0u);
    const IblEnvironment* env = environment();
    for (int i = 0; i < 9; ++i) g.ibl_sh[i] = env ? env->sh[i] : glm::vec4(0.0f);
    const uint32_t mips = env ? env->prefiltered_mips : 0u;
    g.ao_params =
        glm::vec4(float(settings.ao.specular_occlusion), settings.ao.multi_bounce ? 1.0f : 0.0f, mips > 0 ? float(mips - 1) : 0.0f, 0.0f);
    g.contact_params = glm::vec4(float(settings.contact.steps), settings.contact.length, settings.contact.thickness, 0.0f);
    g.ibl_rotation = settings.env_rotation + (s.environment ? s.environment->rotation : 0.0f);
    g.ibl_intensity = settings.env_intensity * (s.environment ? s.environment->intensity : 1.0f);
    g.tonemap_operator = uint32_t(settings.tonemap);
    g.punctual = glm::uvec4(current_->gpu->punctual_light_count(), light_grid ? 1u : 0u, (in.width + kLightTile - 1) / kLightTile, 0u);
    const PunctualShadowSettings& ps = settings.punctual_shadow;
    const float margin = 1.0f + 2.0f * float(ps.pcf_radius + 2) / float(std::max(ps.resolution, 8u));
    g.punctual_shadow_params =
        glm::vec4(ps.normal_offset, float(std::max(ps.pcf_radius, 0)), 1.0f / float(std::max(ps.resolution, 1u)), margin);
    for (uint32_t i = 0; i < kMaxPunctualShadowLayers; ++i) g.punctual_shadow_vp[i] = in.punctual_shadow_vp[i];
    // Each light's first layer this frame (-1: unshadowed), in the light buffer.
    if (current_->gpu->punctual_light_count() > 0) {
        std::vector<float> layers(current_->gpu->punctual_light_count(), -1.0f);
        if ((feature_flags & kFeaturePunctualShadows) != 0u)
            for (const PunctualShadowSlot& slot : in.punctual_shadows) layers[slot.light] = float(slot.first_layer);
        current_->gpu->set_punctual_shadow_layers(device_, layers);
    }
    device_.write_buffer(*global_ubos_[frame_slots_.slot()], 0, std::as_bytes(std::span(&g, 1)));
}

FrameResult Renderer::execute(FrameGraph& graph, std::chrono::steady_clock::time_point cpu_start, bool wait,
                              const rhi::Texture* read_back) {
    auto cmd = device_.begin_commands();
    graph.execute(*cmd);
    if (read_back) cmd->read_texture(*read_back);
    FrameResult result{.passes = graph.report()};
    result.submission = device_.submit(*cmd);
    frame_slots_.submitted(result.submission);
    result.cpu_submit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - cpu_start).count();
    if (wait) complete(result);
    return result;
}

void Renderer::complete(FrameResult& frame, std::chrono::milliseconds timeout) {
    if (frame.complete) return;
    device_.wait(frame.submission, timeout);
    frame.timers = device_.timer_results(frame.submission);
    auto readbacks = device_.take_readbacks(frame.submission);
    if (!readbacks.empty()) frame.pixels = std::move(readbacks.front());
    frame.complete = true;
}

FrameResult Renderer::render(const CameraView& camera, const RenderSettings& settings, const rhi::Texture& output, bool read_output) {
    const auto cpu_start = std::chrono::steady_clock::now();
    // The reference's BVH and accumulation exist only while it is the view.
    if (passes_->path_trace.prepared()) release_reference();
    const FrameInputs in = frame_inputs(camera, settings, output, !debug_mode_skips_lighting(settings.debug_mode));

    FrameGraph graph(pool_);
    const FgTexture out = graph.import("output", output);
    const auto skinning = passes_->skinning.add(graph, in, skinning_need(settings));
    passes_->instance_cull.add(graph, in);
    const auto shadow = passes_->shadow.add(graph, in);
    const auto punctual_shadow = passes_->shadow.add_punctual(graph, in);
    // Under MSAA the screen-space passes and the light culling read the prepass's single-sample
    // resolves (depth: one sample of each pixel; normals averaged) and the forward, sky and
    // transparent passes test against its multisampled depth (target_depth); docs/anti-aliasing.md.
    const bool gtao = GtaoPass::need(in).needed;
    const bool screen_space = gtao || ContactShadowPass::need(in).needed || LightCullPass::need(in).needed;
    const auto pre = passes_->prepass.add(graph, in, settings.prepass_normals || gtao, screen_space || settings.prepass_normals);
    if (settings.prepass_normals) {
        graph.mark_output(pre->normal);
        graph.mark_output(pre->roughness);
    }
    const GtaoOutputs ao = passes_->gtao.add(graph, in, pre->depth, pre->normal);
    const auto contact = passes_->contact.add(graph, in, pre->depth);
    const auto cull = passes_->light_cull.add(graph, in, pre->depth);
    const auto opaque =
        passes_->forward.add(graph, in, pre->target_depth, shadow->map, ao.ao, contact->out, cull->grid, punctual_shadow->map);
    const auto sky = passes_->skybox.add(graph, in, pre->target_depth, opaque->hdr);
    // Transmissive surfaces see the opaque scene and the sky as this copy (made only when a drawn
    // material uses transmission); they draw after it, with the blended ones, into the target.
    const TransmissionCopyOutputs behind = passes_->transmission_copy.add(graph, in, sky->hdr);
    const auto transparent = passes_->forward.add_transparent(graph, in, behind.hdr, opaque.data(), behind.copy);
    const FgTexture hdr = passes_->msaa_resolve.add(graph, in, transparent->hdr);
    const rhi::Format format = output.desc().format;
    if (settings.fxaa) {
        const auto tonemap = passes_->tonemap.add(graph, in, hdr, FgTexture{}, FxaaPass::input_desc(in, format).format);
        graph.mark_output(passes_->fxaa.add(graph, in, tonemap->output, out, format)->output);
    } else {
        graph.mark_output(passes_->tonemap.add(graph, in, hdr, out, format)->output);
    }
    if (graph_hook_) graph_hook_(graph);
    graph.compile();
    if (skinning.ran()) {
        current_->posed_serial = current_->gpu->pose_serial();
        current_->posed_by = Skinning::Gpu;
    }
    write_globals(in,
                  (shadow.ran() && in.shadow_light >= 0 ? kFeatureShadows : 0u) | (in.prefiltered ? kFeatureIbl : 0u) |
                      (ao.gtao.ran() ? kFeatureAo : 0u) | (contact.ran() ? kFeatureContactShadows : 0u) |
                      (punctual_shadow.ran() ? kFeaturePunctualShadows : 0u),
                  cull.ran());

    FrameResult result = execute(graph, cpu_start, settings.frames_in_flight == 1, read_output ? &output : nullptr);
    result.passes = raster_report(result.passes, in);
    return result;
}

FrameResult Renderer::render_reference(const CameraView& camera, const RenderSettings& settings, const ReferenceSettings& ref,
                                       const rhi::Texture& output) {
    const auto cpu_start = std::chrono::steady_clock::now();
    const FrameInputs in = frame_inputs(camera, settings, output, true);
    passes_->path_trace.prepare(traced_scene(), environment() ? environment()->cube.get() : nullptr, scene_generation_);
    // Restart the accumulation whenever anything the estimate depends on changed.
    ReferenceKey key{};
    key.view = camera.view;
    key.projection = camera.projection;
    key.position = camera.position;
    key.size = glm::uvec2(in.width, in.height);
    key.mode = glm::uvec4(uint32_t(ref.view) | uint32_t(ref.pixel) << 8, ref.max_bounces, ref.seed, settings.multiscatter ? 1u : 0u);
    key.params = glm::vec4(ref.ao_radius, settings.env_rotation, settings.env_intensity, camera.znear);
    key.ambient = glm::vec4(settings.ambient, 0.0f);
    key.background = settings.background;
    key.lut = glm::uvec2(settings.ibl.lut_size, settings.ibl.lut_samples);
    const bool restart = passes_->path_trace.samples() == 0 || std::memcmp(&key, &reference_key_, sizeof(key)) != 0;
    reference_key_ = key;

    // One graph per dispatch until every pixel holds the new samples (PathTracePass::advance:
    // a dispatch adds at most chunk() samples per pixel); the timers of every dispatch add up.
    passes_->path_trace.begin(ref, restart);
    write_globals(in, in.environment ? kFeatureIbl : 0u);
    FrameResult result;
    for (bool done = false; !done;) {
        FrameGraph graph(pool_);
        const FgTexture out = graph.import("output", output);
        const auto trace = passes_->path_trace.add(graph, in, ref);
        graph.mark_output(passes_->tonemap.add(graph, in, trace->hdr, out, output.desc().format)->output);
        if (graph_hook_) graph_hook_(graph);
        graph.compile();
        FrameResult step = execute(graph, cpu_start, true);
        done = passes_->path_trace.advance();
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

uint32_t Renderer::reference_samples() const { return passes_->path_trace.samples(); }
ReferenceNoise Renderer::reference_noise() { return passes_->path_trace.noise(); }
ReferenceInfo Renderer::reference_info() const { return passes_->path_trace.info(); }
uint64_t Renderer::reference_rays() { return passes_->path_trace.last_rays(); }
uint32_t Renderer::reference_dispatch_limit() const { return passes_->path_trace.chunk(); }
bool Renderer::reference_allocated() const { return passes_->path_trace.prepared(); }
void Renderer::reset_reference() { passes_->path_trace.restart(); }
void Renderer::release_reference() {
    device_.wait_idle();
    passes_->path_trace.release();
    traced_.reset();
}

// The path tracer's BVH is built on the CPU, so it takes the CPU pose (scene::deform_instances)
// of a scene that the raster passes pose themselves: the same equations as the skinning pass,
// computed only when the reference is the view and the pose changed (docs/animation.md).
const scene::Scene& Renderer::traced_scene() {
    if (!current_->gpu->deformation()) return *current_->cpu;
    if (!traced_ || traced_generation_ != scene_generation_) {
        traced_ = std::make_unique<scene::Scene>(*current_->cpu);
        scene::deform_instances(*traced_);
        traced_generation_ = scene_generation_;
    }
    return *traced_;
}

PassNeed Renderer::skinning_need(const RenderSettings& settings) {
    GpuScene& g = *current_->gpu;
    GpuDeformation* d = g.deformation();
    if (!d)
        return PassNeed::no(
            "no skinned or morphed instances left to pose (none in the scene, or posed on the CPU before upload); "
            "nothing of it is allocated");
    const uint64_t serial = g.pose_serial();
    const std::string what = std::to_string(d->posed_count()) + " vertices of " + std::to_string(d->jobs().size()) + " deformed primitives";
    Skinning mode = settings.skinning;
    std::string why;
    if (mode == Skinning::Gpu && g.vertex_buffer().desc().size > kMaxSkinnedVertexBufferBytes) {
        mode = Skinning::Cpu;
        why = "the vertex buffer (" + std::to_string(g.vertex_buffer().desc().size >> 20) + " MiB) is larger than the " +
              std::to_string(kMaxSkinnedVertexBufferBytes >> 20) + " MiB storage buffer every backend binds: " + what + " posed on the CPU";
    }
    if (mode == Skinning::Cpu) {
        if (current_->posed_serial != serial || current_->posed_by != Skinning::Cpu) {
            g.pose_on_cpu(device_, *current_->cpu);
            current_->posed_serial = serial;
            current_->posed_by = Skinning::Cpu;
        }
        return PassNeed::no(why.empty() ? "skinning = cpu: " + what + " posed on the CPU and uploaded" : why);
    }
    if (current_->posed_serial == serial && current_->posed_by == Skinning::Gpu)
        return PassNeed::no("the vertex buffer already holds this pose (" + what + "; nothing moved since the pass last ran)");
    if (!d->has_gpu_buffers()) d->create_gpu_buffers(device_, *current_->cpu);
    d->upload_pose(device_, *current_->cpu);
    return PassNeed::yes(what + " posed on the GPU (per pose only joint matrices and morph weights are uploaded)");
}

}  // namespace hm::renderer
