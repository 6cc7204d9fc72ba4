#include "transmission_copy_pass.h"

#include <bit>

namespace hm::renderer {

namespace {
struct ResolveData {
    FgTexture hdr, source;
};
struct CopyPush {
    uint32_t params[4];  // x: mip
};
}  // namespace

TransmissionCopyPass::TransmissionCopyPass(PassServices s) : s_(s) {
    using rhi::BindingType;
    layout_ = s_.device.create_bind_group_layout(
        {.entries =
             {{.binding = 0, .type = BindingType::SampledTexture, .stages = rhi::kStageCompute},
              {.binding = 1, .type = BindingType::StorageTexture, .stages = rhi::kStageCompute, .storage_format = rhi::Format::RGBA16F}},
         .name = "transmission copy (set 0)"});
    rhi::SamplerDesc nearest = nearest_clamp("transmission copy source");
    nearest.max_lod = 0.0f;
    nearest_ = s_.device.create_sampler(nearest);
}

uint32_t TransmissionCopyPass::mip_count(uint32_t width, uint32_t height) {
    return uint32_t(std::bit_width(std::max({width, height, 1u})));
}

PassNeed TransmissionCopyPass::need(const FrameInputs& in) {
    if (!in.scene || !in.scene->has_transmission()) return PassNeed::no("no drawn material uses KHR_materials_transmission");
    if (debug_mode_skips_lighting(in.settings.debug_mode))
        return PassNeed::no(std::string("debug mode '") + to_string(in.settings.debug_mode) + "' shows no transmitted light");
    return PassNeed::yes("the opaque scene and the sky behind the transmissive surfaces (KHR_materials_transmission), " +
                         std::to_string(in.width) + "x" + std::to_string(in.height) + " with " +
                         std::to_string(mip_count(in.width, in.height)) + " mips");
}

PassNeed TransmissionCopyPass::resolve_need(const FrameInputs& in) {
    PassNeed copy = need(in);
    if (!copy.needed) return copy;
    if (in.settings.msaa == 1) return PassNeed::no("msaa is 1: the copy reads the single-sample HDR target itself");
    return PassNeed::yes(std::to_string(in.settings.msaa) + "x MSAA: the opaque scene resolved to one sample for the transmission copy");
}

TransmissionCopyOutputs TransmissionCopyPass::add(FrameGraph& graph, const FrameInputs& in, FgTexture hdr) {
    const PassNeed need = TransmissionCopyPass::need(in);
    // Not added when not needed (the report's rows say why, pass_table.h): the HDR target keeps
    // its version.
    if (!need.needed) return {hdr, {}};
    FgTexture source = hdr;
    if (const PassNeed resolve_need = TransmissionCopyPass::resolve_need(in); resolve_need.needed) {
        const auto resolve = graph.add_pass<ResolveData>(
            "transmission_resolve", PassKind::Render, resolve_need,
            [&](PassBuilder& b, ResolveData& data) {
                data.hdr = b.write_color(hdr);
                data.source = b.create_resolve(data.hdr, "transmission_source", frame_target(in, rhi::Format::RGBA16F, 1));
            },
            [](rhi::CommandList&, const PassContext&, const ResolveData&) {});
        hdr = resolve->hdr;
        source = resolve->source;
    }
    const uint32_t mips = mip_count(in.width, in.height);
    const rhi::TextureDesc desc{.format = rhi::Format::RGBA16F,
                                .width = in.width,
                                .height = in.height,
                                .mips = mips,
                                .usage = rhi::kTextureStorage | rhi::kTextureSampled};
    const auto copy = graph.add_pass<CopyData>(
        "transmission_copy", PassKind::Compute, need,
        [&](PassBuilder& b, CopyData& data) {
            b.sample(source);
            data.source = source;
            data.copy = b.storage(b.create_color("transmission_copy", desc));
        },
        [this, in, mips](rhi::CommandList& cmd, const PassContext& ctx, const CopyData& data) {
            if (!pipeline_)
                pipeline_ =
                    s_.device.create_compute_pipeline({.compute = &s_.shaders.get("transmission_copy.comp"),
                                                       .layout = {.groups = {layout_.get()}, .push_constant_size = sizeof(CopyPush)},
                                                       .name = "transmission copy"});
            if (groups_.size() < mips) groups_.resize(mips);
            const rhi::Texture* target = ctx.texture(data.copy);
            cmd.set_pipeline(*pipeline_);
            for (uint32_t m = 0; m < mips; ++m) {
                const rhi::BindGroup& group = groups_[m].get({ctx.generation(data.source), ctx.generation(data.copy)}, [&] {
                    return s_.device.create_bind_group(
                        {.layout = layout_.get(),
                         .entries = {{.binding = 0, .texture = ctx.texture(data.source), .sampler = nearest_.get()},
                                     {.binding = 1, .texture = target, .mip = m}},
                         .name = "transmission copy mip " + std::to_string(m)});
                });
                cmd.set_bind_group(0, group);
                const CopyPush push{{m, 0, 0, 0}};
                cmd.push_constants(&push, sizeof(push));
                cmd.dispatch((target->width(m) + 7) / 8, (target->height(m) + 7) / 8);
            }
        });
    return {hdr, copy->copy};
}

}  // namespace hm::renderer
