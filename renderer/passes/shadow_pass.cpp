#include "shadow_pass.h"

namespace hm::renderer {

PassNeed ShadowPass::need(const FrameInputs& in) {
    if (debug_mode_skips_lighting(in.settings.debug_mode))
        return PassNeed::no(std::string("debug mode '") + to_string(in.settings.debug_mode) + "' shows no lighting");
    if (!in.settings.shadow.enabled) return PassNeed::no("shadows are off (ShadowSettings::enabled, hm_render --no-shadows)");
    if (in.shadow_light < 0) return PassNeed::no("no shadow-casting directional light");
    if (!in.scene || in.scene->empty()) return PassNeed::no("no geometry to cast shadows");
    return PassNeed::yes("directional light " + std::to_string(in.shadow_light) + " casts shadows");
}

void ShadowPass::rebuild_pipelines() {
    opaque_.reset();
    masked_.reset();
}

rhi::GraphicsPipelineDesc ShadowPass::caster_desc(const char* name) const {
    rhi::GraphicsPipelineDesc d;
    d.vertex = &s_.shaders.get("shadow.vert");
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
    d.name = name;
    return d;
}

const rhi::Pipeline& ShadowPass::opaque() {
    if (!opaque_) opaque_ = s_.device.create_graphics_pipeline(caster_desc("shadow opaque (depth only)"));
    return *opaque_;
}

const rhi::Pipeline& ShadowPass::masked() {
    if (!masked_) {
        rhi::GraphicsPipelineDesc d = caster_desc("shadow masked");
        d.fragment = &s_.shaders.get("shadow_masked.frag");
        d.layout.groups.push_back(s_.layouts.material.get());
        masked_ = s_.device.create_graphics_pipeline(d);
    }
    return *masked_;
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
            const GpuScene& scene = *in.scene;
            for (uint32_t c = 0; c < in.settings.shadow.cascades; ++c) {
                ctx.begin_depth_layer(cmd, data.map, c, "shadow cascade " + std::to_string(c));
                cmd.set_vertex_buffer(0, scene.vertex_buffer());
                cmd.set_index_buffer(scene.index_buffer(), rhi::IndexType::U32);
                const ShadowPush push{{c, 0, 0, 0}};
                // Opaque first (depth only), then masked and blended; push constants do not
                // survive set_pipeline, so push after each. BLEND casters are alpha-tested at
                // kBlendShadowCutoff (their material's alpha_cutoff, gpu_scene.cpp): a shadow
                // map holds one occluder depth, so a surface either casts or does not.
                const auto bind = [&] {
                    cmd.set_bind_group(0, *in.frame_group);
                    cmd.push_constants(&push, sizeof(push));
                };
                draw_batches(
                    cmd, scene, -1, [](const DrawBatch& b) { return b.alpha == scene::AlphaMode::Opaque; },
                    [&](const DrawBatch&) -> const rhi::Pipeline& { return opaque(); }, bind);
                draw_batches(
                    cmd, scene, 1, [](const DrawBatch& b) { return b.alpha != scene::AlphaMode::Opaque; },
                    [&](const DrawBatch&) -> const rhi::Pipeline& { return masked(); }, bind);
                cmd.end_render_pass();
            }
        });
}

}  // namespace hm::renderer
