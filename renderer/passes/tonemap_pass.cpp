#include "tonemap_pass.h"

namespace hm::renderer {

TonemapPass::TonemapPass(PassServices s) : s_(s) { sampler_ = s_.device.create_sampler(nearest_clamp("tonemap")); }

FgPass<TonemapData> TonemapPass::add(FrameGraph& graph, const FrameInputs& in, FgTexture hdr, FgTexture output, rhi::Format output_format) {
    return graph.add_pass<TonemapData>(
        "tonemap", PassKind::Render, PassNeed::yes("HDR to display output"),
        [&](PassBuilder& b, TonemapData& data) {
            b.sample(hdr);
            data.hdr = hdr;
            // No output given: an intermediate "ldr" target that a post pass (FXAA) reads.
            data.output = output.valid() ? b.write_color(output) : b.create_color("ldr", frame_target(in, output_format, 1));
        },
        [this, in, output_format](rhi::CommandList& cmd, const PassContext& ctx, const TonemapData& data) {
            if (!pipeline_ || pipeline_format_ != output_format) {
                rhi::GraphicsPipelineDesc d;
                d.vertex = &s_.shaders.get("fullscreen.vert");
                d.fragment = &s_.shaders.get("tonemapping.frag");
                d.layout = {.groups = {s_.layouts.frame.get(), nullptr, s_.layouts.tonemap_inputs.get()}};
                d.color_formats = {output_format};
                d.name = "tonemap";
                pipeline_ = s_.device.create_graphics_pipeline(d);
                pipeline_format_ = output_format;
            }
            // Kept until the HDR target is re-created (resize, the reference's target).
            const rhi::BindGroup& group = group_.get({ctx.generation(data.hdr)}, [&] {
                return s_.device.create_bind_group(
                    {.layout = s_.layouts.tonemap_inputs.get(),
                     .entries = {{.binding = 1, .texture = ctx.texture(data.hdr), .sampler = sampler_.get()}},
                     .name = "tonemap"});
            });
            cmd.set_pipeline(*pipeline_);
            cmd.set_bind_group(0, *in.frame_group);
            cmd.set_bind_group(2, group);
            cmd.draw(3);
        });
}

}  // namespace hm::renderer
