#include "depth_prepass.h"

namespace hm::renderer {

void DepthPrepass::rebuild_pipelines() {
    for (auto& v : opaque_) v.clear();
    for (auto& v : masked_) v.clear();
}

std::unique_ptr<rhi::Pipeline> DepthPrepass::build(const DrawBatch& batch, bool masked, bool with_normals) {
    rhi::GraphicsPipelineDesc d;
    d.vertex = &s_.shaders.get("depth_prepass.vert");
    // Without normal outputs, opaque draws need no fragment shader at all and masked draws
    // only the alpha test (shadow_masked.frag reads the same first two varyings).
    if (with_normals)
        d.fragment = &s_.shaders.get(masked ? "depth_prepass_masked.frag" : "depth_prepass.frag");
    else if (masked)
        d.fragment = &s_.shaders.get("shadow_masked.frag");
    set_scene_vertex_layout(d);
    if (d.fragment)
        d.layout = {.groups = {s_.layouts.frame.get(), s_.layouts.material.get()}};
    else
        d.layout = {.groups = {s_.layouts.frame.get()}};
    set_batch_raster_state(d, batch);
    d.depth = {.test = true, .write = true, .compare = rhi::CompareOp::Greater};
    d.depth_format = rhi::Format::D32F;
    if (with_normals) d.color_formats = {rhi::Format::RGB10A2, rhi::Format::R8};
    d.name = std::string("depth prepass ") + (masked ? "masked" : "opaque") + (with_normals ? " +normals" : "");
    return s_.device.create_graphics_pipeline(d);
}

FgPass<PrepassOutputs> DepthPrepass::add(FrameGraph& graph, const FrameInputs& in, bool with_normals) {
    const bool any_geometry = in.scene && !in.scene->empty();
    return graph.add_pass<PrepassOutputs>(
        "depth_prepass", PassKind::Render,
        PassNeed::yes(any_geometry ? "opaque/masked geometry needs depth for the EQUAL forward pass" : "clears depth (empty scene)"),
        [&](PassBuilder& b, PrepassOutputs& out) {
            const rhi::TextureDesc base{.width = in.width, .height = in.height, .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled};
            rhi::TextureDesc depth = base;
            depth.format = rhi::Format::D32F;
            out.depth = b.create_depth("depth", depth, 0.0f);
            if (with_normals) {
                rhi::TextureDesc n = base, r = base;
                n.format = rhi::Format::RGB10A2;
                r.format = rhi::Format::R8;
                out.normal = b.create_color("prepass_normal", n, {0.5f, 0.5f, 0.5f, 0.0f});
                out.roughness = b.create_color("prepass_roughness", r);
            }
        },
        [this, in, with_normals](rhi::CommandList& cmd, const PassContext&, const PrepassOutputs&) {
            if (!in.scene || in.scene->empty()) return;
            const GpuScene& scene = *in.scene;
            cmd.set_vertex_buffer(0, scene.vertex_buffer());
            cmd.set_index_buffer(scene.index_buffer(), rhi::IndexType::U32);
            const int w = with_normals ? 1 : 0;
            for (bool masked : {false, true}) {
                const auto mode = masked ? scene::AlphaMode::Mask : scene::AlphaMode::Opaque;
                auto& variants = masked ? masked_[w] : opaque_[w];
                draw_batches(
                    cmd, scene, masked || with_normals ? 1 : -1, [&](const DrawBatch& batch) { return batch.alpha == mode; },
                    [&](const DrawBatch& batch) -> const rhi::Pipeline& {
                        return variants.get(batch, [&](const DrawBatch& b) { return build(b, masked, with_normals); });
                    },
                    [&] { cmd.set_bind_group(0, *in.frame_group); });
            }
        });
}

}  // namespace hm::renderer
