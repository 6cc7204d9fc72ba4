#include "instance_cull_pass.h"

namespace hm::renderer {

FgPass<InstanceCullData> InstanceCullPass::add(FrameGraph& graph, const FrameInputs& in) {
    GpuCuller* gpu = in.draws ? in.draws->gpu : nullptr;
    const FgBuffer imported = gpu ? graph.import_buffer("visible instances", gpu->visible()) : FgBuffer{};
    PassNeed need = PassNeed::no(in.draws ? in.draws->path : "no scene");
    if (gpu) {
        const FrameDraws& d = *in.draws;
        need = PassNeed::yes(d.path + "; " + std::to_string(d.gpu_volumes.size()) + " views (camera, " + std::to_string(d.cascades.size()) +
                             " cascades, " + std::to_string(d.punctual.size()) + " punctual shadow layers), " +
                             std::to_string(gpu->clusters()) + " clusters of <= " + std::to_string(kCullClusterSize) +
                             " instances, visible list of " + std::to_string(gpu->capacity()) + " slots per view");
    }
    auto pass = graph.add_pass<InstanceCullData>(
        "instance_cull", PassKind::Compute, std::move(need),
        [&](PassBuilder& b, InstanceCullData& data) {
            if (imported.valid()) data.visible = b.write_buffer(imported);
        },
        [draws = in.draws](rhi::CommandList& cmd, const PassContext&, const InstanceCullData&) {
            draws->gpu->record(cmd, draws->gpu_volumes);
        });
    // Every geometry pass after this one draws the lists.
    if (pass->visible.valid()) graph.mark_output(pass->visible);
    return pass;
}

}  // namespace hm::renderer
