// Conformance: textures and samplers (filtering, wrap, mips, sRGB, arrays, cubes, depth
// compare), compute writing buffers and images, buffer visibility between passes.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <span>

#include "../support/harness.h"
#include "../support/rhi_error.h"
#include "../support/skip.h"

using namespace hm;
using hm::test::Image;

namespace {

struct TexVertex {
    float x, y, u, v;
};

// A quad covering the target, uv (0,0) at the top-left pixel centre side.
const std::vector<TexVertex> kQuad = {{-1, -1, 0, 0}, {1, -1, 1, 0}, {1, 1, 1, 1}, {-1, -1, 0, 0}, {1, 1, 1, 1}, {-1, 1, 0, 1}};

struct TexPush {
    float params[4] = {1, -1, 0, 0};  // uv scale, lod (<0 implicit), uv offset
};

std::vector<uint8_t> checker(uint32_t w, uint32_t h, uint32_t cell) {
    std::vector<uint8_t> px(size_t(w) * h * 4);
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            const bool on = ((x / cell) + (y / cell)) % 2 == 0;
            uint8_t* p = &px[(size_t(y) * w + x) * 4];
            p[0] = on ? 255 : 20;
            p[1] = uint8_t(x * 255 / (w - 1));
            p[2] = uint8_t(y * 255 / (h - 1));
            p[3] = 255;
        }
    return px;
}

// Draws a full-target quad with `fs` sampling `groups[0]` (and optional more groups).
Image draw_textured(rhi::Device& d, const std::string& fs_name, const std::vector<const rhi::BindGroupLayout*>& layouts,
                    const std::vector<const rhi::BindGroup*>& groups, const std::vector<const rhi::Texture*>& sampled, const TexPush& push,
                    uint32_t size = 32) {
    auto vs = test::load_shader(d, "textured.vert");
    auto fs = test::load_shader(d, fs_name);
    rhi::GraphicsPipelineDesc p;
    p.vertex = vs.get();
    p.fragment = fs.get();
    p.vertex_buffers = {{.stride = sizeof(TexVertex)}};
    p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2, .offset = 0},
                    {.location = 1, .format = rhi::VertexFormat::Float2, .offset = 8}};
    p.layout = {.groups = layouts, .push_constant_size = sizeof(TexPush)};
    p.color_formats = {rhi::Format::RGBA8};
    p.name = fs_name;
    auto pipeline = d.create_graphics_pipeline(p);
    auto vb = d.create_buffer({.size = kQuad.size() * sizeof(TexVertex), .usage = rhi::kBufferVertex, .name = "quad"});
    d.write_buffer(*vb, 0, test::as_bytes(kQuad));
    auto target = d.create_texture(
        {.format = rhi::Format::RGBA8, .width = size, .height = size, .usage = rhi::kTextureRenderTarget, .name = "target"});
    auto cmd = d.begin_commands();
    cmd->begin_render_pass({.colors = {{.texture = target.get()}}, .sampled = sampled, .name = "textured"});
    cmd->set_pipeline(*pipeline);
    for (uint32_t i = 0; i < groups.size(); ++i) cmd->set_bind_group(i, *groups[i]);
    cmd->push_constants(&push, sizeof(push));
    cmd->set_vertex_buffer(0, *vb);
    cmd->draw(6);
    cmd->end_render_pass();
    d.submit(*cmd);
    return test::read_image(d, *target);
}

std::unique_ptr<rhi::BindGroupLayout> one_texture_layout(rhi::Device& d, rhi::TextureType type = rhi::TextureType::Tex2D) {
    return d.create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageFragment, .texture_type = type}},
         .name = "texture"});
}

Image sample_checker(rhi::Device& d, const rhi::SamplerDesc& sd, const TexPush& push, rhi::Format format = rhi::Format::RGBA8) {
    auto tex = d.create_texture({.format = format, .width = 8, .height = 8, .name = "checker"});
    auto px = checker(8, 8, 2);
    d.write_texture(*tex, 0, 0, std::as_bytes(std::span(px)));
    auto sampler = d.create_sampler(sd);
    auto layout = one_texture_layout(d);
    auto group = d.create_bind_group(
        {.layout = layout.get(), .entries = {{.binding = 0, .texture = tex.get(), .sampler = sampler.get()}}, .name = "checker"});
    return draw_textured(d, "textured.frag", {layout.get()}, {group.get()}, {tex.get()}, push);
}

}  // namespace

TEST_CASE("texture upload rows and nearest sampling", "[conformance]") {
    Image img = test::render_parity("sample-nearest", [](rhi::Device& d) {
        return sample_checker(
            d,
            {.min_filter = rhi::Filter::Nearest, .mag_filter = rhi::Filter::Nearest, .mip_filter = rhi::Filter::Nearest, .name = "nearest"},
            {});
    });
    // 32 px target over an 8 px texture: texel (0,0) covers pixels 0..3; row 0 = v 0 = top.
    CHECK(img.channel(1, 1, 0) == 1.0f);            // checker cell "on"
    CHECK(img.channel(9, 1, 0) == 20.0f / 255.0f);  // next cell
    CHECK(img.channel(1, 1, 2) == 0.0f);            // blue = y gradient: 0 on the top row
    CHECK(img.channel(1, 30, 2) == 1.0f);           // 255 on the bottom row
}

TEST_CASE("linear filtering and wrap modes", "[conformance]") {
    test::render_parity("sample-linear-repeat", [](rhi::Device& d) {
        return sample_checker(d, {.name = "linear repeat"}, {{2.0f, -1, 0, 0}});
    });
    Image clamp = test::render_parity("sample-linear-clamp", [](rhi::Device& d) {
        return sample_checker(d, {.wrap_u = rhi::Wrap::ClampToEdge, .wrap_v = rhi::Wrap::ClampToEdge, .name = "linear clamp"},
                              {{2.0f, -1, 0, 0}});
    });
    // uv > 1 on the right half: clamped to the last column (green = 255).
    CHECK(clamp.channel(30, 16, 1) == 1.0f);
    Image mirror = test::render_parity("sample-mirror", [](rhi::Device& d) {
        return sample_checker(
            d,
            {.min_filter = rhi::Filter::Nearest, .mag_filter = rhi::Filter::Nearest, .wrap_u = rhi::Wrap::MirroredRepeat, .name = "mirror"},
            {{2.0f, -1, 0, 0}});
    });
    // Mirrored: the pixel just right of the centre repeats the last column (green 255).
    CHECK(mirror.channel(17, 2, 1) == 1.0f);
}

TEST_CASE("mip chain: explicit lod picks each level", "[conformance]") {
    for (uint32_t lod = 0; lod < 3; ++lod) {
        Image img = test::render_parity("mips-lod" + std::to_string(lod), [&](rhi::Device& d) {
            auto tex = d.create_texture({.format = rhi::Format::RGBA8, .width = 4, .height = 4, .mips = 3, .name = "mips"});
            const uint8_t colors[3][4] = {{255, 0, 0, 255}, {0, 255, 0, 255}, {0, 0, 255, 255}};
            for (uint32_t m = 0; m < 3; ++m) {
                const uint32_t s = 4u >> m;
                std::vector<uint8_t> px;
                for (uint32_t i = 0; i < s * s; ++i) px.insert(px.end(), colors[m], colors[m] + 4);
                d.write_texture(*tex, m, 0, std::as_bytes(std::span(px)));
            }
            auto sampler = d.create_sampler({.min_filter = rhi::Filter::Nearest,
                                             .mag_filter = rhi::Filter::Nearest,
                                             .mip_filter = rhi::Filter::Nearest,
                                             .name = "mip nearest"});
            auto layout = one_texture_layout(d);
            auto group = d.create_bind_group(
                {.layout = layout.get(), .entries = {{.binding = 0, .texture = tex.get(), .sampler = sampler.get()}}, .name = "mips"});
            return draw_textured(d, "textured.frag", {layout.get()}, {group.get()}, {tex.get()}, {{1, float(lod), 0, 0}}, 8);
        });
        CHECK(img.channel(4, 4, lod) == 1.0f);
    }
}

TEST_CASE("sRGB texture decodes to linear, sRGB target encodes", "[conformance]") {
    Image img = test::render_parity("srgb", [](rhi::Device& d) {
        auto tex = d.create_texture({.format = rhi::Format::RGBA8_SRGB, .width = 2, .height = 2, .name = "srgb"});
        const std::vector<uint8_t> px = {188, 188, 188, 255, 188, 188, 188, 255,
                                         188, 188, 188, 255, 188, 188, 188, 255};  // sRGB 188 ~ linear 0.5
        d.write_texture(*tex, 0, 0, std::as_bytes(std::span(px)));
        auto sampler = d.create_sampler({.min_filter = rhi::Filter::Nearest, .mag_filter = rhi::Filter::Nearest, .name = "nearest"});
        auto layout = one_texture_layout(d);
        auto group = d.create_bind_group(
            {.layout = layout.get(), .entries = {{.binding = 0, .texture = tex.get(), .sampler = sampler.get()}}, .name = "srgb"});
        auto vs = test::load_shader(d, "textured.vert");
        auto fs = test::load_shader(d, "textured.frag");
        rhi::GraphicsPipelineDesc p{.vertex = vs.get(), .fragment = fs.get()};
        p.vertex_buffers = {{.stride = sizeof(TexVertex)}};
        p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2, .offset = 0},
                        {.location = 1, .format = rhi::VertexFormat::Float2, .offset = 8}};
        p.layout = {.groups = {layout.get()}, .push_constant_size = sizeof(TexPush)};
        p.color_formats = {rhi::Format::RGBA16F};
        p.name = "srgb decode";
        auto linear_pipe = d.create_graphics_pipeline(p);
        p.color_formats = {rhi::Format::RGBA8_SRGB};
        p.name = "srgb encode";
        auto srgb_pipe = d.create_graphics_pipeline(p);
        auto vb = d.create_buffer({.size = kQuad.size() * sizeof(TexVertex), .usage = rhi::kBufferVertex, .name = "quad"});
        d.write_buffer(*vb, 0, test::as_bytes(kQuad));
        auto linear = d.create_texture(
            {.format = rhi::Format::RGBA16F, .width = 8, .height = 8, .usage = rhi::kTextureRenderTarget, .name = "linear"});
        auto encoded = d.create_texture(
            {.format = rhi::Format::RGBA8_SRGB, .width = 8, .height = 8, .usage = rhi::kTextureRenderTarget, .name = "encoded"});
        TexPush push;
        auto cmd = d.begin_commands();
        for (auto [pipe, target] : {std::pair{linear_pipe.get(), linear.get()}, std::pair{srgb_pipe.get(), encoded.get()}}) {
            cmd->begin_render_pass({.colors = {{.texture = target}}, .sampled = {tex.get()}, .name = "srgb"});
            cmd->set_pipeline(*pipe);
            cmd->set_bind_group(0, *group);
            cmd->push_constants(&push, sizeof(push));
            cmd->set_vertex_buffer(0, *vb);
            cmd->draw(6);
            cmd->end_render_pass();
        }
        d.submit(*cmd);
        Image lin = test::read_image(d, *linear);
        CHECK(std::abs(lin.channel(3, 3, 0) - 0.5029f) < 0.002f);  // decoded to linear
        CHECK(lin.channel(3, 3, 3) == 1.0f);                       // alpha is never sRGB
        return test::read_image(d, *encoded);
    });
    CHECK(std::abs(img.channel(3, 3, 0) * 255.0f - 188.0f) <= 1.0f);  // round trip
}

TEST_CASE("bind groups in two sets: texture and uniform buffer", "[conformance]") {
    Image img = test::render_parity("two-sets", [](rhi::Device& d) {
        auto tex = d.create_texture({.format = rhi::Format::RGBA8, .width = 1, .height = 1, .name = "white"});
        const std::vector<uint8_t> white(4, 255);
        d.write_texture(*tex, 0, 0, std::as_bytes(std::span(white)));
        auto sampler = d.create_sampler({.name = "linear"});
        auto tex_layout = one_texture_layout(d);
        auto ubo_layout = d.create_bind_group_layout(
            {.entries = {{.binding = 0, .type = rhi::BindingType::UniformBuffer, .stages = rhi::kStageFragment}}, .name = "params"});
        auto ubo = d.create_buffer({.size = 16, .usage = rhi::kBufferUniform, .memory = rhi::Memory::Upload, .name = "params"});
        const std::vector<float> color = {0.0f, 0.5f, 1.0f, 1.0f};
        d.write_buffer(*ubo, 0, test::as_bytes(color));
        auto g0 = d.create_bind_group(
            {.layout = tex_layout.get(), .entries = {{.binding = 0, .texture = tex.get(), .sampler = sampler.get()}}, .name = "tex"});
        auto g1 = d.create_bind_group({.layout = ubo_layout.get(), .entries = {{.binding = 0, .buffer = ubo.get()}}, .name = "params"});
        return draw_textured(d, "uniform_color.frag", {tex_layout.get(), ubo_layout.get()}, {g0.get(), g1.get()}, {tex.get()}, {}, 8);
    });
    CHECK(img.channel(4, 4, 0) == 0.0f);
    CHECK(std::abs(img.channel(4, 4, 1) - 0.5f) <= 0.51f / 255.0f);
    CHECK(img.channel(4, 4, 2) == 1.0f);
}

TEST_CASE("2D array layers and cube faces", "[conformance]") {
    Image img = test::render_parity("array-cube", [](rhi::Device& d) {
        auto array = d.create_texture(
            {.type = rhi::TextureType::Tex2DArray, .format = rhi::Format::RGBA8, .width = 2, .height = 2, .layers = 3, .name = "array"});
        auto cube = d.create_texture(
            {.type = rhi::TextureType::Cube, .format = rhi::Format::RGBA8, .width = 2, .height = 2, .layers = 6, .name = "cube"});
        for (uint32_t l = 0; l < 3; ++l) {
            std::vector<uint8_t> px;
            for (int i = 0; i < 4; ++i)
                px.insert(px.end(), {uint8_t(l == 0 ? 255 : 0), uint8_t(l == 1 ? 255 : 0), uint8_t(l == 2 ? 255 : 0), 255});
            d.write_texture(*array, 0, l, std::as_bytes(std::span(px)));
        }
        for (uint32_t f = 0; f < 6; ++f) {
            std::vector<uint8_t> px;
            for (int i = 0; i < 4; ++i) px.insert(px.end(), {uint8_t(40 * (f + 1)), uint8_t(f), 0, 255});
            d.write_texture(*cube, 0, f, std::as_bytes(std::span(px)));
        }
        auto sampler = d.create_sampler({.min_filter = rhi::Filter::Nearest,
                                         .mag_filter = rhi::Filter::Nearest,
                                         .wrap_u = rhi::Wrap::ClampToEdge,
                                         .wrap_v = rhi::Wrap::ClampToEdge,
                                         .wrap_w = rhi::Wrap::ClampToEdge,
                                         .name = "nearest"});
        auto layout = d.create_bind_group_layout({.entries = {{.binding = 0,
                                                               .type = rhi::BindingType::SampledTexture,
                                                               .stages = rhi::kStageFragment,
                                                               .texture_type = rhi::TextureType::Tex2DArray},
                                                              {.binding = 1,
                                                               .type = rhi::BindingType::SampledTexture,
                                                               .stages = rhi::kStageFragment,
                                                               .texture_type = rhi::TextureType::Cube}},
                                                  .name = "layered"});
        auto group = d.create_bind_group({.layout = layout.get(),
                                          .entries = {{.binding = 0, .texture = array.get(), .sampler = sampler.get()},
                                                      {.binding = 1, .texture = cube.get(), .sampler = sampler.get()}},
                                          .name = "layered"});
        return draw_textured(d, "layered.frag", {layout.get()}, {group.get()}, {array.get(), cube.get()}, {{1.0f, 0, 0, 0}}, 24);
    });
    CHECK(img.channel(4, 10, 1) == 1.0f);  // array layer 1 is green
    for (uint32_t f = 0; f < 6; ++f) {
        INFO("cube face " << f);
        CHECK(std::abs(img.channel(18, f * 4 + 2, 0) - float(40 * (f + 1)) / 255.0f) < 1e-6f);
    }
}

TEST_CASE("render to a depth texture, then sample it with a compare sampler", "[conformance]") {
    Image img = test::render_parity("shadow-compare", [](rhi::Device& d) {
        // A depth map holding 0.5 everywhere (clear), sampled with LESS compare against uv.x:
        // lit (1) where ref < 0.5, shadowed (0) where ref > 0.5.
        auto depth = d.create_texture({.format = rhi::Format::D32F,
                                       .width = 16,
                                       .height = 16,
                                       .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                       .name = "shadow map"});
        auto cmd = d.begin_commands();
        cmd->begin_render_pass({.depth = rhi::DepthAttachment{.texture = depth.get(), .clear = 0.5f}, .name = "shadow clear"});
        cmd->end_render_pass();
        d.submit(*cmd);
        auto sampler = d.create_sampler({.min_filter = rhi::Filter::Nearest,
                                         .mag_filter = rhi::Filter::Nearest,
                                         .mip_filter = rhi::Filter::Nearest,
                                         .wrap_u = rhi::Wrap::ClampToEdge,
                                         .wrap_v = rhi::Wrap::ClampToEdge,
                                         .compare = rhi::CompareOp::Less,
                                         .name = "compare"});
        auto layout = one_texture_layout(d);
        auto group = d.create_bind_group(
            {.layout = layout.get(), .entries = {{.binding = 0, .texture = depth.get(), .sampler = sampler.get()}}, .name = "shadow"});
        return draw_textured(d, "shadow_compare.frag", {layout.get()}, {group.get()}, {depth.get()}, {}, 16);
    });
    CHECK(img.channel(2, 8, 0) == 1.0f);
    CHECK(img.channel(13, 8, 0) == 0.0f);
}

TEST_CASE("compute writes a storage buffer and an image, a later pass reads them", "[conformance]") {
    std::vector<uint32_t> words;
    Image img = test::render_parity("compute", [&](rhi::Device& d) {
        auto write = test::load_shader(d, "compute_write.comp");
        auto read = test::load_shader(d, "compute_read.comp");
        auto wl =
            d.create_bind_group_layout({.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute},
                                                    {.binding = 1,
                                                     .type = rhi::BindingType::StorageTexture,
                                                     .stages = rhi::kStageCompute,
                                                     .storage_format = rhi::Format::RGBA16F}},
                                        .name = "write"});
        auto rl =
            d.create_bind_group_layout({.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute},
                                                    {.binding = 1, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute},
                                                    {.binding = 2, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageCompute}},
                                        .name = "read"});
        auto wp = d.create_compute_pipeline(
            {.compute = write.get(), .layout = {.groups = {wl.get()}, .push_constant_size = 16}, .name = "write"});
        auto rp = d.create_compute_pipeline({.compute = read.get(), .layout = {.groups = {rl.get()}}, .name = "read"});
        auto buf = d.create_buffer({.size = 256 * 4, .usage = rhi::kBufferStorage, .name = "data"});
        auto out = d.create_buffer({.size = 256 * 4, .usage = rhi::kBufferStorage, .name = "out"});
        auto image = d.create_texture({.format = rhi::Format::RGBA16F,
                                       .width = 16,
                                       .height = 16,
                                       .usage = rhi::kTextureStorage | rhi::kTextureSampled,
                                       .name = "image"});
        auto sampler = d.create_sampler({.min_filter = rhi::Filter::Nearest, .mag_filter = rhi::Filter::Nearest, .name = "nearest"});
        auto wg = d.create_bind_group({.layout = wl.get(),
                                       .entries = {{.binding = 0, .buffer = buf.get()}, {.binding = 1, .texture = image.get()}},
                                       .name = "write"});
        auto rg = d.create_bind_group({.layout = rl.get(),
                                       .entries = {{.binding = 0, .buffer = buf.get()},
                                                   {.binding = 1, .buffer = out.get()},
                                                   {.binding = 2, .texture = image.get(), .sampler = sampler.get()}},
                                       .name = "read"});
        auto cmd = d.begin_commands();
        cmd->begin_compute_pass({.storage = {image.get()}, .name = "write"});
        cmd->set_pipeline(*wp);
        cmd->set_bind_group(0, *wg);
        const uint32_t size[4] = {16, 16, 0, 0};
        cmd->push_constants(size, sizeof(size));
        cmd->dispatch(2, 2);
        cmd->end_compute_pass();
        cmd->begin_compute_pass({.sampled = {image.get()}, .name = "read"});
        cmd->set_pipeline(*rp);
        cmd->set_bind_group(0, *rg);
        cmd->dispatch(4);
        cmd->end_compute_pass();
        d.submit(*cmd);
        auto bytes = d.read_buffer(*out);
        words.resize(256);
        REQUIRE(bytes.size() == 1024);
        std::memcpy(words.data(), bytes.data(), 1024);
        return test::read_image(d, *image);
    });
    for (uint32_t i = 0; i < 256; ++i) {
        INFO("element " << i);
        REQUIRE(words[i] == 2 * i + 1 + (i % 16));
    }
    CHECK(img.channel(8, 4, 0) == 0.5f);
    CHECK(img.channel(8, 4, 1) == 0.25f);
}

TEST_CASE("storage images of every small format read back what compute and uploads wrote", "[conformance]") {
    // r8, rg8, r16f and rg16f are storage formats here but not in WebGPU core, whose backend
    // stores them in rgba8 / rgba16f: readbacks must still return the RHI format's texels
    // (the BRDF LUT is rg16f).
    auto d = test::make_device(test::backend_under_test());
    constexpr uint32_t kSize = 16;
    const rhi::Format formats[] = {rhi::Format::R8, rhi::Format::RG8, rhi::Format::R16F, rhi::Format::RG16F};
    std::vector<std::unique_ptr<rhi::Texture>> images;
    std::vector<rhi::BindingLayoutEntry> entries;
    std::vector<rhi::BindGroupEntry> bound;
    for (uint32_t i = 0; i < 4; ++i) {
        images.push_back(d->create_texture({.format = formats[i],
                                            .width = kSize,
                                            .height = kSize,
                                            .usage = rhi::kTextureStorage | rhi::kTextureSampled,
                                            .name = std::string("storage ") + rhi::to_string(formats[i])}));
        entries.push_back(
            {.binding = i, .type = rhi::BindingType::StorageTexture, .stages = rhi::kStageCompute, .storage_format = formats[i]});
        bound.push_back({.binding = i, .texture = images.back().get()});
    }
    auto shader = test::load_shader(*d, "storage_formats.comp");
    auto layout = d->create_bind_group_layout({.entries = entries, .name = "storage formats"});
    auto pipeline = d->create_compute_pipeline({.compute = shader.get(), .layout = {.groups = {layout.get()}}, .name = "storage formats"});
    auto group = d->create_bind_group({.layout = layout.get(), .entries = bound, .name = "storage formats"});
    auto cmd = d->begin_commands();
    cmd->begin_compute_pass({.storage = {images[0].get(), images[1].get(), images[2].get(), images[3].get()}, .name = "write"});
    cmd->set_pipeline(*pipeline);
    cmd->set_bind_group(0, *group);
    cmd->dispatch(kSize / 8, kSize / 8);
    cmd->end_compute_pass();
    d->submit(*cmd);
    d->wait_idle();
    auto half = [](const std::vector<std::byte>& b, size_t i) {
        uint16_t h;
        std::memcpy(&h, b.data() + 2 * i, 2);
        return rhi::half_to_float(h);
    };
    for (uint32_t i = 0; i < 4; ++i) {
        const auto bytes = d->read_texture(*images[i]);
        const uint32_t channels = (i % 2) + 1, texel = rhi::texel_size(formats[i]);
        INFO(rhi::to_string(formats[i]));
        REQUIRE(bytes.size() == size_t(kSize) * kSize * texel);
        for (uint32_t y = 0; y < kSize; y += 5)
            for (uint32_t x = 0; x < kSize; x += 3) {
                INFO("texel " << x << "," << y);
                const size_t t = size_t(y) * kSize + x;
                if (i < 2) {
                    CHECK(uint32_t(bytes[t * channels]) == x * 8);
                    if (channels == 2) CHECK(uint32_t(bytes[t * channels + 1]) == y * 8);
                } else {
                    CHECK(half(bytes, t * channels) == float(x) / 16.0f);
                    if (channels == 2) CHECK(half(bytes, t * channels + 1) == float(y) / 16.0f + 2.0f);
                }
            }
        // An upload comes back byte for byte.
        std::vector<std::byte> pattern(bytes.size());
        for (size_t b = 0; b < pattern.size(); ++b) pattern[b] = std::byte(uint8_t(b * 7 + 3) & 0x3f);  // finite halves
        d->write_texture(*images[i], 0, 0, pattern);
        CHECK(d->read_texture(*images[i]) == pattern);
    }
    test::require_no_messages(*d, "storage formats");
}

TEST_CASE("a read-write rgba32f storage image updates in place, or is Unsupported by name", "[conformance]") {
    auto d = test::make_device(test::backend_under_test());
    auto image = d->create_texture(
        {.format = rhi::Format::RGBA32F, .width = 4, .height = 4, .usage = rhi::kTextureStorage | rhi::kTextureSampled, .name = "rw"});
    std::vector<float> texels(4 * 4 * 4);
    for (size_t i = 0; i < texels.size(); ++i) texels[i] = float(i);
    d->write_texture(*image, 0, 0, std::as_bytes(std::span(texels)));
    auto shader = test::load_shader(*d, "storage_rw.comp");
    auto layout = d->create_bind_group_layout({.entries = {{.binding = 0,
                                                            .type = rhi::BindingType::StorageTexture,
                                                            .stages = rhi::kStageCompute,
                                                            .storage_format = rhi::Format::RGBA32F}},
                                               .name = "rw"});
    const rhi::ComputePipelineDesc desc{.compute = shader.get(), .layout = {.groups = {layout.get()}}, .name = "rw"};
    if (d->info().backend == rhi::Backend::WebGPU) {
        // WebGPU core: read-write storage only for r32float, r32uint, r32sint (the backend says so).
        REQUIRE_THROWS_MATCHES(
            d->create_compute_pipeline(desc), rhi::Error,
            test::IsRhiError(rhi::ErrorCode::Unsupported,
                             "WebGPU: create_compute_pipeline 'rw': set 0 binding 0 is a read-write storage image of RGBA32F",
                             "read-write storage texture RGBA32F"));
        return;
    }
    auto pipeline = d->create_compute_pipeline(desc);
    auto group = d->create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .texture = image.get()}}, .name = "rw"});
    auto cmd = d->begin_commands();
    cmd->begin_compute_pass({.storage = {image.get()}, .name = "rw"});
    cmd->set_pipeline(*pipeline);
    cmd->set_bind_group(0, *group);
    cmd->dispatch(1, 1);
    cmd->end_compute_pass();
    d->submit(*cmd);
    const auto bytes = d->read_texture(*image);
    REQUIRE(bytes.size() == texels.size() * 4);
    std::vector<float> out(texels.size());
    std::memcpy(out.data(), bytes.data(), bytes.size());
    for (size_t i = 0; i < out.size(); ++i) CHECK(out[i] == 2.0f * float(i) + 1.0f);
    test::require_no_messages(*d, "read-write storage");
}

// Vulkan stages a write through one staging buffer reused chunk by chunk (16 MB): a write of
// several chunks at an unaligned offset must land byte for byte, the bytes around it untouched.
TEST_CASE("a buffer write larger than the staging chunk reads back byte for byte", "[conformance]") {
    auto d = test::make_device(test::backend_under_test());
    constexpr size_t kWords = (size_t(17) << 20) / 4;  // 17 MB: one full chunk and part of a second
    std::vector<uint32_t> words(kWords);
    for (size_t i = 0; i < kWords; ++i) words[i] = uint32_t(i * 2654435761u);
    auto buf = d->create_buffer({.size = (kWords + 2) * 4, .usage = rhi::kBufferStorage, .name = "large write"});
    const std::vector<uint32_t> marks = {0xabcdef01u, 0x12345678u};
    d->write_buffer(*buf, 0, std::as_bytes(std::span(marks).subspan(0, 1)));
    d->write_buffer(*buf, (kWords + 1) * 4, std::as_bytes(std::span(marks).subspan(1, 1)));
    d->write_buffer(*buf, 4, test::as_bytes(words));
    if (test::runs_no_work(*d)) return test::skip(test::kNoWorkReason);
    const auto bytes = d->read_buffer(*buf);
    REQUIRE(bytes.size() == (kWords + 2) * 4);
    std::vector<uint32_t> back(kWords + 2);
    std::memcpy(back.data(), bytes.data(), bytes.size());
    CHECK(back[0] == marks[0]);
    CHECK(back[kWords + 1] == marks[1]);
    size_t wrong = 0, first = 0;
    for (size_t i = 0; i < kWords; ++i)
        if (back[i + 1] != words[i] && wrong++ == 0) first = i;
    INFO("first wrong word " << first);
    CHECK(wrong == 0);
    test::require_no_messages(*d, "large buffer write");
}
