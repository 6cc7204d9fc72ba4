#include "numerics_common.h"

#include <catch2/catch.hpp>

#include <sstream>

namespace hm::numerics {

test::Image run_numerics(rhi::Device& d, const std::string& shader, const std::vector<float>& inputs, uint32_t cases,
                         uint32_t outputs_per_case, bool shadow_map) {
    auto cs = test::load_shader(d, shader);
    std::vector<rhi::BindingLayoutEntry> entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute},
                                                    {.binding = 1, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute}};
    if (shadow_map)
        entries.push_back({.binding = 2,
                           .type = rhi::BindingType::SampledTexture,
                           .stages = rhi::kStageCompute,
                           .texture_type = rhi::TextureType::Tex2DArray});
    auto layout = d.create_bind_group_layout({.entries = entries, .name = shader});
    auto pipeline =
        d.create_compute_pipeline({.compute = cs.get(), .layout = {.groups = {layout.get()}, .push_constant_size = 16}, .name = shader});
    const uint64_t out_size = uint64_t(cases) * outputs_per_case * 16;
    auto in_buf = d.create_buffer({.size = inputs.size() * 4, .usage = rhi::kBufferStorage, .name = "numerics inputs"});
    auto out_buf = d.create_buffer({.size = out_size, .usage = rhi::kBufferStorage, .name = "numerics outputs"});
    d.write_buffer(*in_buf, 0, test::as_bytes(inputs));
    std::unique_ptr<rhi::Texture> map;
    std::unique_ptr<rhi::Sampler> sampler;
    std::vector<rhi::BindGroupEntry> group_entries = {{.binding = 0, .buffer = in_buf.get()}, {.binding = 1, .buffer = out_buf.get()}};
    std::vector<const rhi::Texture*> sampled;
    if (shadow_map) {
        map = d.create_texture({.type = rhi::TextureType::Tex2DArray,
                                .format = rhi::Format::D32F,
                                .width = 4,
                                .height = 4,
                                .layers = 2,
                                .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                .name = "numerics shadow map"});
        auto clear = d.begin_commands();
        for (uint32_t l = 0; l < 2; ++l) {
            clear->begin_render_pass(
                {.depth = rhi::DepthAttachment{.texture = map.get(), .layer = l, .clear = 0.5f}, .name = "shadow clear"});
            clear->end_render_pass();
        }
        d.submit(*clear);
        sampler = d.create_sampler({.min_filter = rhi::Filter::Nearest,
                                    .mag_filter = rhi::Filter::Nearest,
                                    .mip_filter = rhi::Filter::Nearest,
                                    .wrap_u = rhi::Wrap::ClampToEdge,
                                    .wrap_v = rhi::Wrap::ClampToEdge,
                                    .compare = rhi::CompareOp::GreaterOrEqual,
                                    .name = "numerics shadow compare"});
        group_entries.push_back({.binding = 2, .texture = map.get(), .sampler = sampler.get()});
        sampled.push_back(map.get());
    }
    auto group = d.create_bind_group({.layout = layout.get(), .entries = group_entries, .name = shader});
    auto cmd = d.begin_commands();
    cmd->begin_compute_pass({.sampled = sampled, .name = shader});
    cmd->set_pipeline(*pipeline);
    cmd->set_bind_group(0, *group);
    const uint32_t push[4] = {cases, 0, 0, 0};
    cmd->push_constants(push, sizeof(push));
    cmd->dispatch((cases + 63) / 64);
    cmd->end_compute_pass();
    d.submit(*cmd);
    test::Image img;
    img.width = cases * outputs_per_case;
    img.height = 1;
    img.format = rhi::Format::RGBA32F;
    img.bytes = d.read_buffer(*out_buf, 0, out_size);
    REQUIRE(img.bytes.size() == out_size);
    return img;
}

}  // namespace hm::numerics
