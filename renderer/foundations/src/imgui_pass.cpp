#include "hm/renderer/imgui_pass.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace hm::renderer {
namespace {

struct ImguiPush {
    float scale_translate[4];
    float params[4];
};
static_assert(sizeof(ImguiPush) == 32);

}  // namespace

ImguiPass::ImguiPass(rhi::Device& device) : device_(device), shaders_(device) {
    layout_ = device_.create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageFragment}}, .name = "imgui (set 0)"});
    sampler_ = device_.create_sampler({.min_filter = rhi::Filter::Linear,
                                       .mag_filter = rhi::Filter::Linear,
                                       .mip_filter = rhi::Filter::Nearest,
                                       .wrap_u = rhi::Wrap::ClampToEdge,
                                       .wrap_v = rhi::Wrap::ClampToEdge,
                                       .max_lod = 0.0f,
                                       .name = "imgui"});
}

ImguiPass::~ImguiPass() = default;

const rhi::Pipeline& ImguiPass::pipeline(rhi::Format format) {
    if (shaders_.generation() != generation_) {
        generation_ = shaders_.generation();
        pipelines_.clear();
    }
    auto& p = pipelines_[format];
    if (!p) {
        rhi::GraphicsPipelineDesc d;
        d.vertex = &shaders_.get("imgui.vert");
        d.fragment = &shaders_.get("imgui.frag");
        d.vertex_buffers = {{.stride = sizeof(UiVertex)}};
        d.attributes = {{.location = 0, .buffer = 0, .format = rhi::VertexFormat::Float2, .offset = offsetof(UiVertex, x)},
                        {.location = 1, .buffer = 0, .format = rhi::VertexFormat::Float2, .offset = offsetof(UiVertex, u)},
                        {.location = 2, .buffer = 0, .format = rhi::VertexFormat::UByte4Norm, .offset = offsetof(UiVertex, rgba)}};
        d.layout = {.groups = {layout_.get()}, .push_constant_size = sizeof(ImguiPush)};
        d.color_formats = {format};
        d.blend = {{.enable = true,
                    .src_color = rhi::BlendFactor::SrcAlpha,
                    .dst_color = rhi::BlendFactor::OneMinusSrcAlpha,
                    .src_alpha = rhi::BlendFactor::One,
                    .dst_alpha = rhi::BlendFactor::OneMinusSrcAlpha}};
        d.name = std::string("imgui ") + rhi::to_string(format);
        p = device_.create_graphics_pipeline(d);
    }
    return *p;
}

const rhi::BindGroup& ImguiPass::group_for(const rhi::Texture& texture) {
    auto& g = groups_[&texture];
    if (!g)
        g = device_.create_bind_group({.layout = layout_.get(),
                                       .entries = {{.binding = 0, .texture = &texture, .sampler = sampler_.get()}},
                                       .name = "imgui " + texture.name()});
    return *g;
}

void ImguiPass::record(rhi::CommandList& cmd, const rhi::Texture& target, const rhi::Texture* background, std::span<const UiDrawList> lists,
                       const rhi::Texture& font, float display_w, float display_h) {
    groups_.clear();  // the backend defers the free until the GPU is done
    const uint32_t tw = target.width(), th = target.height();

    // One vertex and one index buffer for the frame: the background triangle, then every list.
    std::vector<UiVertex> vertices;
    std::vector<uint16_t> indices;
    const float bw = float(tw), bh = float(th);
    vertices.push_back({0, 0, 0, 0, 0xffffffffu});
    vertices.push_back({2 * bw, 0, 0, 0, 0xffffffffu});
    vertices.push_back({0, 2 * bh, 0, 0, 0xffffffffu});
    indices = {0, 1, 2};
    struct Batch {
        uint32_t first_index;
        int32_t vertex_base;
    };
    std::vector<Batch> batches;
    for (const auto& l : lists) {
        batches.push_back({uint32_t(indices.size()), int32_t(vertices.size())});
        vertices.insert(vertices.end(), l.vertices.begin(), l.vertices.end());
        indices.insert(indices.end(), l.indices.begin(), l.indices.end());
    }
    if (indices.size() % 2) indices.push_back(0);  // keep the byte size a multiple of 4
    const uint64_t vbytes = vertices.size() * sizeof(UiVertex), ibytes = indices.size() * sizeof(uint16_t);
    Copy& copy = copies_[ring_.next(device_)];
    if (!copy.vertices || copy.vertices->desc().size < vbytes) {
        copy.vertices = device_.create_buffer({.size = std::max<uint64_t>(vbytes * 2, 64 * 1024),
                                               .usage = rhi::kBufferVertex,
                                               .memory = rhi::Memory::Upload,
                                               .name = "imgui vertices (copy " + std::to_string(ring_.slot()) + ")"});
    }
    if (!copy.indices || copy.indices->desc().size < ibytes) {
        copy.indices = device_.create_buffer({.size = std::max<uint64_t>(ibytes * 2, 32 * 1024),
                                              .usage = rhi::kBufferIndex,
                                              .memory = rhi::Memory::Upload,
                                              .name = "imgui indices (copy " + std::to_string(ring_.slot()) + ")"});
    }
    device_.write_buffer(*copy.vertices, 0, std::as_bytes(std::span(vertices)));
    device_.write_buffer(*copy.indices, 0, std::as_bytes(std::span(indices)));

    // Bind groups first: creating them is not allowed to happen inside the pass on every
    // backend, and the sampled textures must be declared on the pass.
    std::vector<const rhi::Texture*> sampled;
    auto add_sampled = [&](const rhi::Texture* t) {
        if (t && std::find(sampled.begin(), sampled.end(), t) == sampled.end()) sampled.push_back(t);
    };
    const bool use_background = background && background->width() >= tw && background->height() >= th;
    if (use_background) add_sampled(background);
    add_sampled(&font);
    for (const auto& l : lists)
        for (const auto& c : l.commands) add_sampled(c.texture ? c.texture : &font);
    for (const rhi::Texture* t : sampled) group_for(*t);

    const rhi::Pipeline& pipe = pipeline(target.desc().format);
    rhi::RenderPassDesc rp;
    rp.colors = {{.texture = &target, .load = use_background ? rhi::LoadOp::DontCare : rhi::LoadOp::Clear, .clear = {0, 0, 0, 1}}};
    rp.sampled = sampled;
    rp.name = "imgui";
    cmd.begin_render_pass(rp);
    cmd.set_pipeline(pipe);
    cmd.set_vertex_buffer(0, *copy.vertices);
    cmd.set_index_buffer(*copy.indices, rhi::IndexType::U16);
    const bool srgb = rhi::is_srgb(target.desc().format);
    ImguiPush push{};
    push.scale_translate[0] = 2.0f / bw;
    push.scale_translate[1] = 2.0f / bh;
    push.scale_translate[2] = -1.0f;
    push.scale_translate[3] = -1.0f;
    push.params[1] = srgb ? 1.0f : 0.0f;
    if (use_background) {
        push.params[0] = 1.0f;
        cmd.push_constants(&push, sizeof push);
        cmd.set_bind_group(0, group_for(*background));
        cmd.draw_indexed(3);
    }
    // The UI's coordinates: display_w x display_h spread over the target.
    push.params[0] = 0.0f;
    push.scale_translate[0] = 2.0f / std::max(display_w, 1.0f);
    push.scale_translate[1] = 2.0f / std::max(display_h, 1.0f);
    cmd.push_constants(&push, sizeof push);
    const float sx = bw / std::max(display_w, 1.0f), sy = bh / std::max(display_h, 1.0f);
    const rhi::BindGroup* bound = nullptr;
    for (size_t li = 0; li < lists.size(); ++li) {
        for (const auto& c : lists[li].commands) {
            if (c.index_count == 0) continue;
            const float x0 = std::clamp(std::floor(c.clip[0] * sx), 0.0f, bw), y0 = std::clamp(std::floor(c.clip[1] * sy), 0.0f, bh);
            const float x1 = std::clamp(std::ceil(c.clip[2] * sx), 0.0f, bw), y1 = std::clamp(std::ceil(c.clip[3] * sy), 0.0f, bh);
            if (x1 <= x0 || y1 <= y0) continue;
            cmd.set_scissor(int32_t(x0), int32_t(y0), uint32_t(x1 - x0), uint32_t(y1 - y0));
            const rhi::BindGroup& g = group_for(c.texture ? *c.texture : font);
            if (&g != bound) {
                cmd.set_bind_group(0, g);
                bound = &g;
            }
            cmd.draw_indexed(c.index_count, 1, batches[li].first_index + c.first_index, batches[li].vertex_base + c.vertex_offset);
        }
    }
    cmd.end_render_pass();
}

std::vector<std::string> ImguiPass::reload_shaders(const std::filesystem::path& source_dir) { return shaders_.reload(source_dir); }

}  // namespace hm::renderer
