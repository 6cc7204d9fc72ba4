// Light culling per screen tile for KHR_lights_punctual point and spot lights: one compute pass
// (shaders/light_cull.comp) after the depth prepass. Output "light_grid": R32UI, the view's
// tiles (kLightTile pixels square) each owning a kLightTile x kLightTile block: texel 0 the
// tile's true light count, the next kLightTileCapacity (255) texels the indices of the lights
// whose range sphere meets the tile's depth slice. Past the capacity nothing is dropped: the
// forward pass shades that tile from the whole light list (correct, only slower).
// The pass, and its grid, exist only when the scene has punctual lights and the debug mode
// shows lighting; RenderSettings::light_culling = false shades every light everywhere instead.
#pragma once

#include "pass_common.h"

namespace hm::renderer {

struct LightCullData {
    FgTexture depth;  // the prepass depth that bounds each tile
    FgTexture grid;   // "light_grid"
};

class LightCullPass {
public:
    explicit LightCullPass(PassServices s);
    static PassNeed need(const FrameInputs& in);
    FgPass<LightCullData> add(FrameGraph& graph, const FrameInputs& in, FgTexture depth);
    void rebuild_pipelines();

private:
    const rhi::Pipeline& pipeline();
    PassServices s_;
    std::unique_ptr<rhi::BindGroupLayout> layout_;  // set 3
    std::unique_ptr<rhi::Sampler> nearest_;
    std::unique_ptr<rhi::Pipeline> pipeline_;
    CachedBindGroup group_;
};

}  // namespace hm::renderer
