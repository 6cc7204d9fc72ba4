#include "contact_shadow_pass.h"

#include <algorithm>

namespace hm::renderer {
namespace {

struct ContactPush {
    glm::mat4 inv_projection;
    glm::vec4 params;    // length, thickness, bias (fraction of view depth), start offset (fraction of a step)
    uint32_t counts[4];  // steps
};
static_assert(sizeof(ContactPush) == 96);

// A hit must lie this far (relative to the view depth) behind the depth-buffer surface, so the
// receiver's own surface, quantised to pixel centres, does not shadow itself.
constexpr float kDepthBias = 0.0015f;
constexpr float kStartOffset = 0.5f;  // the first sample is at least half a step out

}  // namespace

ContactShadowPass::ContactShadowPass(PassServices s) : s_(s) {
    using rhi::BindingType;
    layout_ = s_.device.create_bind_group_layout(
        {.entries = {{.binding = 0, .type = BindingType::SampledTexture, .stages = rhi::kStageCompute},
                     {.binding = 1, .type = BindingType::StorageTexture, .stages = rhi::kStageCompute, .storage_format = rhi::Format::R8}},
         .name = "contact shadow inputs (set 3)"});
    rhi::SamplerDesc nearest = nearest_clamp("contact nearest");
    nearest.max_lod = 0.0f;
    nearest_ = s_.device.create_sampler(nearest);
}

PassNeed ContactShadowPass::need(const FrameInputs& in) {
    if (!in.settings.contact.enabled) return PassNeed::no("contact shadows are off");
    if (debug_mode_skips_lighting(in.settings.debug_mode))
        return PassNeed::no(std::string("debug mode '") + to_string(in.settings.debug_mode) + "' shows no lighting");
    if (in.shadow_light < 0) return PassNeed::no("no light to cast contact shadows");
    if (!in.scene || (!in.scene->has(scene::AlphaMode::Opaque) && !in.scene->has(scene::AlphaMode::Mask)))
        return PassNeed::no("no opaque or masked geometry in the depth prepass to cast contact shadows");
    return PassNeed::yes("directional light " + std::to_string(in.shadow_light) + " casts contact shadows (" +
                         std::to_string(in.settings.contact.steps) + " steps)");
}

void ContactShadowPass::rebuild_pipelines() { pipeline_.reset(); }

const rhi::Pipeline& ContactShadowPass::pipeline() {
    if (!pipeline_)
        pipeline_ = s_.device.create_compute_pipeline(
            {.compute = &s_.shaders.get("contact_shadow.comp"),
             .layout = {.groups = {s_.layouts.frame.get(), nullptr, nullptr, layout_.get()}, .push_constant_size = sizeof(ContactPush)},
             .name = "contact shadows"});
    return *pipeline_;
}

FgPass<ContactShadowData> ContactShadowPass::add(FrameGraph& graph, const FrameInputs& in, FgTexture depth) {
    const glm::mat4 inv_projection = glm::inverse(in.camera.projection);
    return graph.add_pass<ContactShadowData>(
        "contact_shadows", PassKind::Compute, need(in),
        [&](PassBuilder& b, ContactShadowData& data) {
            b.sample(depth);
            data.depth = depth;
            data.out = b.storage(b.create_color(
                "contact_shadow",
                {.format = rhi::Format::R8, .width = in.width, .height = in.height, .usage = rhi::kTextureStorage | rhi::kTextureSampled},
                {1, 1, 1, 1}));
        },
        [this, in, inv_projection](rhi::CommandList& cmd, const PassContext& ctx, const ContactShadowData& data) {
            const rhi::BindGroup& group = group_.get({ctx.generation(data.depth), ctx.generation(data.out)}, [&] {
                return s_.device.create_bind_group(
                    {.layout = layout_.get(),
                     .entries = {{.binding = 0, .texture = ctx.texture(data.depth), .sampler = nearest_.get()},
                                 {.binding = 1, .texture = ctx.texture(data.out)}},
                     .name = "contact shadows"});
            });
            const auto& c = in.settings.contact;
            ContactPush push{};
            push.inv_projection = inv_projection;
            push.params = glm::vec4(std::max(c.length, 0.0f), std::max(c.thickness, 0.0f), kDepthBias, kStartOffset);
            push.counts[0] = std::clamp(c.steps, 1u, 256u);
            cmd.set_pipeline(pipeline());
            cmd.set_bind_group(0, *in.frame_group);
            cmd.set_bind_group(3, group);
            cmd.push_constants(&push, sizeof(push));
            cmd.dispatch((in.width + 7) / 8, (in.height + 7) / 8);
        });
}

}  // namespace hm::renderer
