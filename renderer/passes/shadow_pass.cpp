#include "shadow_pass.h"

namespace hm::renderer {

PassNeed ShadowPass::need(const FrameInputs& in) {
    if (debug_mode_skips_lighting(in.settings.debug_mode))
        return PassNeed::no(std::string("debug mode '") + to_string(in.settings.debug_mode) + "' shows no lighting");
    if (!in.settings.shadow.enabled) return PassNeed::no("shadows are off (ShadowSettings::enabled, hm_render --no-shadows)");
    if (in.shadow_light < 0) return PassNeed::no("no shadow-casting directional light");
    if (!in.scene || in.scene->empty()) return PassNeed::no("no geometry to cast shadows");
    return PassNeed::yes("directional light " + std::to_string(in.shadow_light) +
                         " casts shadows; casters per cascade: " + draw_counts(in.draws->cascades, in.scene->instance_count()));
}

void ShadowPass::rebuild_pipelines() {
    for (auto& p : opaque_) p.reset();
    for (auto& p : masked_) p.reset();
}

rhi::GraphicsPipelineDesc ShadowPass::caster_desc(const char* name, bool gpu) const {
    rhi::GraphicsPipelineDesc d;
    d.vertex = &s_.shaders.get(gpu ? "shadow_gpu_cull.vert" : "shadow.vert");
    set_scene_vertex_layout(d);
    d.layout = {.groups = {s_.layouts.frame.get()}, .push_constant_size = sizeof(ShadowPush)};
    // Casters are drawn double-sided: thin and open meshes still cast, and mirrored
    // instances need no variant. Depth clamp keeps casters behind the near plane.
    d.cull = rhi::CullMode::None;
    d.depth = {.test = true,
               .write = true,
               .compare = rhi::CompareOp::Greater,
               .bias_constant = -built_for_.depth_bias_constant,
               .bias_slope = -built_for_.depth_bias_slope,
               .clamp = true};
    d.depth_format = rhi::Format::D32F;
    d.name = std::string(name) + (gpu ? " (GPU-culled)" : "");
    return d;
}

const rhi::Pipeline& ShadowPass::opaque(bool gpu) {
    if (!opaque_[gpu]) opaque_[gpu] = s_.device.create_graphics_pipeline(caster_desc("shadow opaque (depth only)", gpu));
    return *opaque_[gpu];
}

const rhi::Pipeline& ShadowPass::masked(bool gpu) {
    if (!masked_[gpu]) {
        rhi::GraphicsPipelineDesc d = caster_desc("shadow masked", gpu);
        d.fragment = &s_.shaders.get("shadow_masked.frag");
        d.layout.groups.push_back(s_.layouts.material.get());
        masked_[gpu] = s_.device.create_graphics_pipeline(d);
    }
    return *masked_[gpu];
}

void ShadowPass::draw_casters(rhi::CommandList& cmd, const FrameInputs& in, const ViewDraws& view, const ShadowPush& push) {
    const GpuScene& scene = *in.scene;
    cmd.set_vertex_buffer(0, scene.vertex_buffer());
    cmd.set_index_buffer(scene.index_buffer(), rhi::IndexType::U32);
    // Opaque first (depth only), then masked and blended; push constants do not survive
    // set_pipeline, so push after each. BLEND casters are alpha-tested at kBlendShadowCutoff
    // (their material's alpha_cutoff, gpu_scene.cpp): a shadow map holds one occluder depth, so
    // a surface either casts or does not.
    const auto bind = [&] {
        cmd.set_bind_group(0, *in.frame_group);
        cmd.push_constants(&push, sizeof(push));
    };
    // Points and lines cast no shadow (the raster draws them; a one-pixel line is no occluder).
    const bool gpu = view.gpu != nullptr;
    draw_batches(
        cmd, scene, view, -1,
        [](const DrawBatch& b) { return b.alpha == scene::AlphaMode::Opaque && b.topology == scene::Topology::Triangles; },
        [&](const DrawBatch&) -> const rhi::Pipeline& { return opaque(gpu); }, bind);
    draw_batches(
        cmd, scene, view, 1,
        [](const DrawBatch& b) { return b.alpha != scene::AlphaMode::Opaque && b.topology == scene::Topology::Triangles; },
        [&](const DrawBatch&) -> const rhi::Pipeline& { return masked(gpu); }, bind);
}

PassNeed ShadowPass::need_punctual(const FrameInputs& in) {
    const size_t n = in.cpu_scene ? in.cpu_scene->punctual_lights.size() : 0;
    if (n == 0) return PassNeed::no("no point or spot lights (KHR_lights_punctual) in the scene");
    if (debug_mode_skips_lighting(in.settings.debug_mode))
        return PassNeed::no(std::string("debug mode '") + to_string(in.settings.debug_mode) + "' shows no lighting");
    if (!in.settings.punctual_shadow.enabled || !in.settings.shadow.enabled)
        return PassNeed::no("punctual shadows are off (PunctualShadowSettings::enabled, hm_render --no-shadows)");
    if (!in.scene || (!in.scene->has(scene::AlphaMode::Opaque) && !in.scene->has(scene::AlphaMode::Mask)))
        return PassNeed::no("no opaque or masked geometry to cast shadows");
    if (in.punctual_shadow_visible == 0)
        return PassNeed::no("no point or spot light's range meets both the view and the scene bounds: no visible receiver");
    if (in.punctual_shadows.empty())
        return PassNeed::no("the punctual shadow budget (" + std::to_string(in.settings.punctual_shadow.budget) +
                            " layers) fits none of the " + std::to_string(in.punctual_shadow_visible) +
                            " lights that reach a visible receiver");
    return PassNeed::yes(std::to_string(in.punctual_shadows.size()) + " of " + std::to_string(in.punctual_shadow_visible) +
                         " point/spot lights reaching a visible receiver cast shadows (" + std::to_string(in.punctual_shadow_layers) +
                         " of " + std::to_string(in.settings.punctual_shadow.budget) +
                         " budgeted layers); casters per layer: " + draw_counts(in.draws->punctual, in.scene->instance_count()));
}

FgPass<ShadowData> ShadowPass::add_punctual(FrameGraph& graph, const FrameInputs& in) {
    const PunctualShadowSettings& ps = in.settings.punctual_shadow;
    return graph.add_pass<ShadowData>(
        "punctual_shadow", PassKind::Render, need_punctual(in),
        [&](PassBuilder& b, ShadowData& data) {
            data.map = b.create_layered_depth("punctual_shadow_map", {.type = rhi::TextureType::Tex2DArray,
                                                                      .format = rhi::Format::D32F,
                                                                      .width = ps.resolution,
                                                                      .height = ps.resolution,
                                                                      .layers = std::max(in.punctual_shadow_layers, 1u),
                                                                      .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled});
        },
        [this, in](rhi::CommandList& cmd, const PassContext& ctx, const ShadowData& data) {
            for (uint32_t layer = 0; layer < in.punctual_shadow_layers; ++layer) {
                ctx.begin_depth_layer(cmd, data.map, layer, "punctual shadow layer " + std::to_string(layer));
                draw_casters(cmd, in, in.draws->punctual_layer(layer), ShadowPush{{layer, 1, 0, 0}});
                cmd.end_render_pass();
            }
        });
}

FgPass<ShadowData> ShadowPass::add(FrameGraph& graph, const FrameInputs& in) {
    const ShadowSettings& ss = in.settings.shadow;
    if (ss.depth_bias_constant != built_for_.depth_bias_constant || ss.depth_bias_slope != built_for_.depth_bias_slope) {
        built_for_ = ss;
        rebuild_pipelines();
    }
    return graph.add_pass<ShadowData>(
        "shadow", PassKind::Render, need(in),
        [&](PassBuilder& b, ShadowData& data) {
            data.map = b.create_layered_depth("shadow_map", {.type = rhi::TextureType::Tex2DArray,
                                                             .format = rhi::Format::D32F,
                                                             .width = ss.resolution,
                                                             .height = ss.resolution,
                                                             .layers = ss.cascades,
                                                             .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled});
        },
        [this, in](rhi::CommandList& cmd, const PassContext& ctx, const ShadowData& data) {
            for (uint32_t c = 0; c < in.settings.shadow.cascades; ++c) {
                ctx.begin_depth_layer(cmd, data.map, c, "shadow cascade " + std::to_string(c));
                draw_casters(cmd, in, in.draws->cascade(c), ShadowPush{{c, 0, 0, 0}});
                cmd.end_render_pass();
            }
        });
}

}  // namespace hm::renderer
