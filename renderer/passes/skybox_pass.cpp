#include "skybox_pass.h"

namespace hm::renderer {

SkyboxPass::SkyboxPass(PassServices s) : s_(s) {
    sampler_ = s_.device.create_sampler(
        {.wrap_u = rhi::Wrap::ClampToEdge, .wrap_v = rhi::Wrap::ClampToEdge, .wrap_w = rhi::Wrap::ClampToEdge, .name = "skybox"});
}

PassNeed SkyboxPass::need(const FrameInputs& in) {
    if (!in.environment) return PassNeed::no("the scene has no environment map");
    if (!in.environment_visible) return PassNeed::no("the environment lights the scene but is not seen (the built-in neutral environment)");
    if (in.settings.debug_mode != DebugMode::None)
        return PassNeed::no(std::string("debug mode '") + to_string(in.settings.debug_mode) + "' shows no sky");
    return PassNeed::yes("environment map behind the geometry");
}

FgPass<SkyboxData> SkyboxPass::add(FrameGraph& graph, const FrameInputs& in, FgTexture depth, FgTexture hdr) {
    return graph.add_pass<SkyboxData>(
        "skybox", PassKind::Render, need(in),
        [&](PassBuilder& b, SkyboxData& data) {
            data.hdr = b.write_color(hdr);
            b.read_depth_attachment(depth);
            if (in.environment) {
                data.environment = graph.import("environment", *in.environment, in.environment_generation);
                b.sample(data.environment);
            }
        },
        [this, in](rhi::CommandList& cmd, const PassContext& ctx, const SkyboxData& data) {
            if (!in.environment) return;  // forced on without an environment: nothing to draw
            if (!pipeline_ || pipeline_->samples() != in.settings.msaa) {
                rhi::GraphicsPipelineDesc d;
                d.samples = in.settings.msaa;  // the forward target's samples
                d.vertex = &s_.shaders.get("skybox.vert");
                d.fragment = &s_.shaders.get("skybox.frag");
                d.layout = {.groups = {s_.layouts.frame.get(), nullptr, s_.layouts.skybox_inputs.get()}};
                d.depth = {.test = true, .write = false, .compare = rhi::CompareOp::GreaterOrEqual};
                d.color_formats = {rhi::Format::RGBA16F};
                d.depth_format = rhi::Format::D32F;
                d.name = "skybox";
                pipeline_ = s_.device.create_graphics_pipeline(d);
            }
            // Kept until a new scene replaces the environment (a new generation, possibly at
            // the same address).
            const rhi::BindGroup& group = group_.get({ctx.generation(data.environment)}, [&] {
                return s_.device.create_bind_group(
                    {.layout = s_.layouts.skybox_inputs.get(),
                     .entries = {{.binding = 2, .texture = ctx.texture(data.environment), .sampler = sampler_.get()}},
                     .name = "skybox"});
            });
            cmd.set_pipeline(*pipeline_);
            cmd.set_bind_group(0, *in.frame_group);
            cmd.set_bind_group(2, group);
            cmd.draw(3);
        });
}

}  // namespace hm::renderer
