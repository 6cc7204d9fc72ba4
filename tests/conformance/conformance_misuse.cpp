// Conformance: every misuse the validation layer (rhi/src/validation.cpp) rejects, triggered
// once on every device, with the words of its message. The layer sits above the backends, so
// the same call fails with the same text on Vulkan, GL and the null backend; each case then
// checks that the device is still usable and produced no driver message of its own.
#include <catch2/catch.hpp>

#include <cstring>

#include "../support/harness.h"
#include "conformance_common.h"

using namespace hm;
using Catch::Matchers::Contains;

namespace {

using test::Push;

// A small world every case starts from: a device, a colour pipeline (color.vert/.frag: one
// vertex buffer, 32 bytes of push constants), a textured pipeline (set 0: a sampled 2D texture)
// and a compute pipeline (compute_write.comp: a storage buffer and an RGBA16F image).
struct World {
    std::unique_ptr<rhi::Device> d = test::make_device(test::backend_under_test());
    std::unique_ptr<rhi::Shader> color_vs = test::load_shader(*d, "color.vert");
    std::unique_ptr<rhi::Shader> color_fs = test::load_shader(*d, "color.frag");
    std::unique_ptr<rhi::Shader> tex_vs = test::load_shader(*d, "textured.vert");
    std::unique_ptr<rhi::Shader> tex_fs = test::load_shader(*d, "textured.frag");
    std::unique_ptr<rhi::Shader> cs = test::load_shader(*d, "compute_write.comp");
    std::unique_ptr<rhi::Texture> target = d->create_texture({.format = rhi::Format::RGBA8,
                                                              .width = 8,
                                                              .height = 8,
                                                              .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                                              .name = "target"});
    std::unique_ptr<rhi::Texture> image = d->create_texture(
        {.format = rhi::Format::RGBA16F, .width = 8, .height = 8, .usage = rhi::kTextureStorage | rhi::kTextureSampled, .name = "image"});
    std::unique_ptr<rhi::Texture> tex = d->create_texture({.format = rhi::Format::RGBA8, .width = 4, .height = 4, .name = "tex"});
    std::unique_ptr<rhi::Sampler> sampler = d->create_sampler({.name = "sampler"});
    std::unique_ptr<rhi::Buffer> vertices = d->create_buffer({.size = 60, .usage = rhi::kBufferVertex, .name = "vertices"});
    std::unique_ptr<rhi::Buffer> indices = d->create_buffer({.size = 12, .usage = rhi::kBufferIndex, .name = "indices"});
    std::unique_ptr<rhi::Buffer> ubo = d->create_buffer({.size = 512, .usage = rhi::kBufferUniform, .name = "ubo"});
    std::unique_ptr<rhi::Buffer> ssbo = d->create_buffer({.size = 256, .usage = rhi::kBufferStorage, .name = "ssbo"});
    std::unique_ptr<rhi::BindGroupLayout> tex_layout = d->create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageFragment}}, .name = "tex layout"});
    std::unique_ptr<rhi::BindGroupLayout> ubo_layout = d->create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::UniformBuffer, .stages = rhi::kStageFragment}}, .name = "ubo layout"});
    std::unique_ptr<rhi::BindGroupLayout> compute_layout =
        d->create_bind_group_layout({.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute},
                                                 {.binding = 1,
                                                  .type = rhi::BindingType::StorageTexture,
                                                  .stages = rhi::kStageCompute,
                                                  .storage_format = rhi::Format::RGBA16F}},
                                     .name = "compute layout"});
    std::unique_ptr<rhi::BindGroup> tex_group = d->create_bind_group(
        {.layout = tex_layout.get(), .entries = {{.binding = 0, .texture = tex.get(), .sampler = sampler.get()}}, .name = "tex group"});
    std::unique_ptr<rhi::BindGroup> ubo_group =
        d->create_bind_group({.layout = ubo_layout.get(), .entries = {{.binding = 0, .buffer = ubo.get()}}, .name = "ubo group"});
    std::unique_ptr<rhi::BindGroup> compute_group =
        d->create_bind_group({.layout = compute_layout.get(),
                              .entries = {{.binding = 0, .buffer = ssbo.get()}, {.binding = 1, .texture = image.get()}},
                              .name = "compute group"});
    std::unique_ptr<rhi::Pipeline> color = d->create_graphics_pipeline(color_desc());
    std::unique_ptr<rhi::Pipeline> textured = d->create_graphics_pipeline(textured_desc());
    std::unique_ptr<rhi::Pipeline> compute = d->create_compute_pipeline(
        {.compute = cs.get(), .layout = {.groups = {compute_layout.get()}, .push_constant_size = 16}, .name = "compute"});

    World() {
        const std::vector<std::byte> texels(4 * 4 * 4);
        d->write_texture(*tex, 0, 0, texels);
        d->write_buffer(*vertices, 0, std::vector<std::byte>(60));
        d->write_buffer(*indices, 0, std::vector<std::byte>(12));
    }
    rhi::GraphicsPipelineDesc color_desc() const {
        rhi::GraphicsPipelineDesc p{.vertex = color_vs.get(), .fragment = color_fs.get()};
        p.vertex_buffers = {{.stride = 20}};
        p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2},
                        {.location = 1, .format = rhi::VertexFormat::Float3, .offset = 8}};
        p.layout.push_constant_size = sizeof(Push);
        p.color_formats = {rhi::Format::RGBA8};
        p.name = "color";
        return p;
    }
    rhi::GraphicsPipelineDesc textured_desc() const {
        rhi::GraphicsPipelineDesc p{.vertex = tex_vs.get(), .fragment = tex_fs.get()};
        p.vertex_buffers = {{.stride = 16}};
        p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2},
                        {.location = 1, .format = rhi::VertexFormat::Float2, .offset = 8}};
        p.layout = {.groups = {tex_layout.get()}, .push_constant_size = 16};
        p.color_formats = {rhi::Format::RGBA8};
        p.name = "textured";
        return p;
    }
    rhi::RenderPassDesc pass() const { return {.colors = {{.texture = target.get()}}, .name = "pass"}; }
    // A list with the colour pass open and the colour pipeline set.
    std::unique_ptr<rhi::CommandList> in_color_pass() {
        auto cmd = d->begin_commands();
        cmd->begin_render_pass(pass());
        cmd->set_pipeline(*color);
        return cmd;
    }
    // The device still records, submits and reads after the misuse, and said nothing itself.
    void still_works() {
        auto cmd = d->begin_commands();
        cmd->begin_render_pass({.colors = {{.texture = target.get(), .clear = {0, 1, 0, 1}}}, .name = "after"});
        cmd->end_render_pass();
        d->submit(*cmd);
        const auto bytes = d->read_texture(*target);
        REQUIRE(bytes.size() == 8 * 8 * 4);
        test::require_no_messages(*d, "after the misuse cases");
    }
};

}  // namespace

TEST_CASE("misuse: buffer, texture, sampler and shader descriptions", "[conformance][contract]") {
    World w;
    auto& d = *w.d;
    MISUSE(d.create_buffer({.size = 0, .name = "b"}), "rhi::create_buffer('b'): size is 0");
    MISUSE(d.create_buffer({.size = 4, .usage = 0, .name = "b"}), "usage is 0");
    MISUSE(d.create_texture({.format = rhi::Format::Undefined, .name = "t"}), "rhi::create_texture('t'): format is Undefined");
    MISUSE(d.create_texture({.width = 0, .name = "t"}), "must each be at least 1");
    MISUSE(d.create_texture({.usage = 0, .name = "t"}), "usage is 0; set kTextureSampled");
    MISUSE(d.create_texture({.width = 4, .height = 4, .mips = 4, .name = "t"}), "a 4x4 texture has at most 3");
    MISUSE(d.create_texture({.type = rhi::TextureType::Cube, .width = 4, .height = 4, .layers = 1, .name = "t"}),
           "a Cube needs layers = 6");
    MISUSE(d.create_texture({.layers = 2, .name = "t"}), "a Tex2D has layers = 1");
    MISUSE(d.create_texture({.format = rhi::Format::RGBA8_SRGB, .usage = rhi::kTextureStorage, .name = "t"}), "cannot be a storage image");
    MISUSE(d.create_texture({.format = rhi::Format::BC5, .width = 4, .height = 4, .usage = rhi::kTextureRenderTarget, .name = "t"}),
           "a compressed format cannot be a render target");
    UNSUPPORTED(d.create_texture({.width = d.info().max_texture_size + 1, .name = "t"}), "textures larger than");
    MISUSE(d.create_sampler({.min_lod = 2, .max_lod = 1, .name = "s"}), "rhi::create_sampler('s'): min_lod");
    MISUSE(d.create_sampler({.max_anisotropy = 0.5f, .name = "s"}), "max_anisotropy must be at least 1");
    MISUSE(d.create_shader({.stage = rhi::kStageVertex, .spirv = {1, 2, 3}, .name = "x.vert"}), "rhi::create_shader('x.vert'): not SPIR-V");
    MISUSE(d.create_shader({.stage = rhi::kStageAllGraphics, .spirv = test::test_spirv("color.vert"), .name = "x.vert"}),
           "stage must be exactly one");
    w.still_works();
}

TEST_CASE("misuse: bind group layouts and bind groups", "[conformance][contract]") {
    World w;
    auto& d = *w.d;
    using BT = rhi::BindingType;
    MISUSE(d.create_bind_group_layout({.entries = {{.binding = 1}, {.binding = 1}}, .name = "l"}),
           "rhi::create_bind_group_layout('l'): binding 1 appears twice");
    MISUSE(d.create_bind_group_layout({.entries = {{.binding = 0, .stages = 0}}, .name = "l"}), "binding 0 has no valid stages");
    MISUSE(d.create_bind_group_layout(
               {.entries = {{.binding = 0, .type = BT::StorageTexture, .storage_format = rhi::Format::RGBA8_SRGB}}, .name = "l"}),
           "storage_format RGBA8_SRGB cannot be a storage image");

    MISUSE(d.create_bind_group({.layout = nullptr, .name = "g"}), "rhi::create_bind_group('g'): BindGroupDesc::layout is null");
    MISUSE(d.create_bind_group({.layout = w.ubo_layout.get(),
                                .entries = {{.binding = 0, .buffer = w.ubo.get()}, {.binding = 5, .buffer = w.ubo.get()}},
                                .name = "g"}),
           "binding 5 is not in layout 'ubo layout'");
    MISUSE(d.create_bind_group({.layout = w.ubo_layout.get(),
                                .entries = {{.binding = 0, .buffer = w.ubo.get()}, {.binding = 0, .buffer = w.ubo.get()}},
                                .name = "g"}),
           "has two entries");
    MISUSE(d.create_bind_group({.layout = w.ubo_layout.get(), .name = "g"}), "has no entry");
    MISUSE(d.create_bind_group({.layout = w.ubo_layout.get(), .entries = {{.binding = 0, .texture = w.tex.get()}}, .name = "g"}),
           "needs a buffer");
    MISUSE(d.create_bind_group({.layout = w.ubo_layout.get(), .entries = {{.binding = 0, .buffer = w.ssbo.get()}}, .name = "g"}),
           "lacks usage kBufferUniform");
    MISUSE(d.create_bind_group(
               {.layout = w.ubo_layout.get(), .entries = {{.binding = 0, .buffer = w.ubo.get(), .offset = 256, .size = 512}}, .name = "g"}),
           "is outside buffer 'ubo'");
    MISUSE(
        d.create_bind_group({.layout = w.ubo_layout.get(), .entries = {{.binding = 0, .buffer = w.ubo.get(), .offset = 64}}, .name = "g"}),
        "not a multiple of kBufferOffsetAlignment (256)");
    MISUSE(d.create_bind_group({.layout = w.tex_layout.get(), .entries = {{.binding = 0, .sampler = w.sampler.get()}}, .name = "g"}),
           "needs a texture");
    auto arr = d.create_texture({.type = rhi::TextureType::Tex2DArray, .layers = 2, .name = "arr"});
    MISUSE(d.create_bind_group(
               {.layout = w.tex_layout.get(), .entries = {{.binding = 0, .texture = arr.get(), .sampler = w.sampler.get()}}, .name = "g"}),
           "texture 'arr' is 2D array but the layout declares 2D");
    MISUSE(d.create_bind_group({.layout = w.tex_layout.get(), .entries = {{.binding = 0, .texture = w.tex.get()}}, .name = "g"}),
           "needs a sampler");
    auto target_only = d.create_texture({.format = rhi::Format::RGBA8, .usage = rhi::kTextureRenderTarget, .name = "rt only"});
    MISUSE(d.create_bind_group({.layout = w.tex_layout.get(),
                                .entries = {{.binding = 0, .texture = target_only.get(), .sampler = w.sampler.get()}},
                                .name = "g"}),
           "lacks usage kTextureSampled");

    auto cube_layout = d.create_bind_group_layout(
        {.entries = {{.binding = 0, .type = BT::StorageTexture, .stages = rhi::kStageCompute, .texture_type = rhi::TextureType::Cube}},
         .name = "cube"});
    MISUSE(d.create_bind_group({.layout = cube_layout.get(), .entries = {{.binding = 0, .texture = w.image.get()}}, .name = "g"}),
           "but the layout declares a cube");
    auto storage_layout = d.create_bind_group_layout(
        {.entries = {{.binding = 0, .type = BT::StorageTexture, .stages = rhi::kStageCompute}}, .name = "storage"});
    MISUSE(
        d.create_bind_group({.layout = storage_layout.get(), .entries = {{.binding = 0, .texture = w.image.get(), .mip = 3}}, .name = "g"}),
        "mip 3 but texture 'image' has 1");
    auto r32f = d.create_texture({.format = rhi::Format::R32F, .usage = rhi::kTextureStorage, .name = "r32f"});
    MISUSE(d.create_bind_group({.layout = storage_layout.get(), .entries = {{.binding = 0, .texture = r32f.get()}}, .name = "g"}),
           "is R32F but the layout declares storage_format RGBA16F");
    w.still_works();
}

TEST_CASE("misuse: pipeline descriptions", "[conformance][contract]") {
    World w;
    auto& d = *w.d;
    auto p = w.color_desc();
    p.vertex = nullptr;
    MISUSE(d.create_graphics_pipeline(p), "rhi::create_graphics_pipeline('color'): needs a vertex shader");
    p = w.color_desc();
    p.vertex = w.color_fs.get();
    MISUSE(d.create_graphics_pipeline(p), "is a fragment shader but is used as the vertex shader");
    p = w.color_desc();
    p.layout.groups = {nullptr, nullptr, nullptr, nullptr, nullptr};
    MISUSE(d.create_graphics_pipeline(p), "at most kMaxBindGroups");
    p = w.color_desc();
    p.layout.push_constant_size = 30;
    MISUSE(d.create_graphics_pipeline(p), "push_constant_size 30 must be a multiple of 4");
    p = w.color_desc();
    p.color_formats = {};
    MISUSE(d.create_graphics_pipeline(p), "no colour formats and no depth format");
    p = w.color_desc();
    p.color_formats.assign(9, rhi::Format::RGBA8);
    MISUSE(d.create_graphics_pipeline(p), "at most kMaxColorAttachments");
    p = w.color_desc();
    p.color_formats = {rhi::Format::D32F};
    MISUSE(d.create_graphics_pipeline(p), "cannot be a colour attachment");
    p = w.color_desc();
    p.depth_format = rhi::Format::RGBA8;
    MISUSE(d.create_graphics_pipeline(p), "depth_format RGBA8 is not a depth format");
    p = w.color_desc();
    p.blend = {{}, {}};
    MISUSE(d.create_graphics_pipeline(p), "2 blend states for 1 colour formats");
    p = w.color_desc();
    p.attributes[1].buffer = 1;
    MISUSE(d.create_graphics_pipeline(p), "reads vertex buffer 1 but only 1 are described");
    p = w.color_desc();
    p.vertex_buffers.assign(17, {.stride = 20});
    MISUSE(d.create_graphics_pipeline(p), "at most kMaxVertexBuffers");
    if (!d.info().depth_clamp) {
        p = w.color_desc();
        p.depth.clamp = true;
        UNSUPPORTED(d.create_graphics_pipeline(p), "depth clamp");
    }
    // Points take their size from the vertex shader: color.vert writes none.
    p = w.color_desc();
    p.topology = rhi::Topology::PointList;
    MISUSE(d.create_graphics_pipeline(p), "topology PointList but vertex shader 'color.vert' does not write gl_PointSize");
    auto point_vs = test::load_shader(d, "point.vert");
    p.vertex = point_vs.get();
    CHECK(d.create_graphics_pipeline(p)->topology() == rhi::Topology::PointList);
    p = w.color_desc();
    p.topology = rhi::Topology::LineStrip;  // lines need no point size
    CHECK(d.create_graphics_pipeline(p)->topology() == rhi::Topology::LineStrip);
    MISUSE(d.create_compute_pipeline({.compute = nullptr, .name = "c"}), "rhi::create_compute_pipeline('c'): needs a compute shader");
    MISUSE(d.create_compute_pipeline({.compute = w.color_vs.get(), .name = "c"}), "is a vertex shader but is used as the compute shader");
    MISUSE(d.create_swapchain(64, 64, false), "rhi::create_swapchain: this device is headless");
    w.still_works();
}

TEST_CASE("misuse: uploads and readbacks", "[conformance][contract]") {
    World w;
    auto& d = *w.d;
    const std::vector<std::byte> bytes(64);
    MISUSE(d.write_buffer(*w.ubo, 500, bytes), "rhi::write_buffer('ubo'): 64 bytes at offset 500 exceed its size 512");
    MISUSE(d.write_texture(*w.tex, 1, 0, bytes), "rhi::write_texture('tex'): mip 1 layer 0 is out of range");
    MISUSE(d.write_texture(*w.tex, 0, 0, std::span(bytes).first(10)), "got 10 bytes; a tightly packed 4x4 RGBA8 level is 64");
    MISUSE(d.read_texture(*w.tex, 0, 1), "rhi::read_texture('tex'): mip 0 layer 1 is out of range");
    MISUSE(d.read_buffer(*w.ubo, 256, 512), "rhi::read_buffer('ubo'): range [256, +512) exceeds its size 512");
    // Reading what nothing wrote is not an error but a warning, on every backend.
    auto fresh = d.create_texture({.format = rhi::Format::RGBA8, .width = 2, .height = 2, .name = "fresh"});
    CHECK(d.read_texture(*fresh).size() == 16);
    const auto messages = d.take_messages();
    REQUIRE(messages.size() == 1);
    CHECK(messages[0].severity == rhi::MessageSeverity::Warning);
    CHECK_THAT(messages[0].text, Contains("rhi::read_texture('fresh', mip 0, layer 0): nothing was ever written there"));
    w.still_works();
}

TEST_CASE("misuse: passes and attachments", "[conformance][contract]") {
    World w;
    auto& d = *w.d;
    auto cmd = d.begin_commands();
    MISUSE(cmd->draw(3), "rhi::draw: outside a pass");
    MISUSE(cmd->end_render_pass(), "rhi::end_render_pass: outside a pass");
    MISUSE(cmd->begin_render_pass({.name = "empty"}), "rhi::begin_render_pass('empty'): no colour or depth attachment");
    rhi::RenderPassDesc many{.name = "many"};
    many.colors.assign(9, {.texture = w.target.get()});
    MISUSE(cmd->begin_render_pass(many), "at most kMaxColorAttachments");
    MISUSE(cmd->begin_render_pass({.colors = {{.texture = nullptr}}, .name = "p"}), "colour attachment 0 has no texture");
    MISUSE(cmd->begin_render_pass({.colors = {{.texture = w.tex.get()}}, .name = "p"}),
           "colour attachment 0 'tex' lacks kTextureRenderTarget");
    auto depth =
        d.create_texture({.format = rhi::Format::D32F, .width = 8, .height = 8, .usage = rhi::kTextureRenderTarget, .name = "depth"});
    auto small =
        d.create_texture({.format = rhi::Format::D32F, .width = 4, .height = 4, .usage = rhi::kTextureRenderTarget, .name = "small depth"});
    MISUSE(cmd->begin_render_pass({.colors = {{.texture = depth.get()}}, .name = "p"}), "has a depth format; use RenderPassDesc::depth");
    MISUSE(cmd->begin_render_pass({.depth = rhi::DepthAttachment{.texture = w.target.get()}, .name = "p"}),
           "the depth attachment 'target' is not a depth format");
    MISUSE(cmd->begin_render_pass({.colors = {{.texture = w.target.get(), .mip = 1}}, .name = "p"}), "mip 1 / layer 0 is out of range");
    MISUSE(cmd->begin_render_pass(
               {.colors = {{.texture = w.target.get()}}, .depth = rhi::DepthAttachment{.texture = small.get()}, .name = "p"}),
           "'small depth' is 4x4 but the first attachment is 8x8; attachments must be the same size");
    MISUSE(cmd->begin_render_pass({.colors = {{.texture = w.target.get()}}, .sampled = {nullptr}, .name = "p"}),
           "null texture in RenderPassDesc::sampled");
    auto rt_only = d.create_texture({.format = rhi::Format::RGBA8, .usage = rhi::kTextureRenderTarget, .name = "rt only"});
    MISUSE(cmd->begin_render_pass({.colors = {{.texture = w.target.get()}}, .sampled = {rt_only.get()}, .name = "p"}),
           "sampled texture 'rt only' lacks kTextureSampled");
    MISUSE(cmd->begin_compute_pass({.storage = {w.tex.get()}, .name = "c"}),
           "rhi::begin_compute_pass('c'): storage texture 'tex' lacks kTextureStorage");
    MISUSE(cmd->begin_compute_pass({.sampled = {nullptr}, .name = "c"}), "null texture in ComputePassDesc::sampled");

    cmd->begin_render_pass(w.pass());
    MISUSE(cmd->begin_render_pass(w.pass()), "rhi::begin_render_pass('pass') in pass 'pass': the pass is still open");
    MISUSE(cmd->dispatch(1), "rhi::dispatch in pass 'pass': belongs in a compute pass");
    MISUSE(cmd->set_viewport(0, 0, 0, 8), "width and height must be positive");
    MISUSE(cmd->set_scissor(-1, 0, 8, 8), "x and y must not be negative");
    MISUSE(cmd->set_pipeline(*w.compute), "a compute pipeline in a render pass");
    cmd->end_render_pass();
    MISUSE(cmd->set_pipeline(*w.color), "outside a pass; begin a pass first");
    cmd->begin_compute_pass({.name = "c"});
    MISUSE(cmd->set_pipeline(*w.color), "a graphics pipeline in a compute pass");
    MISUSE(cmd->draw(3), "rhi::draw in pass 'c': belongs in a render pass");
    cmd->end_compute_pass();
    // A pipeline made for other attachment formats.
    auto other = w.color_desc();
    other.color_formats = {rhi::Format::RGBA16F};
    auto p16 = d.create_graphics_pipeline(other);
    cmd->begin_render_pass(w.pass());
    MISUSE(cmd->set_pipeline(*p16),
           "the pipeline renders to colour [RGBA16F] depth Undefined but the pass has colour [RGBA8] depth Undefined");
    cmd->end_render_pass();
    d.submit(*cmd);
    w.still_works();
}

TEST_CASE("misuse: bindings at draw and dispatch", "[conformance][contract]") {
    World w;
    auto& d = *w.d;
    const Push push;
    {
        auto cmd = d.begin_commands();
        cmd->begin_render_pass(w.pass());
        MISUSE(cmd->push_constants(&push, sizeof push), "rhi::push_constants in pass 'pass': no pipeline is set");
        MISUSE(cmd->draw(3), "rhi::draw in pass 'pass': no pipeline is set");
        cmd->set_pipeline(*w.color);
        MISUSE(cmd->push_constants(&push, 16, 24), "16 bytes at offset 24: pipeline 'color' declares push_constant_size 32");
        MISUSE(cmd->push_constants(&push, 6), "offset and size are multiples of 4");
        MISUSE(cmd->push_constants(nullptr, 16), "data is null");
        MISUSE(cmd->set_bind_group(4, *w.ubo_group),
               "rhi::set_bind_group(4, 'ubo group') in pass 'pass': index is at least kMaxBindGroups");
        MISUSE(cmd->set_vertex_buffer(16, *w.vertices), "slot is at least kMaxVertexBuffers");
        MISUSE(cmd->set_vertex_buffer(0, *w.indices),
               "rhi::set_vertex_buffer(0, 'indices') in pass 'pass': the buffer lacks kBufferVertex");
        MISUSE(cmd->set_vertex_buffer(0, *w.vertices, 60), "offset 60 is past the buffer's end");
        MISUSE(cmd->set_index_buffer(*w.vertices, rhi::IndexType::U16), "the buffer lacks kBufferIndex");
        MISUSE(cmd->set_index_buffer(*w.indices, rhi::IndexType::U32, 2), "offset 2 is not a multiple of the index size (4)");
        MISUSE(cmd->draw(3), "has a 32-byte push-constant block that was not wholly written since set_pipeline()");
        cmd->push_constants(&push, 16);
        MISUSE(cmd->draw(3), "push constants do not survive set_pipeline");
        cmd->push_constants(reinterpret_cast<const std::byte*>(&push) + 16, 16, 16);
        MISUSE(cmd->draw(3), "pipeline 'color' reads vertex buffer 0 but none is set");
        cmd->set_vertex_buffer(0, *w.vertices);
        MISUSE(cmd->draw_indexed(3), "rhi::draw_indexed in pass 'pass': no index buffer is set");
        cmd->draw(3);  // everything in place now
        cmd->set_pipeline(*w.color);
        MISUSE(cmd->draw(3), "not wholly written since set_pipeline()");  // again after set_pipeline
        cmd->push_constants(&push, sizeof push);
        cmd->draw(3);
        cmd->set_pipeline(*w.textured);
        cmd->push_constants(&push, 16);
        MISUSE(cmd->draw(3), "pipeline 'textured' uses set 0 (layout 'tex layout') but no bind group is bound there");
        cmd->set_bind_group(0, *w.ubo_group);
        MISUSE(cmd->draw(3), "bind group 'ubo group' at set 0 has layout 'ubo layout' but pipeline 'textured' expects 'tex layout'");
        // A different layout object with the same entries is compatible.
        auto twin = d.create_bind_group_layout(
            {.entries = {{.binding = 0, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageFragment}}, .name = "twin"});
        auto twin_group = d.create_bind_group(
            {.layout = twin.get(), .entries = {{.binding = 0, .texture = w.tex.get(), .sampler = w.sampler.get()}}, .name = "twin group"});
        cmd->set_bind_group(0, *twin_group);
        cmd->draw(3);
        // The render target cannot be sampled in the pass that renders to it.
        auto target_group = d.create_bind_group({.layout = w.tex_layout.get(),
                                                 .entries = {{.binding = 0, .texture = w.target.get(), .sampler = w.sampler.get()}},
                                                 .name = "target group"});
        MISUSE(cmd->set_bind_group(0, *target_group),
               "samples texture 'target' (binding 0, mip 0, layer 0) that this pass did not declare sampled; add it to "
               "RenderPassDesc::sampled");
        cmd->end_render_pass();
        cmd->begin_compute_pass({.name = "c"});
        MISUSE(cmd->set_bind_group(0, *w.compute_group),
               "writes texture 'image' (binding 1, mip 0, layer 0) that this pass did not declare as storage; add it to "
               "ComputePassDesc::storage");
        cmd->end_compute_pass();
        cmd->begin_compute_pass({.storage = {w.image.get()}, .name = "c"});
        cmd->set_pipeline(*w.compute);
        cmd->set_bind_group(0, *w.compute_group);
        MISUSE(cmd->dispatch(1), "rhi::dispatch in pass 'c': pipeline 'compute' has a 16-byte push-constant block");
        const uint32_t size[4] = {8, 8, 0, 0};
        cmd->push_constants(size, sizeof size);
        cmd->dispatch(1, 1);
        cmd->end_compute_pass();
        d.submit(*cmd);
    }
    w.still_works();
}

TEST_CASE("misuse: timers, labels and submission", "[conformance][contract]") {
    World w;
    auto& d = *w.d;
    {
        auto cmd = d.begin_commands();
        MISUSE(cmd->end_timer(), "rhi::end_timer: no timer is open");
        MISUSE(cmd->pop_label(), "rhi::pop_label: no label is open");
        cmd->begin_timer("a");
        MISUSE(cmd->begin_timer("b"), "rhi::begin_timer('b'): timer 'a' is still open; timers do not nest");
        MISUSE(d.submit(*cmd), "rhi::submit: timer 'a' is still open");
        cmd->end_timer();
        for (uint32_t i = 1; i < rhi::kMaxTimersPerList; ++i) {
            cmd->begin_timer("t");
            cmd->end_timer();
        }
        MISUSE(cmd->begin_timer("one too many"), "kMaxTimersPerList (64)");
        cmd->push_label("l");
        MISUSE(d.submit(*cmd), "rhi::submit: 1 debug label(s) are still open");
        cmd->pop_label();
        cmd->begin_render_pass(w.pass());
        MISUSE(d.submit(*cmd), "rhi::submit: pass 'pass' is still open");
        cmd->end_render_pass();
        d.submit(*cmd);
        MISUSE(d.submit(*cmd), "rhi::submit: the command list was already submitted");
        MISUSE(cmd->begin_render_pass(w.pass()), "rhi::begin_render_pass: the command list was already submitted");
        d.wait_idle();
        CHECK(d.timer_results().size() == rhi::kMaxTimersPerList);
    }
    {
        auto other = test::make_device(test::backend_under_test());
        auto cmd = other->begin_commands();
        MISUSE(d.submit(*cmd), "rhi::submit: the command list was made by another device");
        other->submit(*cmd);
        test::require_no_messages(*other, "the other device");
    }
    w.still_works();
}

TEST_CASE("misuse: a swapchain presents only an image it acquired", "[conformance][contract]") {
    // Swapchains need a window, which the test machines do not have; the rule lives in the
    // layer, so the null backend's swapchain (made for an empty WindowSystem) shows it for all.
    auto d = rhi::create_device({.backend = rhi::Backend::Null, .window = rhi::WindowSystem{}});
    REQUIRE(d->info().presentable);
    auto sc = d->create_swapchain(32, 16, false);
    MISUSE(sc->present(), "rhi::Swapchain::present: no image was acquired since the last present()");
    const rhi::Texture* image = sc->acquire();
    REQUIRE(image != nullptr);
    CHECK(sc->acquire() == image);  // the same image until present
    CHECK(image->width() == 32);
    sc->present();
    MISUSE(sc->present(), "no image was acquired");
    sc->resize(0, 0);  // minimised: nothing to acquire, so nothing to present
    CHECK(sc->acquire() == nullptr);
    MISUSE(sc->present(), "call acquire() first (and skip the frame if it returns null)");
}
