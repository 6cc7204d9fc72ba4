#include "fxaa_pass.h"

namespace hm::renderer {

FxaaPass::FxaaPass(PassServices s) : s_(s) {
    // FXAA's edge walk and final resample read between texels: bilinear, clamped.
    sampler_ = s_.device.create_sampler({.mip_filter = rhi::Filter::Nearest,
                                         .wrap_u = rhi::Wrap::ClampToEdge,
                                         .wrap_v = rhi::Wrap::ClampToEdge,
                                         .wrap_w = rhi::Wrap::ClampToEdge,
                                         .max_lod = 0.0f,
                                         .name = "fxaa"});
}

PassNeed FxaaPass::need(const FrameInputs& in) {
    if (!in.settings.fxaa) return PassNeed::no("FXAA is off (hm_render --fxaa)");
    return PassNeed::yes("FXAA on the tonemapped image");
}

rhi::TextureDesc FxaaPass::input_desc(const FrameInputs& in, rhi::Format output_format) {
    // Swapchain formats are not sampled textures: the same bytes in RGBA order.
    rhi::Format f = output_format;
    if (f == rhi::Format::BGRA8) f = rhi::Format::RGBA8;
    if (f == rhi::Format::BGRA8_SRGB) f = rhi::Format::RGBA8_SRGB;
    return frame_target(in, f, 1);
}

FgPass<FxaaData> FxaaPass::add(FrameGraph& graph, const FrameInputs& in, FgTexture input, FgTexture output, rhi::Format output_format) {
    return graph.add_pass<FxaaData>(
        "fxaa", PassKind::Render, need(in),
        [&](PassBuilder& b, FxaaData& data) {
            b.sample(input);
            data.input = input;
            data.output = b.write_color(output);
        },
        [this, in, output_format](rhi::CommandList& cmd, const PassContext& ctx, const FxaaData& data) {
            if (!pipeline_ || pipeline_format_ != output_format) {
                rhi::GraphicsPipelineDesc d;
                d.vertex = &s_.shaders.get("fullscreen.vert");
                d.fragment = &s_.shaders.get("fxaa.frag");
                d.layout = {.groups = {s_.layouts.frame.get(), nullptr, s_.layouts.tonemap_inputs.get()}};
                d.color_formats = {output_format};
                d.name = "fxaa";
                pipeline_ = s_.device.create_graphics_pipeline(d);
                pipeline_format_ = output_format;
            }
            const rhi::BindGroup& group = group_.get({ctx.generation(data.input)}, [&] {
                return s_.device.create_bind_group(
                    {.layout = s_.layouts.tonemap_inputs.get(),
                     .entries = {{.binding = 1, .texture = ctx.texture(data.input), .sampler = sampler_.get()}},
                     .name = "fxaa"});
            });
            cmd.set_pipeline(*pipeline_);
            cmd.set_bind_group(0, *in.frame_group);
            cmd.set_bind_group(2, group);
            cmd.draw(3);
        });
}

}  // namespace hm::renderer
