#include "skinning_pass.h"

#include <algorithm>

#include "hm/renderer/skin_data.h"

namespace hm::renderer {

SkinningPass::SkinningPass(PassServices s) : s_(s) {
    std::vector<rhi::BindingLayoutEntry> entries;
    for (uint32_t b = 0; b < 7; ++b)
        entries.push_back({.binding = b, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute});
    layout_ = s_.device.create_bind_group_layout({.entries = entries, .name = "skinning (set 0)"});
}

const rhi::Pipeline& SkinningPass::pipeline() {
    if (!pipeline_)
        pipeline_ = s_.device.create_compute_pipeline({.compute = &s_.shaders.get("skinning.comp"),
                                                       .layout = {.groups = {layout_.get()}, .push_constant_size = sizeof(GPUSkinPush)},
                                                       .name = "skinning"});
    return *pipeline_;
}

FgPass<SkinningData> SkinningPass::add(FrameGraph& graph, const FrameInputs& in, PassNeed need) {
    const GpuScene* scene = in.scene;
    const FgBuffer imported = scene ? graph.import_buffer("vertices", scene->vertex_buffer()) : FgBuffer{};
    auto pass = graph.add_pass<SkinningData>(
        "skinning", PassKind::Compute, std::move(need),
        [&](PassBuilder& b, SkinningData& data) {
            if (imported.valid()) data.vertices = b.write_buffer(imported);
        },
        [this, scene](rhi::CommandList& cmd, const PassContext&, const SkinningData&) {
            const GpuDeformation& d = *scene->deformation();
            const GPUSkinPush push{d.group_count(), 0, 0, 0};
            if (push.groups == 0) return;
            const uint32_t x = std::min(push.groups, 65535u), y = (push.groups + x - 1) / x;
            cmd.set_pipeline(pipeline());
            cmd.set_bind_group(0, d.bind_group(s_.device, *layout_, scene->vertex_buffer()));
            cmd.push_constants(&push, sizeof(push));
            cmd.dispatch(x, y);
        });
    // The posed vertices are the frame's: every geometry pass after this one draws them.
    if (pass->vertices.valid()) graph.mark_output(pass->vertices);
    return pass;
}

}  // namespace hm::renderer
