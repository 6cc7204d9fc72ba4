// The renderer's passes, registered once: from this one list Passes (frame_context.h) declares
// and builds every pass object, rebuilds their pipelines after a shader reload, and the raster
// frame's report (FrameResult::passes, hm_render --explain-passes) gets a row for every pass,
// in the order a frame records them, whether or not the frame's graph holds it.
//
//   PASS(Type, member, row, absent)  a pass object and the first graph pass it adds;
//   ROW(member, row, absent)         a further graph pass that `member` adds, where the frame
//                                    records it.
// `row` is the graph pass's name. `absent` says why a raster frame's graph does not hold the
// row (a pass that does not run is a report row, not an empty pass in the graph); null: the row
// is reported only when the graph holds it.
//
// A new pass: one PASS line here, and its add() call where RasterFrame::render (raster_frame.cpp)
// records it.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "contact_shadow_pass.h"
#include "depth_prepass.h"
#include "forward_pass.h"
#include "fxaa_pass.h"
#include "gtao_pass.h"
#include "instance_cull_pass.h"
#include "light_cull_pass.h"
#include "msaa_resolve_pass.h"
#include "path_trace_pass.h"
#include "shadow_pass.h"
#include "skinning_pass.h"
#include "skybox_pass.h"
#include "tonemap_pass.h"
#include "transmission_copy_pass.h"

namespace hm::renderer {

// Why a raster frame holds no such graph pass, for its report row.
using AbsentReason = std::string (*)(const FrameInputs& in);

namespace absent {
inline std::string transmission_resolve(const FrameInputs& in) { return TransmissionCopyPass::resolve_need(in).reason; }
inline std::string transmission_copy(const FrameInputs& in) { return TransmissionCopyPass::need(in).reason; }
inline std::string msaa_resolve(const FrameInputs& in) { return MsaaResolvePass::need(in).reason; }
inline std::string fxaa(const FrameInputs& in) { return FxaaPass::need(in).reason; }
inline std::string path_trace(const FrameInputs&) {
    return "the path-traced reference is not the view (hm_render --reference path); nothing of it is allocated";
}
}  // namespace absent

// clang-format off
#define HM_RENDERER_PASSES(PASS, ROW)                                                                 \
    PASS(SkinningPass, skinning, "skinning", nullptr)                                                 \
    PASS(InstanceCullPass, instance_cull, "instance_cull", nullptr)                                   \
    PASS(ShadowPass, shadow, "shadow", nullptr)                                                       \
    ROW(shadow, "punctual_shadow", nullptr)                                                           \
    PASS(DepthPrepass, prepass, "depth_prepass", nullptr)                                             \
    PASS(GtaoPass, gtao, "gtao", nullptr)                                                             \
    ROW(gtao, "gtao_filter", nullptr)                                                                 \
    PASS(ContactShadowPass, contact, "contact_shadows", nullptr)                                      \
    PASS(LightCullPass, light_cull, "light_cull", nullptr)                                            \
    PASS(ForwardPass, forward, "forward", nullptr)                                                    \
    PASS(SkyboxPass, skybox, "skybox", nullptr)                                                       \
    PASS(TransmissionCopyPass, transmission_copy, "transmission_resolve", absent::transmission_resolve) \
    ROW(transmission_copy, "transmission_copy", absent::transmission_copy)                            \
    ROW(forward, "transparent", nullptr)                                                              \
    PASS(MsaaResolvePass, msaa_resolve, "msaa_resolve", absent::msaa_resolve)                         \
    PASS(TonemapPass, tonemap, "tonemap", nullptr)                                                    \
    PASS(FxaaPass, fxaa, "fxaa", absent::fxaa)                                                        \
    PASS(PathTracePass, path_trace, "path_trace", absent::path_trace)
// clang-format on

struct PassRow {
    std::string_view name;
    AbsentReason absent = nullptr;
};

// Every row of the table, in the frame's order.
inline constexpr PassRow kPassRows[] = {
#define HM_PASS_ROW_OF_PASS(Type, member, row, why) {row, why},
#define HM_PASS_ROW(member, row, why) {row, why},
    HM_RENDERER_PASSES(HM_PASS_ROW_OF_PASS, HM_PASS_ROW)
#undef HM_PASS_ROW_OF_PASS
#undef HM_PASS_ROW
};

// The raster frame's report: the graph's rows as recorded, and for each row of the table that
// the graph lacks (and that has an absent reason) a row that did not run, placed after the
// table's row before it.
std::vector<PassReport> raster_report(const std::vector<PassReport>& graph_rows, const FrameInputs& in);

}  // namespace hm::renderer
