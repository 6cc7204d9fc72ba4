// Conformance: texture-array bindings (BindingLayoutEntry::array_count, issue 31's bindless
// material path; Vulkan descriptor indexing, GL_ARB_bindless_texture handles). The image case
// samples three elements of a partially bound array, chosen per
// fragment, and requires each third of the target to be its element's colour (the expected
// colours are the texels written). The contract case runs on every device, null included: where
// DeviceInfo::bindless is false a texture array is Unsupported, named "bindless texture arrays";
// where it is true the validation layer refuses the misuses.
#include <catch2/catch.hpp>

#include <array>
#include <span>

#include "../support/harness.h"
#include "../support/skip.h"
#include "conformance_common.h"

using namespace hm;

namespace {

struct Vertex {
    float x, y, u, v;
};
const std::vector<Vertex> kQuad = {{-1, -1, 0, 0}, {1, -1, 1, 0}, {1, 1, 1, 1}, {-1, -1, 0, 0}, {1, 1, 1, 1}, {-1, 1, 0, 1}};

rhi::BindGroupLayoutDesc array_layout(uint32_t count, rhi::BindingType type = rhi::BindingType::SampledTexture) {
    return {.entries = {{.binding = 0, .type = type, .stages = rhi::kStageFragment, .array_count = count}}, .name = "texture array"};
}

std::unique_ptr<rhi::Texture> solid(rhi::Device& d, std::array<uint8_t, 4> rgba, const std::string& name) {
    auto t = d.create_texture({.format = rhi::Format::RGBA8, .width = 1, .height = 1, .name = name});
    d.write_texture(*t, 0, 0, std::as_bytes(std::span(rgba)));
    return t;
}

rhi::GraphicsPipelineDesc pipeline_desc(const rhi::Shader& vs, const rhi::Shader& fs, const rhi::BindGroupLayout& layout) {
    rhi::GraphicsPipelineDesc p;
    p.vertex = &vs;
    p.fragment = &fs;
    p.vertex_buffers = {{.stride = sizeof(Vertex)}};
    p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2, .offset = 0},
                    {.location = 1, .format = rhi::VertexFormat::Float2, .offset = 8}};
    p.layout = {.groups = {&layout}};
    p.color_formats = {rhi::Format::RGBA8};
    p.name = "texture array";
    return p;
}

}  // namespace

TEST_CASE("a texture array samples the element each fragment indexes, unwritten elements unbound", "[conformance]") {
    auto d = test::make_device(test::backend_under_test());
    if (!d->info().bindless) {
        test::skip("no texture arrays (DeviceInfo::bindless false: " +
                   (d->info().bindless_note.empty() ? std::string("the backend has none") : d->info().bindless_note) +
                   "); the contract case shows the Unsupported error");
        return;
    }
    auto layout = d->create_bind_group_layout(array_layout(8));
    auto red = solid(*d, {255, 0, 0, 255}, "red"), green = solid(*d, {0, 255, 0, 255}, "green"), blue = solid(*d, {0, 0, 255, 255}, "blue");
    auto sampler = d->create_sampler({.name = "linear"});
    // Elements 0, 2 and 5 of 8; the others are never written (partially bound).
    auto group = d->create_bind_group({.layout = layout.get(),
                                       .entries = {{.binding = 0, .texture = red.get(), .sampler = sampler.get(), .array_element = 0},
                                                   {.binding = 0, .texture = green.get(), .sampler = sampler.get(), .array_element = 2},
                                                   {.binding = 0, .texture = blue.get(), .sampler = sampler.get(), .array_element = 5}},
                                       .name = "three of eight"});
    auto vs = test::load_shader(*d, "textured.vert");
    auto fs = test::load_shader(*d, "texture_array.frag");
    auto pipeline = d->create_graphics_pipeline(pipeline_desc(*vs, *fs, *layout));
    auto vb = d->create_buffer({.size = kQuad.size() * sizeof(Vertex), .usage = rhi::kBufferVertex, .name = "quad"});
    d->write_buffer(*vb, 0, test::as_bytes(kQuad));
    constexpr uint32_t kSize = 30;
    auto target = d->create_texture(
        {.format = rhi::Format::RGBA8, .width = kSize, .height = kSize, .usage = rhi::kTextureRenderTarget, .name = "target"});
    auto cmd = d->begin_commands();
    cmd->begin_render_pass({.colors = {{.texture = target.get()}}, .sampled = {red.get(), green.get(), blue.get()}, .name = "array"});
    cmd->set_pipeline(*pipeline);
    cmd->set_bind_group(0, *group);
    cmd->set_vertex_buffer(0, *vb);
    cmd->draw(6);
    cmd->end_render_pass();
    d->submit(*cmd);
    const test::Image img = test::read_image(*d, *target);
    const struct {
        uint32_t x;
        float r, g, b;
    } expect[] = {{2, 1, 0, 0}, {8, 1, 0, 0}, {12, 0, 1, 0}, {17, 0, 1, 0}, {22, 0, 0, 1}, {28, 0, 0, 1}};
    for (const auto& e : expect)
        for (uint32_t y : {1u, 15u, 28u}) {
            INFO("pixel " << e.x << "," << y);
            CHECK(img.channel(e.x, y, 0) == e.r);
            CHECK(img.channel(e.x, y, 1) == e.g);
            CHECK(img.channel(e.x, y, 2) == e.b);
        }
    test::require_no_messages(*d, "texture array");
}

TEST_CASE("texture arrays: Unsupported without descriptor indexing, misuse refused with it", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    if (!d->info().bindless) {
        CHECK(d->info().max_bindless_textures == 0);
        UNSUPPORTED(d->create_bind_group_layout(array_layout(4)), "bindless texture arrays");
        return;
    }
    REQUIRE(d->info().max_bindless_textures >= 4);
    MISUSE(d->create_bind_group_layout(array_layout(4, rhi::BindingType::StorageBuffer)),
           "array_count is for SampledTexture bindings only");
    UNSUPPORTED(d->create_bind_group_layout(array_layout(d->info().max_bindless_textures + 1)), "bindless texture arrays");
    auto layout = d->create_bind_group_layout(array_layout(4));
    auto tex = solid(*d, {1, 2, 3, 4}, "texel");
    auto sampler = d->create_sampler({.name = "linear"});
    const auto group = [&](std::vector<uint32_t> elements) {
        rhi::BindGroupDesc g{.layout = layout.get(), .name = "array group"};
        for (uint32_t e : elements) g.entries.push_back({.binding = 0, .texture = tex.get(), .sampler = sampler.get(), .array_element = e});
        return d->create_bind_group(g);
    };
    MISUSE(group({1, 4}), "array_element 4 is past the array's 4 elements");
    MISUSE(group({2, 2}), "array_element 2 has two entries");
    CHECK(group({}) != nullptr);  // partially bound: no element written at all is allowed
    CHECK(group({3}) != nullptr);
    // A non-array binding refuses an array_element; the shader and the layout must agree.
    auto single = d->create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageFragment}}, .name = "one texture"});
    MISUSE(d->create_bind_group(
               {.layout = single.get(), .entries = {{.binding = 0, .texture = tex.get(), .sampler = sampler.get(), .array_element = 1}}}),
           "on a binding that is not an array");
    auto vs = test::load_shader(*d, "textured.vert");
    auto one = test::load_shader(*d, "textured.frag");
    auto many = test::load_shader(*d, "texture_array.frag");
    MISUSE(d->create_graphics_pipeline(pipeline_desc(*vs, *one, *layout)), "is one texture in the shader but an array");
    MISUSE(d->create_graphics_pipeline(pipeline_desc(*vs, *many, *single)), "is a texture array in the shader but not in");
}
