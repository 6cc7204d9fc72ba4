#include "gtao_pass.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_access.hpp>

namespace hm::renderer {
namespace {

struct GtaoPush {
    glm::mat4 inv_projection;
    glm::vec4 params;    // radius, largest screen radius (px), falloff range (fraction), px per world unit at w = 1
    uint32_t counts[4];  // directions, steps, perspective, unused
    glm::vec4 axes;      // sign of view x / view y along +pixel x / +pixel y, thickness (fraction of the radius)
};
static_assert(sizeof(GtaoPush) == 112);

struct FilterPush {
    glm::vec4 inv_projection_z, inv_projection_w;  // rows 2 and 3 of the inverse projection
    glm::vec4 params;                              // relative depth tolerance
};
static_assert(sizeof(FilterPush) == 48);

// Occluders fade out over the outer 5% of the radius. XeGTAO's default fades the outer 61.5%,
// but the truth (the path tracer's AO view, docs/accuracy.md) counts every occluder within the
// radius fully: against it the demo's AO error fell from 0.066 to 0.041 (320x180, reference
// preset; 0.615 / 0.1 / 0.05 / 0.01: 0.066 / 0.042 / 0.041 / 0.040). A little fade is kept so an
// occluder crossing the radius does not pop.
constexpr float kFalloffRange = 0.05f;
// The thickness heuristic: the depth buffer holds one layer, so a sample stands for a column
// behind it, away from the eye, this fraction of the radius deep, its weight falling from 1 at
// the surface to 0 there. Where the sample itself lies beyond the radius (a sphere's front, seen
// from the ground between spheres) its column may still reach into it (the sphere's flank, which
// the truth's rays hit). Against the truth (docs/accuracy.md; demo 320x180): reference 0.0429 ->
// 0.0377, low 0.0521 -> 0.0431; a column of constant weight over-occludes (0.3: 0.0383 / 0.0437,
// and worse on a second scene); 0.5 / 0.8 / 1.2 on the test scenes: single sphere 0.0266 /
// 0.0264 / 0.0278 (0.0278 without), smaller spheres closer 0.0663 / 0.0666 / 0.0677 (0.0672).
constexpr float kThickness = 0.8f;
constexpr float kMaxRadiusScreen = 0.25f;       // screen radius is capped at a quarter of the height
constexpr float kFilterDepthTolerance = 0.04f;  // taps more than 4% of the view depth away get no weight

bool is_perspective(const glm::mat4& p) { return p[3][3] < 0.5f; }

}  // namespace

GtaoPass::GtaoPass(PassServices s) : s_(s) {
    using rhi::BindingType;
    main_layout_ = s_.device.create_bind_group_layout(
        {.entries =
             {{.binding = 0, .type = BindingType::SampledTexture, .stages = rhi::kStageCompute},
              {.binding = 1, .type = BindingType::SampledTexture, .stages = rhi::kStageCompute},
              {.binding = 2, .type = BindingType::StorageTexture, .stages = rhi::kStageCompute, .storage_format = rhi::Format::RGBA8}},
         .name = "gtao inputs (set 3)"});
    filter_layout_ = s_.device.create_bind_group_layout(
        {.entries =
             {{.binding = 0, .type = BindingType::SampledTexture, .stages = rhi::kStageCompute},
              {.binding = 1, .type = BindingType::SampledTexture, .stages = rhi::kStageCompute},
              {.binding = 2, .type = BindingType::StorageTexture, .stages = rhi::kStageCompute, .storage_format = rhi::Format::RGBA8}},
         .name = "gtao filter inputs (set 3)"});
    rhi::SamplerDesc nearest = nearest_clamp("gtao nearest");
    nearest.max_lod = 0.0f;
    nearest_ = s_.device.create_sampler(nearest);
}

PassNeed GtaoPass::need(const FrameInputs& in) {
    if (!in.settings.ao.enabled) return PassNeed::no("ambient occlusion is off");
    const DebugMode m = in.settings.debug_mode;
    const bool ao_view = m == DebugMode::AO || m == DebugMode::BentNormals || m == DebugMode::SpecularOcclusion;
    if (debug_mode_skips_lighting(m) && !ao_view)
        return PassNeed::no(std::string("debug mode '") + to_string(m) + "' shows no lighting or occlusion");
    if (!in.scene || (!in.scene->has(scene::AlphaMode::Opaque) && !in.scene->has(scene::AlphaMode::Mask)))
        return PassNeed::no("no opaque or masked geometry in the depth prepass to occlude");
    return PassNeed::yes("ambient occlusion from the prepass depth and normals (" + std::to_string(in.settings.ao.directions) +
                         " directions x " + std::to_string(in.settings.ao.steps) + " steps)");
}

void GtaoPass::rebuild_pipelines() {
    main_.reset();
    filter_.reset();
}

const rhi::Pipeline& GtaoPass::main_pipeline() {
    if (!main_)
        main_ = s_.device.create_compute_pipeline(
            {.compute = &s_.shaders.get("gtao.comp"),
             .layout = {.groups = {s_.layouts.frame.get(), nullptr, nullptr, main_layout_.get()}, .push_constant_size = sizeof(GtaoPush)},
             .name = "gtao"});
    return *main_;
}

const rhi::Pipeline& GtaoPass::filter_pipeline() {
    if (!filter_)
        filter_ = s_.device.create_compute_pipeline({.compute = &s_.shaders.get("gtao_filter.comp"),
                                                     .layout = {.groups = {s_.layouts.frame.get(), nullptr, nullptr, filter_layout_.get()},
                                                                .push_constant_size = sizeof(FilterPush)},
                                                     .name = "gtao filter"});
    return *filter_;
}

GtaoOutputs GtaoPass::add(FrameGraph& graph, const FrameInputs& in, FgTexture depth, FgTexture normal) {
    const PassNeed need = GtaoPass::need(in);
    const bool filter = in.settings.ao.filter;
    const rhi::TextureDesc desc{
        .format = rhi::Format::RGBA8, .width = in.width, .height = in.height, .usage = rhi::kTextureStorage | rhi::kTextureSampled};
    const glm::mat4 inv_projection = glm::inverse(in.camera.projection);
    const uint32_t groups_x = (in.width + 7) / 8, groups_y = (in.height + 7) / 8;

    const auto main = graph.add_pass<MainData>(
        "gtao", PassKind::Compute, need,
        [&](PassBuilder& b, MainData& data) {
            b.sample(depth);
            if (normal.valid()) b.sample(normal);
            data.depth = depth;
            data.normal = normal;
            data.raw = b.storage(b.create_color(filter ? "gtao_raw" : "ao_bent", desc, {1, 1, 1, 1}));
        },
        [this, in, inv_projection, groups_x, groups_y](rhi::CommandList& cmd, const PassContext& ctx, const MainData& data) {
            const rhi::Texture* n = ctx.texture(data.normal);
            if (!n) throw rhi::Error("gtao: the depth prepass did not produce normals; pass with_normals when GTAO runs");
            const rhi::BindGroup& group =
                main_group_.get({ctx.generation(data.depth), ctx.generation(data.normal), ctx.generation(data.raw)}, [&] {
                    return s_.device.create_bind_group(
                        {.layout = main_layout_.get(),
                         .entries = {{.binding = 0, .texture = ctx.texture(data.depth), .sampler = nearest_.get()},
                                     {.binding = 1, .texture = n, .sampler = nearest_.get()},
                                     {.binding = 2, .texture = ctx.texture(data.raw)}},
                         .name = "gtao"});
                });
            const auto& ao = in.settings.ao;
            const glm::mat4& proj = in.camera.projection;
            GtaoPush push{};
            push.inv_projection = inv_projection;
            push.params = glm::vec4(std::max(ao.radius, 1e-4f), std::max(16.0f, kMaxRadiusScreen * float(in.height)), kFalloffRange,
                                    0.5f * float(in.height) * std::abs(proj[1][1]));
            push.counts[0] = std::clamp(ao.directions, 1u, 64u);
            push.counts[1] = std::clamp(ao.steps, 1u, 64u);
            push.counts[2] = is_perspective(proj) ? 1u : 0u;
            push.axes = glm::vec4(proj[0][0] < 0.0f ? -1.0f : 1.0f, proj[1][1] < 0.0f ? -1.0f : 1.0f, kThickness, 0.0f);
            cmd.set_pipeline(main_pipeline());
            cmd.set_bind_group(0, *in.frame_group);
            cmd.set_bind_group(3, group);
            cmd.push_constants(&push, sizeof(push));
            cmd.dispatch(groups_x, groups_y);
        });
    if (!filter) return {main, main->raw};

    const auto filtered = graph.add_pass<FilterData>(
        "gtao_filter", PassKind::Compute, need,
        [&](PassBuilder& b, FilterData& data) {
            b.sample(depth);
            b.sample(main->raw);
            data.depth = depth;
            data.raw = main->raw;
            data.out = b.storage(b.create_color("ao_bent", desc, {1, 1, 1, 1}));
        },
        [this, in, inv_projection, groups_x, groups_y](rhi::CommandList& cmd, const PassContext& ctx, const FilterData& data) {
            const rhi::BindGroup& group =
                filter_group_.get({ctx.generation(data.depth), ctx.generation(data.raw), ctx.generation(data.out)}, [&] {
                    return s_.device.create_bind_group(
                        {.layout = filter_layout_.get(),
                         .entries = {{.binding = 0, .texture = ctx.texture(data.depth), .sampler = nearest_.get()},
                                     {.binding = 1, .texture = ctx.texture(data.raw), .sampler = nearest_.get()},
                                     {.binding = 2, .texture = ctx.texture(data.out)}},
                         .name = "gtao filter"});
                });
            FilterPush push{};
            push.inv_projection_z = glm::row(inv_projection, 2);
            push.inv_projection_w = glm::row(inv_projection, 3);
            push.params = glm::vec4(kFilterDepthTolerance, 0.0f, 0.0f, 0.0f);
            cmd.set_pipeline(filter_pipeline());
            cmd.set_bind_group(0, *in.frame_group);
            cmd.set_bind_group(3, group);
            cmd.push_constants(&push, sizeof(push));
            cmd.dispatch(groups_x, groups_y);
        });
    return {main, filtered->out};
}

}  // namespace hm::renderer
