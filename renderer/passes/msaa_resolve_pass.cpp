#include "msaa_resolve_pass.h"

namespace hm::renderer {

namespace {
struct ResolveData {
    FgTexture resolved;
};
}  // namespace

FgTexture MsaaResolvePass::add(FrameGraph& graph, const FrameInputs& in, FgTexture hdr) {
    const uint32_t n = in.settings.msaa;
    if (n == 1) {
        graph.add_pass(
            "msaa_resolve", PassKind::Render,
            PassNeed::no("msaa is 1: the forward passes draw the single-sample HDR target (hm_render --msaa N)"),
            [](PassBuilder&, FgNoData&) {}, [](rhi::CommandList&, const PassContext&, const FgNoData&) {});
        return hdr;
    }
    const auto pass = graph.add_pass<ResolveData>(
        "msaa_resolve", PassKind::Render, PassNeed::yes(std::to_string(n) + "x MSAA: the HDR colour is averaged before tonemapping"),
        [&](PassBuilder& b, ResolveData& data) {
            const FgTexture loaded = b.write_color(hdr);
            data.resolved = b.create_resolve(loaded, "hdr", frame_target(in, rhi::Format::RGBA16F, 1));
        },
        [](rhi::CommandList&, const PassContext&, const ResolveData&) {});
    return pass->resolved;
}

}  // namespace hm::renderer
