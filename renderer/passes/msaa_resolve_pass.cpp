#include "msaa_resolve_pass.h"

namespace hm::renderer {

namespace {
struct ResolveData {
    FgTexture resolved;
};
}  // namespace

PassNeed MsaaResolvePass::need(const FrameInputs& in) {
    if (in.settings.msaa == 1) return PassNeed::no("msaa is 1: the forward passes draw the single-sample HDR target (hm_render --msaa N)");
    return PassNeed::yes(std::to_string(in.settings.msaa) + "x MSAA: the HDR colour is averaged before tonemapping");
}

FgTexture MsaaResolvePass::add(FrameGraph& graph, const FrameInputs& in, FgTexture hdr) {
    const PassNeed need = MsaaResolvePass::need(in);
    if (!need.needed) return hdr;  // the report's row says why (pass_table.h)
    const auto pass = graph.add_pass<ResolveData>(
        "msaa_resolve", PassKind::Render, need,
        [&](PassBuilder& b, ResolveData& data) {
            const FgTexture loaded = b.write_color(hdr);
            data.resolved = b.create_resolve(loaded, "hdr", frame_target(in, rhi::Format::RGBA16F, 1));
        },
        [](rhi::CommandList&, const PassContext&, const ResolveData&) {});
    return pass->resolved;
}

}  // namespace hm::renderer
