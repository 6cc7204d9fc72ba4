#include "pass_common.h"

#include <stdexcept>

namespace hm::renderer {

rhi::TextureDesc frame_target(const FrameInputs& in, rhi::Format format, uint32_t samples) {
    return {.format = format,
            .width = in.width,
            .height = in.height,
            .usage = samples > 1 ? uint32_t(rhi::kTextureRenderTarget) : rhi::kTextureRenderTarget | rhi::kTextureSampled,
            .samples = samples};
}

rhi::SamplerDesc nearest_clamp(std::string name) {
    return {.min_filter = rhi::Filter::Nearest,
            .mag_filter = rhi::Filter::Nearest,
            .mip_filter = rhi::Filter::Nearest,
            .wrap_u = rhi::Wrap::ClampToEdge,
            .wrap_v = rhi::Wrap::ClampToEdge,
            .name = std::move(name)};
}

void set_scene_vertex_layout(rhi::GraphicsPipelineDesc& d) {
    d.vertex_buffers = {{.stride = sizeof(scene::Vertex)}};
    d.attributes = {{.location = 0, .format = rhi::VertexFormat::Float3, .offset = 0},
                    {.location = 1, .format = rhi::VertexFormat::Float3, .offset = 12},
                    {.location = 2, .format = rhi::VertexFormat::Float4, .offset = 24},
                    {.location = 3, .format = rhi::VertexFormat::Float2, .offset = 40},
                    {.location = 4, .format = rhi::VertexFormat::Float2, .offset = 48},
                    {.location = 5, .format = rhi::VertexFormat::Float4, .offset = 56}};
}

rhi::Topology batch_topology(const DrawBatch& batch) {
    switch (batch.topology) {
        case scene::Topology::Triangles: return rhi::Topology::TriangleList;
        case scene::Topology::Lines: return rhi::Topology::LineList;
        case scene::Topology::Points: return rhi::Topology::PointList;
    }
    return rhi::Topology::TriangleList;
}

void set_batch_raster_state(rhi::GraphicsPipelineDesc& d, const DrawBatch& batch) {
    d.topology = batch_topology(batch);
    // Points and lines have no faces to cull.
    d.cull = batch.double_sided || batch.topology != scene::Topology::Triangles ? rhi::CullMode::None : rhi::CullMode::Back;
    d.front_face = batch.mirrored ? rhi::FrontFace::Clockwise : rhi::FrontFace::CounterClockwise;
}

const rhi::Pipeline& PipelineVariants::get(const DrawBatch& batch, const Build& build) {
    return get(raster_key(batch), [&] { return build(batch); });
}

int PipelineVariants::raster_key(const DrawBatch& batch) {
    return (batch.double_sided ? 1 : 0) | (batch.mirrored ? 2 : 0) | int(batch.topology) << 2;
}

int PipelineVariants::key(const DrawBatch& batch, std::initializer_list<Field> fields) {
    uint32_t key = uint32_t(raster_key(batch));
    int shift = 4;
    for (const Field& f : fields) {
        if (f.bits <= 0 || shift + f.bits > 31 || f.value >> f.bits != 0)
            throw std::logic_error("PipelineVariants::key: a field of " + std::to_string(f.bits) + " bits at bit " + std::to_string(shift) +
                                   " cannot hold " + std::to_string(f.value));
        key |= f.value << shift;
        shift += f.bits;
    }
    return int(key);
}

const rhi::Pipeline& PipelineVariants::get(int key, const std::function<std::unique_ptr<rhi::Pipeline>()>& build) {
    auto it = pipelines_.find(key);
    if (it == pipelines_.end()) it = pipelines_.emplace(key, build()).first;
    return *it->second;
}

std::string draw_counts(const std::vector<ViewDraws>& views, uint64_t total) {
    if (!views.empty() && views.front().gpu) {
        const GpuCuller& g = *views.front().gpu;
        return "culled on the GPU (instance_cull): " + std::to_string(views.size()) + (views.size() == 1 ? " view" : " views") + " of " +
               std::to_string(total) + " instances, " + std::to_string(g.clusters()) + " indirect records each";
    }
    std::string s;
    uint64_t draws = 0;
    for (size_t i = 0; i < views.size(); ++i) {
        s += (i ? ", " : "") + std::to_string(views[i].instances);
        draws += views[i].draws;
    }
    return s + " of " + std::to_string(total) + " instances (" + std::to_string(draws) + " draws)";
}

}  // namespace hm::renderer
