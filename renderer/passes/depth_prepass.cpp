#include "depth_prepass.h"

#include <tuple>

namespace hm::renderer {

void DepthPrepass::rebuild_pipelines() {
    for (auto& path : opaque_)
        for (auto& v : path) v.clear();
    for (auto& path : masked_)
        for (auto& v : path) v.clear();
}

std::unique_ptr<rhi::Pipeline> DepthPrepass::build(const DrawBatch& batch, bool masked, bool with_normals, bool gpu) {
    rhi::GraphicsPipelineDesc d;
    d.samples = samples_;
    d.vertex = &s_.shaders.get(gpu ? "depth_prepass_gpu_cull.vert" : "depth_prepass.vert");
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
    d.name =
        std::string("depth prepass ") + (masked ? "masked" : "opaque") + (with_normals ? " +normals" : "") + (gpu ? " (GPU-culled)" : "");
    return s_.device.create_graphics_pipeline(d);
}

FgPass<PrepassOutputs> DepthPrepass::add(FrameGraph& graph, const FrameInputs& in, bool with_normals, bool sampled_depth) {
    const bool any_geometry = in.scene && !in.scene->empty();
    return graph.add_pass<PrepassOutputs>(
        "depth_prepass", PassKind::Render,
        PassNeed::yes(any_geometry ? "opaque/masked geometry needs depth for the EQUAL forward pass; in view: " +
                                         draw_counts({in.draws->camera}, in.scene->instance_count())
                                   : "clears depth (empty scene)"),
        [&](PassBuilder& b, PrepassOutputs& out) {
            const uint32_t n = in.settings.msaa;
            // Without MSAA each target is the sampled one; with it each is rendered
            // multisampled and resolved into the single-sample target of the same name.
            // {attachment, sampled}: the same texture without MSAA.
            auto target = [&](const std::string& name, rhi::Format format, std::array<float, 4> clear,
                              bool resolve) -> std::pair<FgTexture, FgTexture> {
                const bool depth = rhi::is_depth(format);
                const std::string attachment = n == 1 ? name : name + "_msaa";
                const FgTexture t = depth ? b.create_depth(attachment, frame_target(in, format, n), clear[0])
                                          : b.create_color(attachment, frame_target(in, format, n), clear);
                return {t, n == 1 || !resolve ? t : b.create_resolve(t, name, frame_target(in, format, 1))};
            };
            // No pass samples the depth: no resolve (and no resolved texture) under MSAA.
            std::tie(out.target_depth, out.depth) = target("depth", rhi::Format::D32F, {0.0f, 0, 0, 0}, sampled_depth);
            if (with_normals) {
                out.normal = target("prepass_normal", rhi::Format::RGB10A2, {0.5f, 0.5f, 0.5f, 0.0f}, true).second;
                out.roughness = target("prepass_roughness", rhi::Format::R8, {0, 0, 0, 0}, true).second;
            }
        },
        [this, in, with_normals](rhi::CommandList& cmd, const PassContext&, const PrepassOutputs&) {
            if (!in.scene || in.scene->empty()) return;
            if (samples_ != in.settings.msaa) {
                rebuild_pipelines();
                samples_ = in.settings.msaa;
            }
            const GpuScene& scene = *in.scene;
            cmd.set_vertex_buffer(0, scene.vertex_buffer());
            cmd.set_index_buffer(scene.index_buffer(), rhi::IndexType::U32);
            const int w = with_normals ? 1 : 0;
            const bool gpu = in.draws->camera.gpu != nullptr;
            for (bool masked : {false, true}) {
                const auto mode = masked ? scene::AlphaMode::Mask : scene::AlphaMode::Opaque;
                auto& variants = masked ? masked_[gpu][w] : opaque_[gpu][w];
                draw_batches(
                    cmd, scene, in.draws->camera, masked || with_normals ? 1 : -1,
                    [&](const DrawBatch& batch) { return batch.alpha == mode && !batch.transmission; },
                    [&](const DrawBatch& batch) -> const rhi::Pipeline& {
                        return variants.get(batch, [&](const DrawBatch& b) { return build(b, masked, with_normals, gpu); });
                    },
                    [&] { cmd.set_bind_group(0, *in.frame_group); });
            }
        });
}

}  // namespace hm::renderer
