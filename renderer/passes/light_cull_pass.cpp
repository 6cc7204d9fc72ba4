#include "light_cull_pass.h"

namespace hm::renderer {
namespace {

struct CullPush {
    glm::mat4 inv_projection;
    uint32_t params[4];  // x: 1 = the scene has blended surfaces
};
static_assert(sizeof(CullPush) == 80);

}  // namespace

LightCullPass::LightCullPass(PassServices s) : s_(s) {
    using rhi::BindingType;
    layout_ = s_.device.create_bind_group_layout(
        {.entries =
             {{.binding = 0, .type = BindingType::SampledTexture, .stages = rhi::kStageCompute},
              {.binding = 1, .type = BindingType::StorageTexture, .stages = rhi::kStageCompute, .storage_format = rhi::Format::R32UI}},
         .name = "light cull inputs (set 3)"});
    rhi::SamplerDesc nearest = nearest_clamp("light cull depth");
    nearest.max_lod = 0.0f;
    nearest_ = s_.device.create_sampler(nearest);
}

PassNeed LightCullPass::need(const FrameInputs& in) {
    const size_t n = in.cpu_scene ? in.cpu_scene->punctual_lights.size() : 0;
    if (n == 0) return PassNeed::no("no point or spot lights (KHR_lights_punctual) in the scene; nothing of it is allocated");
    if (debug_mode_skips_lighting(in.settings.debug_mode))
        return PassNeed::no(std::string("debug mode '") + to_string(in.settings.debug_mode) + "' shows no lighting");
    if (!in.settings.light_culling) return PassNeed::no("light culling is off: every pixel shades all " + std::to_string(n) + " lights");
    return PassNeed::yes(std::to_string(n) + " point/spot lights culled per " + std::to_string(kLightTile) + "-pixel tile (at most " +
                         std::to_string(kLightTileCapacity) + " listed per tile; a fuller tile shades every light)");
}

void LightCullPass::rebuild_pipelines() { pipeline_.reset(); }

const rhi::Pipeline& LightCullPass::pipeline() {
    if (!pipeline_)
        pipeline_ = s_.device.create_compute_pipeline(
            {.compute = &s_.shaders.get("light_cull.comp"),
             .layout = {.groups = {s_.layouts.frame.get(), nullptr, nullptr, layout_.get()}, .push_constant_size = sizeof(CullPush)},
             .name = "light cull"});
    return *pipeline_;
}

FgPass<LightCullData> LightCullPass::add(FrameGraph& graph, const FrameInputs& in, FgTexture depth) {
    const glm::mat4 inv_projection = glm::inverse(in.camera.projection);
    const uint32_t tiles_x = (in.width + kLightTile - 1) / kLightTile, tiles_y = (in.height + kLightTile - 1) / kLightTile;
    return graph.add_pass<LightCullData>(
        "light_cull", PassKind::Compute, need(in),
        [&](PassBuilder& b, LightCullData& data) {
            b.sample(depth);
            data.depth = depth;
            data.grid = b.storage(b.create_color("light_grid", {.format = rhi::Format::R32UI,
                                                                .width = tiles_x * kLightTile,
                                                                .height = tiles_y * kLightTile,
                                                                .usage = rhi::kTextureStorage | rhi::kTextureSampled}));
        },
        [this, in, inv_projection, tiles_x, tiles_y](rhi::CommandList& cmd, const PassContext& ctx, const LightCullData& data) {
            const rhi::BindGroup& group = group_.get({ctx.generation(data.depth), ctx.generation(data.grid)}, [&] {
                return s_.device.create_bind_group(
                    {.layout = layout_.get(),
                     .entries = {{.binding = 0, .texture = ctx.texture(data.depth), .sampler = nearest_.get()},
                                 {.binding = 1, .texture = ctx.texture(data.grid)}},
                     .name = "light cull"});
            });
            CullPush push{};
            push.inv_projection = inv_projection;
            push.params[0] = in.scene && (in.scene->has(scene::AlphaMode::Blend) || in.scene->has_transmission()) ? 1u : 0u;
            cmd.set_pipeline(pipeline());
            cmd.set_bind_group(0, *in.frame_group);
            cmd.set_bind_group(3, group);
            cmd.push_constants(&push, sizeof(push));
            cmd.dispatch(tiles_x, tiles_y);
        });
}

}  // namespace hm::renderer
