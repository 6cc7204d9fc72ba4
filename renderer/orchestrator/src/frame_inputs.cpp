// The inputs of a frame (FrameContext::frame_inputs): the views it draws and what each view
// draws, culled on the CPU or on the GPU, the shadow cascades of its directional light and the
// punctual lights that get shadow layers. The raster frame and the reference share them.
#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "frame_context.h"

namespace hm::renderer {
namespace {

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

// The views a scene's culler must hold: the camera, the cascades of a directional light (any:
// an animated intensity may make one cast), and the punctual layers its point and spot lights
// can take.
uint32_t gpu_cull_views(const scene::Scene& s) {
    uint32_t punctual = 0;
    for (const auto& l : s.punctual_lights) punctual += l.type == scene::PunctualLightType::Spot ? 1u : 6u;
    return 1 + (s.directional_lights.empty() ? 0u : kMaxCascades) + std::min(punctual, kMaxPunctualShadowLayers);
}

}  // namespace

// Which punctual lights get shadow layers this frame (PunctualShadowSettings): those whose
// range sphere meets the view frustum and the scene bounds, most important first, while the
// budget lasts; a light that does not fit is skipped and a smaller one may still fit.
void FrameContext::choose_punctual_shadows(FrameInputs& in) const {
    const scene::Scene& s = *in.cpu_scene;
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
std::shared_ptr<const FrameDraws> FrameContext::cull_views(ResidentScene& scene, const FrameInputs& in, bool gpu, std::string path) {
    auto out = std::make_shared<FrameDraws>();
    const GpuScene& g = *in.scene;
    const scene::Scene& s = *in.cpu_scene;
    const bool cull = in.settings.cull_views;
    out->path = std::move(path);
    if (gpu) {
        out->gpu = scene.culler.get();
        gpu_view_names_.clear();
    }
    // The sub-pixel test's snapping margin is the device's (DeviceInfo::subpixel_bits).
    const float snap = snap_margin(device.info().subpixel_bits);
    const auto draws = [&](CullVolume v, std::string name) {
        v.snap = snap;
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

bool FrameContext::use_gpu_culling(ResidentScene& scene, const RenderSettings& settings, std::string& why) {
    const GpuScene& g = *scene.gpu;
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
    } else if (!gpu_cull_supported(device.info()) || !g.cullable()) {
        const std::string cannot = !g.cullable()
                                       ? "the scene's skinned or morphed instances have bounds only their posed vertices give"
                                       : "device '" + device.info().device_name +
                                             "' does not read first_instance from indirect records (DeviceInfo::indirect_first_instance)";
        if (settings.culling == GpuCulling::Gpu) throw rhi::Error("Renderer::render: culling gpu: " + cannot);
        why = "culling on the CPU: " + cannot;
    } else if (settings.culling == GpuCulling::Auto && g.instance_count() < kGpuCullThreshold) {
        why = "culling on the CPU: " + n + ", fewer than kGpuCullThreshold (" + std::to_string(kGpuCullThreshold) + ")";
    } else {
        gpu = true;
        why = settings.culling == GpuCulling::Gpu
                  ? "culling on the GPU (RenderSettings::culling gpu), " + n
                  : "culling on the GPU: " + n + ", at least kGpuCullThreshold (" + std::to_string(kGpuCullThreshold) + ")";
    }
    if (gpu && !scene.culler) {
        scene.culler = std::make_unique<GpuCuller>(device, shaders.get("instance_cull.comp"), g.instance_bounds(), g.batches(),
                                                   gpu_cull_views(*scene.cpu), gpu_cull_capacity);
        ++scene.culler_serial;
    }
    return gpu;
}

std::vector<std::pair<std::string, uint32_t>> FrameContext::gpu_cull_counts(ResidentScene* scene) {
    std::vector<std::pair<std::string, uint32_t>> out;
    if (!scene || !scene->culler || gpu_view_names_.empty()) return out;
    device.wait_idle();
    const std::vector<uint32_t> counts = scene->culler->last_counts();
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

FrameInputs FrameContext::frame_inputs(ResidentScene& scene, uint64_t environment_generation, const CameraView& camera,
                                       const RenderSettings& settings, const rhi::Texture& output, bool lit) {
    FrameInputs in;
    in.scene = scene.gpu.get();
    in.cpu_scene = scene.cpu.get();
    std::string cull_path;
    const bool gpu_cull = use_gpu_culling(scene, settings, cull_path);  // before the frame groups, which bind its list
    in.frame_group = &begin_frame(scene, settings.frames_in_flight);
    in.environment = scene.ibl ? scene.ibl->cube.get() : nullptr;
    in.environment_visible = !in.cpu_scene->environment || in.cpu_scene->environment->visible;
    // The split-sum LUT serves every lit frame, not only IBL: its E(NdotV, roughness) is the
    // multiple-scattering compensation of direct light too, and the specular albedo that
    // weights the ambient diffuse term.
    if (lit) {
        if (!brdf_lut || lut_settings_.lut_size != settings.ibl.lut_size || lut_settings_.lut_samples != settings.ibl.lut_samples) {
            brdf_lut = bake_brdf_lut(device, shaders, settings.ibl);
            lut_settings_ = settings.ibl;
            lut_generation_ = pool.new_generation();
        }
        in.brdf_lut = brdf_lut.get();
        in.lut_generation = lut_generation_;
    }
    if (const auto* env = scene.ibl.get()) in.prefiltered = env->prefiltered.get();
    in.environment_generation = environment_generation;
    in.settings = settings;
    in.settings.shadow.cascades = std::clamp(settings.shadow.cascades, 1u, kMaxCascades);
    // MSAA: a count the device lacks is an error, never a silent clamp (settings.h). Asked before
    // anything is made, through the RHI's one check of sample counts.
    rhi::check_sample_count(device.info(), settings.msaa, true, true, "Renderer::render: msaa " + std::to_string(settings.msaa));
    in.camera = camera;
    in.width = output.width();
    in.height = output.height();
    in.shadow_light = find_shadow_light(*scene.cpu);
    choose_punctual_shadows(in);
    in.draws = cull_views(scene, in, gpu_cull, std::move(cull_path));
    return in;
}

}  // namespace hm::renderer
