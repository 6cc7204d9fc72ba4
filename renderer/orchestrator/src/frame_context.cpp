// FrameContext (frame_context.h): what the raster frame and the reference share over one
// device; the frame's views are in frame_inputs.cpp.
#include "frame_context.h"

#include <algorithm>

namespace hm::renderer {
namespace {

// Whether a renderer of `path` on `d` binds material textures as one array, and why.
bool choose_bindless(const rhi::Device& d, BindingPath path, std::string& why) {
    const bool can = d.info().bindless;
    if (path == BindingPath::Groups) {
        why = "material groups (BindingPath::Groups, hm_render --binding groups): one group of five textures per material";
        return false;
    }
    if (!can) {
        // The device says what it lacks ("no descriptor indexing", "no GL_ARB_bindless_texture").
        const std::string lacks = d.info().bindless_note.empty()
                                      ? "the backend has no texture arrays (DeviceInfo::bindless false)"
                                      : "the device has " + d.info().bindless_note + " (DeviceInfo::bindless false)";
        if (path == BindingPath::Bindless)
            throw rhi::Error(rhi::ErrorCode::Unsupported, "Renderer: binding bindless: " + lacks + "; use --binding groups or auto",
                             "bindless texture arrays");
        why = "material groups: " + lacks;
        return false;
    }
    why = std::string(path == BindingPath::Bindless ? "bindless (BindingPath::Bindless)"
                                                    : "bindless: the device has " + d.info().bindless_note) +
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
               .texture_type = rhi::TextureType::Tex2DArray},
              // The irradiance probe grid (RenderSettings::probes), or a stand-in of no probes.
              {.binding = 11, .type = BindingType::StorageBuffer, .stages = rhi::kStageFragment}},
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

}  // namespace

FrameContext::FrameContext(rhi::Device& d, BindingPath binding)
    : device(d), bindless(choose_bindless(d, binding, binding_reason)), shaders(d), layouts(make_layouts(d, bindless)), pool(d) {
    shaders.set_bindless(bindless);
    passes = std::make_unique<Passes>(PassServices{device, shaders, layouts});
    no_punctual_lights_ =
        device.create_buffer({.size = sizeof(GPUPunctualLight), .usage = rhi::kBufferStorage, .name = "no punctual lights"});
    no_visible_list_ = device.create_buffer({.size = 4, .usage = rhi::kBufferStorage, .name = "no visible-instance list"});
}

std::vector<std::string> FrameContext::reload_shaders(const std::filesystem::path& source_dir) {
    auto errors = shaders.reload(source_dir);
    if (shaders.generation() != shader_generation_) {
        shader_generation_ = shaders.generation();
        passes->rebuild();
    }
    return errors;
}

const rhi::BindGroup& FrameContext::begin_frame(ResidentScene& scene, uint32_t frames_in_flight) {
    if (frames_in_flight < 1 || frames_in_flight > 3)
        throw rhi::Error("Renderer::render: frames_in_flight " + std::to_string(frames_in_flight) + " is not 1, 2 or 3");
    if (global_ubos_.size() != frames_in_flight) {
        // A new count: the old slots may still be read by frames in flight.
        device.wait_idle();
        global_ubos_.clear();
        for (uint32_t i = 0; i < frames_in_flight; ++i)
            global_ubos_.push_back(device.create_buffer({.size = sizeof(GlobalUBO),
                                                         .usage = rhi::kBufferUniform,
                                                         .memory = rhi::Memory::Upload,
                                                         .name = "global UBO (frame slot " + std::to_string(i) + ")"}));
        frame_slots_ = rhi::FrameRing(frames_in_flight);
        ++slots_generation_;
    }
    ResidentScene& r = scene;
    const uint64_t culler = r.culler ? r.culler_serial : 0;
    if (r.frame_groups_generation != slots_generation_ || r.frame_groups_culler != culler) {
        if (!r.frame_groups.empty()) device.wait_idle();  // a frame in flight may still bind them
        r.frame_groups.clear();
        for (uint32_t i = 0; i < frames_in_flight; ++i)
            r.frame_groups.push_back(device.create_bind_group(
                {.layout = layouts.frame.get(),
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
    return *r.frame_groups[frame_slots_.next(device)];
}

void FrameContext::write_globals(ResidentScene& scene, const FrameInputs& in, uint32_t feature_flags, bool light_grid) {
    const scene::Scene& s = *scene.cpu;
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
    const IblEnvironment* env = scene.ibl.get();
    for (int i = 0; i < 9; ++i) g.ibl_sh[i] = env ? env->sh[i] : glm::vec4(0.0f);
    const uint32_t mips = env ? env->prefiltered_mips : 0u;
    g.ao_params =
        glm::vec4(float(settings.ao.specular_occlusion), settings.ao.multi_bounce ? 1.0f : 0.0f, mips > 0 ? float(mips - 1) : 0.0f, 0.0f);
    g.contact_params = glm::vec4(float(settings.contact.steps), settings.contact.length, settings.contact.thickness, 0.0f);
    g.ibl_rotation = settings.env_rotation + (s.environment ? s.environment->rotation : 0.0f);
    g.ibl_intensity = settings.env_intensity * (s.environment ? s.environment->intensity : 1.0f);
    g.tonemap_operator = uint32_t(settings.tonemap);
    g.punctual = glm::uvec4(scene.gpu->punctual_light_count(), light_grid ? 1u : 0u, (in.width + kLightTile - 1) / kLightTile, 0u);
    const PunctualShadowSettings& ps = settings.punctual_shadow;
    const float margin = 1.0f + 2.0f * float(ps.pcf_radius + 2) / float(std::max(ps.resolution, 8u));
    g.punctual_shadow_params =
        glm::vec4(ps.normal_offset, float(std::max(ps.pcf_radius, 0)), 1.0f / float(std::max(ps.resolution, 1u)), margin);
    for (uint32_t i = 0; i < kMaxPunctualShadowLayers; ++i) g.punctual_shadow_vp[i] = in.punctual_shadow_vp[i];
    // Each light's first layer this frame (-1: unshadowed), in the light buffer.
    if (scene.gpu->punctual_light_count() > 0) {
        std::vector<float> layers(scene.gpu->punctual_light_count(), -1.0f);
        if ((feature_flags & kFeaturePunctualShadows) != 0u)
            for (const PunctualShadowSlot& slot : in.punctual_shadows) layers[slot.light] = float(slot.first_layer);
        scene.gpu->set_punctual_shadow_layers(device, layers);
    }
    device.write_buffer(*global_ubos_[frame_slots_.slot()], 0, std::as_bytes(std::span(&g, 1)));
}

FrameResult FrameContext::execute(FrameGraph& graph, std::chrono::steady_clock::time_point cpu_start, bool wait,
                                  const rhi::Texture* read_back) {
    auto cmd = device.begin_commands();
    graph.execute(*cmd);
    if (read_back) cmd->read_texture(*read_back);
    FrameResult result{.passes = graph.report()};
    result.submission = device.submit(*cmd);
    frame_slots_.submitted(result.submission);
    result.cpu_submit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - cpu_start).count();
    if (wait) complete(result);
    return result;
}

void FrameContext::complete(FrameResult& frame, std::chrono::milliseconds timeout) {
    if (frame.complete) return;
    device.wait(frame.submission, timeout);
    frame.timers = device.timer_results(frame.submission);
    auto readbacks = device.take_readbacks(frame.submission);
    if (!readbacks.empty()) frame.pixels = std::move(readbacks.front());
    frame.complete = true;
}

}  // namespace hm::renderer
