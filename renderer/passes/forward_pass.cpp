#include "forward_pass.h"

namespace hm::renderer {

ForwardPass::ForwardPass(PassServices s) : s_(s) {
    shadow_sampler_ = s_.device.create_sampler({.min_filter = rhi::Filter::Linear, .mag_filter = rhi::Filter::Linear, .mip_filter = rhi::Filter::Nearest,
                                                .wrap_u = rhi::Wrap::ClampToEdge, .wrap_v = rhi::Wrap::ClampToEdge, .wrap_w = rhi::Wrap::ClampToEdge,
                                                .max_lod = 0.0f, .compare = rhi::CompareOp::GreaterOrEqual, .name = "shadow compare"});
    no_shadow_ = s_.device.create_texture({.type = rhi::TextureType::Tex2DArray, .format = rhi::Format::D32F, .width = 1, .height = 1,
                                           .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget, .name = "no shadow map"});
}

void ForwardPass::rebuild_pipelines() {
    opaque_.clear();
    blended_.clear();
}

std::unique_ptr<rhi::Pipeline> ForwardPass::build(const DrawBatch& batch, bool blended) {
    rhi::GraphicsPipelineDesc d;
    d.vertex = &s_.shaders.get("forward.vert");
    d.fragment = &s_.shaders.get("forward.frag");
    set_scene_vertex_layout(d);
    d.layout = {.groups = {s_.layouts.frame.get(), s_.layouts.material.get(), s_.layouts.forward_inputs.get()}};
    set_batch_raster_state(d, batch);
    d.color_formats = {rhi::Format::RGBA16F};
    d.depth_format = rhi::Format::D32F;
    if (blended) {
        d.depth = {.test = true, .write = false, .compare = rhi::CompareOp::GreaterOrEqual};
        d.blend = {{.enable = true, .src_color = rhi::BlendFactor::SrcAlpha, .dst_color = rhi::BlendFactor::OneMinusSrcAlpha,
                    .src_alpha = rhi::BlendFactor::One, .dst_alpha = rhi::BlendFactor::OneMinusSrcAlpha}};
    } else {
        d.depth = {.test = true, .write = false, .compare = rhi::CompareOp::Equal};
    }
    d.name = blended ? "forward blended" : "forward";
    return s_.device.create_graphics_pipeline(d);
}

const rhi::BindGroup& ForwardPass::inputs_group(const rhi::Texture* shadow_map) {
    if (!shadow_map) shadow_map = no_shadow_.get();
    // Made every frame: the shadow map may have been reallocated (quality change), possibly at
    // the same address, so a cached group could point at a freed texture.
    group_ = s_.device.create_bind_group({.layout = s_.layouts.forward_inputs.get(),
                                          .entries = {{.binding = 0, .texture = shadow_map, .sampler = shadow_sampler_.get()}},
                                          .name = "forward inputs"});
    return *group_;
}

FgTexture ForwardPass::add(FrameGraph& graph, const FrameInputs& in, FgTexture depth, FgTexture shadow_map) {
    FgTexture hdr;
    // The stand-in is declared like any input so the backend puts it in a sampled layout.
    const FgTexture stand_in = graph.import("no_shadow_map", *no_shadow_);
    graph.add_pass(
        "forward", PassKind::Render, PassNeed::yes("shades every visible surface"),
        [&](PassBuilder& b) {
            hdr = b.create_color("hdr", {.format = rhi::Format::RGBA16F, .width = in.width, .height = in.height,
                                         .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled},
                                 {in.settings.background.r, in.settings.background.g, in.settings.background.b, in.settings.background.a});
            b.read_depth_attachment(depth);
            if (shadow_map.valid()) b.sample(shadow_map, /*optional=*/true);
            b.sample(stand_in);
        },
        [this, in, shadow_map](rhi::CommandList& cmd, const PassContext& ctx) {
            if (!in.scene || in.scene->empty()) return;
            const GpuScene& scene = *in.scene;
            const rhi::Texture* map = ctx.texture(shadow_map);
            const rhi::BindGroup& inputs = inputs_group(map);
            cmd.set_vertex_buffer(0, scene.vertex_buffer());
            cmd.set_index_buffer(scene.index_buffer(), rhi::IndexType::U32);
            for (bool blended : {false, true}) {
                const rhi::Pipeline* bound = nullptr;
                for (const auto& batch : scene.batches()) {
                    if ((batch.alpha == scene::AlphaMode::Blend) != blended) continue;
                    auto& variants = blended ? blended_ : opaque_;
                    const rhi::Pipeline& p = variants.get(batch, [&](const DrawBatch& b) { return build(b, blended); });
                    if (&p != bound) {
                        cmd.set_pipeline(p);
                        cmd.set_bind_group(0, *in.frame_group);
                        cmd.set_bind_group(2, inputs);
                        bound = &p;
                    }
                    cmd.set_bind_group(1, scene.material_group(batch.material));
                    for (const auto& d : batch.draws) cmd.draw_indexed(d.index_count, d.instance_count, d.first_index, d.vertex_offset, d.first_instance);
                }
            }
        });
    return hdr;
}

}  // namespace hm::renderer
