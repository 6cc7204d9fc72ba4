// Conformance: clears, triangles, indexed + instanced draws, depth, blending. Each case runs on
// the backend under test, checks what the image must contain, and compares it bit for bit with
// the parity backend (harness.h).
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <functional>
#include <cstring>

#include "../support/harness.h"
#include "../support/raster_truth.h"
#include "conformance_common.h"

using namespace hm;
using hm::test::Image;

namespace {

using test::ColorVertex;
using test::Push;

std::unique_ptr<rhi::Buffer> make_vertex_buffer(rhi::Device& d, const std::vector<ColorVertex>& v) {
    auto buf = d.create_buffer({.size = v.size() * sizeof(ColorVertex), .usage = rhi::kBufferVertex, .name = "vertices"});
    d.write_buffer(*buf, 0, test::as_bytes(v));
    return buf;
}

rhi::GraphicsPipelineDesc color_pipeline_desc(const rhi::Shader& vs, const rhi::Shader* fs, rhi::Format color) {
    rhi::GraphicsPipelineDesc p;
    p.vertex = &vs;
    p.fragment = fs;
    p.vertex_buffers = {{.stride = sizeof(ColorVertex)}};
    p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2, .offset = 0},
                    {.location = 1, .format = rhi::VertexFormat::Float3, .offset = 8}};
    p.layout.push_constant_size = sizeof(Push);
    if (color != rhi::Format::Undefined) p.color_formats = {color};
    p.name = "color";
    return p;
}

const std::vector<ColorVertex> kTriangle = {
    {-0.8f, -0.7f, 1, 0, 0},  // top left (clip y = -1 is the top row on every backend)
    {0.7f, -0.5f, 0, 1, 0},
    {-0.2f, 0.8f, 0, 0, 1},
};

Image render_clear(rhi::Device& d, rhi::Format format, std::array<float, 4> value) {
    auto target = d.create_texture({.format = format, .width = 16, .height = 8, .usage = rhi::kTextureRenderTarget, .name = "target"});
    auto cmd = d.begin_commands();
    cmd->begin_render_pass({.colors = {{.texture = target.get(), .clear = value}}, .name = "clear"});
    cmd->end_render_pass();
    d.submit(*cmd);
    return test::read_image(d, *target);
}

}  // namespace

TEST_CASE("clear RGBA8, RGBA16F, RGBA32F", "[conformance]") {
    const std::array<float, 4> value{0.25f, 0.5f, 1.0f, 0.75f};
    for (auto format : {rhi::Format::RGBA8, rhi::Format::RGBA16F, rhi::Format::RGBA32F}) {
        INFO(rhi::to_string(format));
        Image img = test::render_parity(std::string("clear-") + rhi::to_string(format),
                                        [&](rhi::Device& d) { return render_clear(d, format, value); });
        const float eps = format == rhi::Format::RGBA8 ? 0.51f / 255.0f : 0.0f;  // one rounding step
        for (uint32_t c = 0; c < 4; ++c) {
            CHECK(std::abs(img.channel(0, 0, c) - value[c]) <= eps);
            CHECK(std::abs(img.channel(15, 7, c) - value[c]) <= eps);
        }
    }
}

TEST_CASE("clear D32F and read back", "[conformance]") {
    Image img = test::render_parity("clear-depth", [](rhi::Device& d) {
        auto depth =
            d.create_texture({.format = rhi::Format::D32F, .width = 8, .height = 8, .usage = rhi::kTextureRenderTarget, .name = "depth"});
        auto cmd = d.begin_commands();
        cmd->begin_render_pass({.depth = rhi::DepthAttachment{.texture = depth.get(), .clear = 0.375f}, .name = "clear depth"});
        cmd->end_render_pass();
        d.submit(*cmd);
        return test::read_image(d, *depth);
    });
    CHECK(img.channel(3, 3, 0) == 0.375f);
}

// The per-vertex-colour triangle from an uploaded vertex buffer (stored reference 'triangle'),
// on a `size` x `size` target, through a pipeline `raster` may change (cull mode, front face).
Image draw_uploaded_triangle(rhi::Device& d, uint32_t size = 64, const std::function<void(rhi::GraphicsPipelineDesc&)>& raster = {}) {
    auto vs = test::load_shader(d, "color.vert");
    auto fs = test::load_shader(d, "color.frag");
    auto desc = color_pipeline_desc(*vs, fs.get(), rhi::Format::RGBA8);
    if (raster) raster(desc);
    auto pipeline = d.create_graphics_pipeline(desc);
    auto vb = make_vertex_buffer(d, kTriangle);
    auto target = d.create_texture(
        {.format = rhi::Format::RGBA8, .width = size, .height = size, .usage = rhi::kTextureRenderTarget, .name = "target"});
    auto cmd = d.begin_commands();
    cmd->begin_render_pass({.colors = {{.texture = target.get(), .clear = {0, 0, 0, 1}}}, .name = "triangle"});
    cmd->set_pipeline(*pipeline);
    Push push;
    cmd->push_constants(&push, sizeof(push));
    cmd->set_vertex_buffer(0, *vb);
    cmd->draw(3);
    cmd->end_render_pass();
    d.submit(*cmd);
    return test::read_image(d, *target);
}

TEST_CASE("triangle with per-vertex colour", "[conformance]") {
    Image img = test::render_parity("triangle", [](rhi::Device& d) { return draw_uploaded_triangle(d); });
    // Near the first (red) vertex at the top left, near the blue vertex at the bottom.
    CHECK(img.channel(8, 12, 0) > 0.7f);
    CHECK(img.channel(26, 50, 2) > 0.6f);
    CHECK(img.channel(60, 60, 0) == 0.0f);  // outside: clear colour
    CHECK(img.channel(60, 60, 3) == 1.0f);
}

// A buffer with kBufferStorage | kBufferVertex written by a compute pass is the vertex input of
// a later render pass (the RHI orders all memory between passes: docs/porting.md), as the
// renderer's skinning pass uses the scene's vertex buffer. The image is the uploaded triangle's.
TEST_CASE("a compute pass writes a vertex buffer that a later render pass draws", "[conformance]") {
    // Its own image name (one name per stored comparison, issue 36); the claim is checked
    // directly: the image equals the uploaded triangle's on the same device, bit for bit.
    const Image written = test::render_parity(
        "triangle-compute-written",
        [](rhi::Device& d) {
            auto vs = test::load_shader(d, "color.vert");
            auto fs = test::load_shader(d, "color.frag");
            auto cs = test::load_shader(d, "vertex_write.comp");
            auto pipeline = d.create_graphics_pipeline(color_pipeline_desc(*vs, fs.get(), rhi::Format::RGBA8));
            auto layout = d.create_bind_group_layout(
                {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute}},
                 .name = "vertex write"});
            auto writer = d.create_compute_pipeline({.compute = cs.get(), .layout = {.groups = {layout.get()}}, .name = "vertex write"});
            auto vb = d.create_buffer({.size = kTriangle.size() * sizeof(ColorVertex),
                                       .usage = rhi::kBufferVertex | rhi::kBufferStorage,
                                       .name = "written vertices"});
            auto group =
                d.create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = vb.get()}}, .name = "vertex write"});
            auto target = d.create_texture(
                {.format = rhi::Format::RGBA8, .width = 64, .height = 64, .usage = rhi::kTextureRenderTarget, .name = "target"});
            auto cmd = d.begin_commands();
            cmd->begin_compute_pass({.name = "write vertices"});
            cmd->set_pipeline(*writer);
            cmd->set_bind_group(0, *group);
            cmd->dispatch(1);
            cmd->end_compute_pass();
            cmd->begin_render_pass({.colors = {{.texture = target.get(), .clear = {0, 0, 0, 1}}}, .name = "triangle"});
            cmd->set_pipeline(*pipeline);
            Push push;
            cmd->push_constants(&push, sizeof(push));
            cmd->set_vertex_buffer(0, *vb);
            cmd->draw(3);
            cmd->end_render_pass();
            d.submit(*cmd);
            return test::read_image(d, *target);
        },
        0.0f, {}, test::StoredReference::None);
    auto d = test::make_device(test::backend_under_test());
    const Image uploaded = draw_uploaded_triangle(*d);
    REQUIRE(written.width == uploaded.width);
    REQUIRE(written.height == uploaded.height);
    CHECK(written.bytes == uploaded.bytes);
    CHECK(written.channel(8, 12, 0) > 0.7f);  // drawn at all: the red vertex's corner
}

TEST_CASE("cull mode and front face agree across backends", "[conformance]") {
    // The triangle above is clockwise on screen (y down). Culling back faces with
    // FrontFace::Clockwise keeps it; with CounterClockwise it disappears.
    for (auto front : {rhi::FrontFace::Clockwise, rhi::FrontFace::CounterClockwise}) {
        const bool expect_visible = front == rhi::FrontFace::Clockwise;
        Image img = test::render_parity(expect_visible ? "cull-cw" : "cull-ccw", [&](rhi::Device& d) {
            return draw_uploaded_triangle(d, 32, [&](rhi::GraphicsPipelineDesc& desc) {
                desc.cull = rhi::CullMode::Back;
                desc.front_face = front;
            });
        });
        const float sum = img.channel(10, 12, 0) + img.channel(10, 12, 1) + img.channel(10, 12, 2);
        CHECK((sum > 0.0f) == expect_visible);
    }
}

// Every rhi::Topology against the rasterization rules (support/raster_truth.h), expected pixels
// computed here. A LINE_STRIP of 3 vertices draws 2 segments (a list would draw 1), a
// TRIANGLE_STRIP of 4 a quad (a list: one triangle).
TEST_CASE("primitive topologies: points, lines, line strips, triangles and triangle strips", "[conformance]") {
    constexpr uint32_t kSize = 32;
    using test::raster::Px;
    struct Draw {
        rhi::Topology topology;
        std::array<float, 3> color;
        std::vector<Px> v;
    };
    const std::vector<Draw> draws = {
        {rhi::Topology::PointList, {1, 0, 0}, {{1.3, 1.6}, {5.7, 2.2}, {9.25, 1.75}}},
        {rhi::Topology::LineList, {0, 1, 0}, {{2.25, 5.5}, {12.25, 5.5}, {20.5, 3.25}, {20.5, 14.25}, {3.25, 16.5625}, {27.25, 22.5625}}},
        {rhi::Topology::LineStrip, {0, 0, 1}, {{2.25, 27.5625}, {10.25, 27.5625}, {18.25, 29.5625}}},
        {rhi::Topology::TriangleList, {1, 1, 0}, {{24, 2}, {31, 2}, {31, 6}}},
        {rhi::Topology::TriangleStrip, {1, 1, 1}, {{22, 24}, {30, 24}, {22, 31}, {30, 31}}},
    };
    // The expected image: colour per pixel (black: not covered).
    std::vector<std::array<float, 3>> expected(kSize * kSize, {0, 0, 0});
    std::array<float, 3> color{};
    const test::raster::Cover cover = [&](int x, int y) {
        REQUIRE((x >= 0 && y >= 0 && x < int(kSize) && y < int(kSize)));
        expected[size_t(y) * kSize + size_t(x)] = color;
    };
    auto line = [&](Px a, Px b, const std::array<float, 3>&) { test::raster::line(a, b, cover); };
    auto triangle = [&](Px a, Px b, Px c, const std::array<float, 3>&) { test::raster::triangle(a, b, c, kSize, kSize, cover); };
    for (const Draw& d : draws) {
        color = d.color;
        switch (d.topology) {
            case rhi::Topology::PointList:
                for (Px p : d.v) test::raster::point(p, cover);
                break;
            case rhi::Topology::LineList:
                for (size_t i = 0; i + 1 < d.v.size(); i += 2) line(d.v[i], d.v[i + 1], d.color);
                break;
            case rhi::Topology::LineStrip:
                for (size_t i = 0; i + 1 < d.v.size(); ++i) line(d.v[i], d.v[i + 1], d.color);
                break;
            case rhi::Topology::TriangleList:
                for (size_t i = 0; i + 2 < d.v.size(); i += 3) triangle(d.v[i], d.v[i + 1], d.v[i + 2], d.color);
                break;
            case rhi::Topology::TriangleStrip:
                for (size_t i = 0; i + 2 < d.v.size(); ++i) triangle(d.v[i], d.v[i + 1], d.v[i + 2], d.color);
                break;
        }
    }
    // The pixels are the truth here: no stored picture (StoredReference::None).
    Image img = test::render_parity(
        "primitive-topologies",
        [&](rhi::Device& dev) {
            auto vs = test::load_shader(dev, "point.vert");
            auto fs = test::load_shader(dev, "color.frag");
            std::vector<ColorVertex> vertices;
            for (const Draw& d : draws)
                for (Px p : d.v)
                    vertices.push_back(
                        {float(p.x / (kSize / 2.0) - 1.0), float(p.y / (kSize / 2.0) - 1.0), d.color[0], d.color[1], d.color[2]});
            auto vb = make_vertex_buffer(dev, vertices);
            std::vector<std::unique_ptr<rhi::Pipeline>> pipelines;
            for (const Draw& d : draws) {
                auto desc = color_pipeline_desc(*vs, fs.get(), rhi::Format::RGBA8);
                desc.topology = d.topology;
                desc.name = std::string("color ") + rhi::to_string(d.topology);
                pipelines.push_back(dev.create_graphics_pipeline(desc));
            }
            auto target = dev.create_texture(
                {.format = rhi::Format::RGBA8, .width = kSize, .height = kSize, .usage = rhi::kTextureRenderTarget, .name = "target"});
            auto cmd = dev.begin_commands();
            cmd->begin_render_pass({.colors = {{.texture = target.get(), .clear = {0, 0, 0, 1}}}, .name = "topologies"});
            uint32_t first = 0;
            for (size_t i = 0; i < draws.size(); ++i) {
                cmd->set_pipeline(*pipelines[i]);
                Push push;
                cmd->push_constants(&push, sizeof(push));
                cmd->set_vertex_buffer(0, *vb);
                cmd->draw(uint32_t(draws[i].v.size()), 1, first);
                first += uint32_t(draws[i].v.size());
            }
            cmd->end_render_pass();
            dev.submit(*cmd);
            return test::read_image(dev, *target);
        },
        0.0f, {}, test::StoredReference::None);
    uint32_t wrong = 0;
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x)
            for (uint32_t c = 0; c < 3; ++c)
                if (img.channel(x, y, c) != expected[size_t(y) * kSize + x][c]) {
                    if (wrong < 16) UNSCOPED_INFO("pixel " << x << "," << y << " channel " << c << ": " << img.channel(x, y, c));
                    ++wrong;
                }
    CHECK(wrong == 0);
}

TEST_CASE("indexed instanced draw with a non-zero first instance", "[conformance]") {
    Image img = test::render_parity("instanced", [](rhi::Device& d) {
        auto vs = test::load_shader(d, "instanced.vert");
        auto fs = test::load_shader(d, "color.frag");
        auto layout = d.create_bind_group_layout(
            {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageVertex}}, .name = "instances"});
        rhi::GraphicsPipelineDesc p;
        p.vertex = vs.get();
        p.fragment = fs.get();
        p.vertex_buffers = {{.stride = 8}};
        p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2}};
        p.layout = {.groups = {layout.get()}, .push_constant_size = sizeof(Push)};
        p.color_formats = {rhi::Format::RGBA8};
        p.name = "instanced";
        auto pipeline = d.create_graphics_pipeline(p);
        const std::vector<float> quad = {-0.2f, -0.2f, 0.2f, -0.2f, 0.2f, 0.2f, -0.2f, 0.2f};
        const std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 3};
        // Instance 0 is poison (white, centred): it must not be drawn with first_instance = 1.
        const std::vector<float> instances = {
            0.0f,  0.0f,  0, 0, 1, 1, 1, 1,  // 0: not drawn
            -0.6f, -0.6f, 0, 0, 1, 0, 0, 1,  // 1: red, top left
            0.6f,  -0.6f, 0, 0, 0, 1, 0, 1,  // 2: green, top right
            -0.6f, 0.6f,  0, 0, 0, 0, 1, 1,  // 3: blue, bottom left
        };
        auto vb = d.create_buffer({.size = quad.size() * 4, .usage = rhi::kBufferVertex, .name = "quad"});
        auto ib = d.create_buffer({.size = indices.size() * 2, .usage = rhi::kBufferIndex, .name = "quad indices"});
        auto sb = d.create_buffer({.size = instances.size() * 4, .usage = rhi::kBufferStorage, .name = "instances"});
        d.write_buffer(*vb, 0, test::as_bytes(quad));
        d.write_buffer(*ib, 0, test::as_bytes(indices));
        d.write_buffer(*sb, 0, test::as_bytes(instances));
        auto group = d.create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = sb.get()}}, .name = "instances"});
        auto target = d.create_texture(
            {.format = rhi::Format::RGBA8, .width = 64, .height = 64, .usage = rhi::kTextureRenderTarget, .name = "target"});
        auto cmd = d.begin_commands();
        cmd->begin_render_pass({.colors = {{.texture = target.get(), .clear = {0, 0, 0, 1}}}, .name = "instanced"});
        cmd->set_pipeline(*pipeline);
        Push push;
        cmd->push_constants(&push, sizeof(push));
        cmd->set_bind_group(0, *group);
        cmd->set_vertex_buffer(0, *vb);
        cmd->set_index_buffer(*ib, rhi::IndexType::U16);
        cmd->draw_indexed(6, 3, 0, 0, 1);
        cmd->end_render_pass();
        d.submit(*cmd);
        return test::read_image(d, *target);
    });
    CHECK(img.channel(12, 12, 0) == 1.0f);  // red instance
    CHECK(img.channel(51, 12, 1) == 1.0f);  // green instance
    CHECK(img.channel(12, 51, 2) == 1.0f);  // blue instance
    CHECK(img.channel(32, 32, 0) == 0.0f);  // poison instance 0 not drawn
    CHECK(img.channel(51, 51, 2) == 0.0f);  // no fourth instance
}

TEST_CASE("reverse-Z depth with GREATER, then EQUAL", "[conformance]") {
    Image img = test::render_parity("depth-greater-equal", [](rhi::Device& d) {
        auto vs = test::load_shader(d, "color.vert");
        auto fs = test::load_shader(d, "color.frag");
        auto desc = color_pipeline_desc(*vs, fs.get(), rhi::Format::RGBA8);
        desc.depth_format = rhi::Format::D32F;
        desc.depth = {.test = true, .write = true, .compare = rhi::CompareOp::Greater};
        auto greater = d.create_graphics_pipeline(desc);
        desc.depth = {.test = true, .write = false, .compare = rhi::CompareOp::Equal};
        auto equal = d.create_graphics_pipeline(desc);
        const std::vector<ColorVertex> quad = {{-0.5f, -0.5f, 1, 1, 1}, {0.5f, -0.5f, 1, 1, 1}, {0.5f, 0.5f, 1, 1, 1},
                                               {-0.5f, -0.5f, 1, 1, 1}, {0.5f, 0.5f, 1, 1, 1},  {-0.5f, 0.5f, 1, 1, 1}};
        auto vb = make_vertex_buffer(d, quad);
        auto color = d.create_texture(
            {.format = rhi::Format::RGBA8, .width = 64, .height = 64, .usage = rhi::kTextureRenderTarget, .name = "color"});
        auto depth =
            d.create_texture({.format = rhi::Format::D32F, .width = 64, .height = 64, .usage = rhi::kTextureRenderTarget, .name = "depth"});
        auto cmd = d.begin_commands();
        cmd->begin_render_pass({.colors = {{.texture = color.get(), .clear = {0, 0, 0, 1}}},
                                .depth = rhi::DepthAttachment{.texture = depth.get(), .clear = 0.0f},
                                .name = "depth"});
        cmd->set_vertex_buffer(0, *vb);
        cmd->set_pipeline(*greater);
        // Near quad (z 0.8, reverse-Z: larger is nearer) offset left, red; far quad (z 0.2)
        // offset right, green, drawn second: it loses where they overlap.
        Push near{{-0.2f, 0, 0.8f, 0}, {1, 0, 0, 1}};
        Push far{{0.2f, 0, 0.2f, 0}, {0, 1, 0, 1}};
        cmd->push_constants(&near, sizeof(near));
        cmd->draw(6);
        cmd->push_constants(&far, sizeof(far));
        cmd->draw(6);
        // EQUAL pass: the far quad again in blue: only its visible part passes.
        cmd->set_pipeline(*equal);
        Push far_blue{{0.2f, 0, 0.2f, 0}, {0, 0, 1, 1}};
        cmd->push_constants(&far_blue, sizeof(far_blue));
        cmd->draw(6);
        cmd->end_render_pass();
        d.submit(*cmd);
        Image c = test::read_image(d, *color);
        Image z = test::read_image(d, *depth);
        CHECK(z.channel(32, 32, 0) == 0.8f);
        CHECK(z.channel(44, 32, 0) == 0.2f);
        CHECK(z.channel(2, 2, 0) == 0.0f);
        return c;
    });
    CHECK(img.channel(32, 32, 0) == 1.0f);  // overlap: near red wins
    CHECK(img.channel(32, 32, 2) == 0.0f);  // ...and EQUAL blue did not pass there
    CHECK(img.channel(44, 32, 2) == 1.0f);  // far-only region: EQUAL repainted blue
    CHECK(img.channel(44, 32, 1) == 0.0f);
}

// Issue 34: the GL replay compares only the members a push_constants call wrote; the rest of the
// block must stay as the last draw saw it, and a write of unchanged values must still hold.
TEST_CASE("push constants written in part keep the rest of the block from draw to draw", "[conformance]") {
    auto d = test::make_device(test::backend_under_test());
    auto vs = test::load_shader(*d, "color.vert");
    auto fs = test::load_shader(*d, "color.frag");
    auto pipeline = d->create_graphics_pipeline(color_pipeline_desc(*vs, fs.get(), rhi::Format::RGBA8));
    // A white quad 16 pixels wide, moved to a quadrant's centre by offset_depth.xy.
    const std::vector<ColorVertex> quad = {{-0.25f, -0.25f, 1, 1, 1}, {0.25f, -0.25f, 1, 1, 1}, {0.25f, 0.25f, 1, 1, 1},
                                           {-0.25f, -0.25f, 1, 1, 1}, {0.25f, 0.25f, 1, 1, 1},  {-0.25f, 0.25f, 1, 1, 1}};
    auto vb = make_vertex_buffer(*d, quad);
    auto target =
        d->create_texture({.format = rhi::Format::RGBA8, .width = 64, .height = 64, .usage = rhi::kTextureRenderTarget, .name = "target"});
    const std::array<float, 4> top_left = {-0.5f, -0.5f, 0.5f, 0}, top_right = {0.5f, -0.5f, 0.5f, 0}, bottom_left = {-0.5f, 0.5f, 0.5f, 0},
                               bottom_right = {0.5f, 0.5f, 0.5f, 0};
    const std::array<float, 4> red = {1, 0, 0, 1}, green = {0, 1, 0, 1};
    auto cmd = d->begin_commands();
    cmd->begin_render_pass({.colors = {{.texture = target.get(), .clear = {0, 0, 0, 1}}}, .name = "partial push"});
    cmd->set_pipeline(*pipeline);
    cmd->set_vertex_buffer(0, *vb);
    Push push;
    std::memcpy(push.offset_depth, top_left.data(), 16);
    std::memcpy(push.tint, red.data(), 16);
    cmd->push_constants(&push, sizeof(push));
    cmd->draw(6);                                  // top left, red
    cmd->push_constants(top_right.data(), 16, 0);  // the offset alone
    cmd->draw(6);                                  // top right, still red
    cmd->push_constants(green.data(), 16, 16);     // the tint alone, no draw
    cmd->push_constants(bottom_left.data(), 16, 0);
    cmd->draw(6);  // bottom left, green
    cmd->push_constants(bottom_right.data(), 16, 0);
    cmd->push_constants(green.data(), 16, 16);  // the tint it already has
    cmd->draw(6);                               // bottom right, green
    cmd->end_render_pass();
    d->submit(*cmd);
    const Image img = test::read_image(*d, *target);
    const auto rgb = [&](uint32_t x, uint32_t y) {
        return std::array<float, 3>{img.channel(x, y, 0), img.channel(x, y, 1), img.channel(x, y, 2)};
    };
    CHECK(rgb(16, 16) == std::array<float, 3>{1, 0, 0});
    CHECK(rgb(48, 16) == std::array<float, 3>{1, 0, 0});
    CHECK(rgb(16, 48) == std::array<float, 3>{0, 1, 0});
    CHECK(rgb(48, 48) == std::array<float, 3>{0, 1, 0});
    CHECK(rgb(32, 32) == std::array<float, 3>{0, 0, 0});
    test::require_no_messages(*d, test::backend_under_test().name);
}

TEST_CASE("depth-only pipeline without a fragment shader", "[conformance]") {
    Image img = test::render_parity("depth-only", [](rhi::Device& d) {
        auto vs = test::load_shader(d, "depth_only.vert");
        auto desc = color_pipeline_desc(*vs, nullptr, rhi::Format::Undefined);
        desc.attributes.resize(1);
        desc.depth_format = rhi::Format::D32F;
        desc.depth = {.test = true, .write = true, .compare = rhi::CompareOp::GreaterOrEqual};
        auto pipeline = d.create_graphics_pipeline(desc);
        auto vb = make_vertex_buffer(d, kTriangle);
        auto depth = d.create_texture({.format = rhi::Format::D32F,
                                       .width = 32,
                                       .height = 32,
                                       .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                       .name = "depth"});
        auto cmd = d.begin_commands();
        cmd->begin_render_pass({.depth = rhi::DepthAttachment{.texture = depth.get(), .clear = 0.0f}, .name = "depth only"});
        cmd->set_pipeline(*pipeline);
        Push push{{0, 0, 0.625f, 0}, {}};
        cmd->push_constants(&push, sizeof(push));
        cmd->set_vertex_buffer(0, *vb);
        cmd->draw(3);
        cmd->end_render_pass();
        d.submit(*cmd);
        return test::read_image(d, *depth);
    });
    CHECK(img.channel(5, 6, 0) == 0.625f);
    CHECK(img.channel(30, 30, 0) == 0.0f);
}

TEST_CASE("alpha blending", "[conformance]") {
    Image img = test::render_parity("blend", [](rhi::Device& d) {
        auto vs = test::load_shader(d, "color.vert");
        auto fs = test::load_shader(d, "color.frag");
        auto desc = color_pipeline_desc(*vs, fs.get(), rhi::Format::RGBA16F);
        desc.blend = {{.enable = true,
                       .src_color = rhi::BlendFactor::SrcAlpha,
                       .dst_color = rhi::BlendFactor::OneMinusSrcAlpha,
                       .src_alpha = rhi::BlendFactor::One,
                       .dst_alpha = rhi::BlendFactor::OneMinusSrcAlpha}};
        auto pipeline = d.create_graphics_pipeline(desc);
        const std::vector<ColorVertex> full = {{-1, -1, 1, 1, 1}, {3, -1, 1, 1, 1}, {-1, 3, 1, 1, 1}};
        auto vb = make_vertex_buffer(d, full);
        auto target = d.create_texture(
            {.format = rhi::Format::RGBA16F, .width = 16, .height = 16, .usage = rhi::kTextureRenderTarget, .name = "target"});
        auto cmd = d.begin_commands();
        cmd->begin_render_pass({.colors = {{.texture = target.get(), .clear = {0, 0, 1, 1}}}, .name = "blend"});
        cmd->set_pipeline(*pipeline);
        Push push{{0, 0, 0.5f, 0}, {1, 0, 0, 0.25f}};
        cmd->push_constants(&push, sizeof(push));
        cmd->set_vertex_buffer(0, *vb);
        cmd->draw(3);
        cmd->end_render_pass();
        d.submit(*cmd);
        return test::read_image(d, *target);
    });
    CHECK(img.channel(8, 8, 0) == 0.25f);
    CHECK(img.channel(8, 8, 2) == 0.75f);
}

TEST_CASE("timer queries return plausible values", "[conformance]") {
    auto d = test::make_device(test::backend_under_test());
    auto vs = test::load_shader(*d, "color.vert");
    auto fs = test::load_shader(*d, "color.frag");
    auto pipeline = d->create_graphics_pipeline(color_pipeline_desc(*vs, fs.get(), rhi::Format::RGBA8));
    auto vb = make_vertex_buffer(*d, kTriangle);
    auto target = d->create_texture(
        {.format = rhi::Format::RGBA8, .width = 256, .height = 256, .usage = rhi::kTextureRenderTarget, .name = "target"});
    auto cmd = d->begin_commands();
    cmd->begin_timer("first");
    cmd->push_label("timed pass");
    cmd->begin_render_pass({.colors = {{.texture = target.get()}}, .name = "timed"});
    cmd->set_pipeline(*pipeline);
    Push push;
    cmd->push_constants(&push, sizeof(push));
    cmd->set_vertex_buffer(0, *vb);
    for (int i = 0; i < 50; ++i) cmd->draw(3);
    cmd->end_render_pass();
    cmd->pop_label();
    cmd->end_timer();
    cmd->begin_timer("second");
    cmd->begin_render_pass({.colors = {{.texture = target.get(), .load = rhi::LoadOp::Load}}, .name = "timed 2"});
    cmd->end_render_pass();
    cmd->end_timer();
    d->submit(*cmd);
    d->wait_idle();
    const auto timers = d->timer_results();
    REQUIRE(timers.size() == 2);
    CHECK(timers[0].name == "first");
    CHECK(timers[1].name == "second");
    for (const auto& t : timers) {
        INFO(t.name << " " << t.ms << " ms via " << rhi::to_string(t.source));
        CHECK(t.ms > 0.0);
        CHECK(t.ms < 10000.0);
    }
    if (d->info().backend == rhi::Backend::GL && d->info().software) CHECK(timers[0].source == rhi::TimerSource::WallClockFinish);
    test::require_no_messages(*d, "timers");
}

TEST_CASE("push constants of every member type reach the shader bit for bit", "[conformance]") {
    // push_layout.comp writes each member of a 128-byte std430 block back as raw bits. On GL
    // the block is a uniform struct set member by member, only where a member changed since the
    // program last held it (rhi_gl), so the sequence switches pipelines, changes some members
    // and keeps others, and starts a second list with values the program no longer holds.
    auto d = test::make_device(test::backend_under_test());
    auto cs = test::load_shader(*d, "push_layout.comp");
    auto layout = d->create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute}}, .name = "push layout"});
    const rhi::ComputePipelineDesc desc{
        .compute = cs.get(), .layout = {.groups = {layout.get()}, .push_constant_size = 128}, .name = "push a"};
    auto a = d->create_compute_pipeline(desc);
    auto b = d->create_compute_pipeline({.compute = cs.get(), .layout = desc.layout, .name = "push b"});
    constexpr uint32_t kStride = 32, kDispatches = 4;
    auto out = d->create_buffer({.size = kStride * kDispatches * 4, .usage = rhi::kBufferStorage, .name = "push words"});
    auto group = d->create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = out.get()}}, .name = "push layout"});
    using Block = std::array<uint32_t, 32>;
    auto bits = [](float v) {
        uint32_t u;
        std::memcpy(&u, &v, 4);
        return u;
    };
    // std430 offsets in words: f 0, i 1, u 2, v2 4-5, v3 8-10, w 11-13, m columns 16, 20, 24 (3 each), tag 28-31.
    auto block = [&](float seed, uint32_t first) {
        Block w{};
        for (uint32_t k = 0; k < 32; ++k) w[k] = bits(seed * 100.0f + float(k) + 0.25f);
        w[1] = uint32_t(-7 - int(seed));
        w[2] = 0xdeadbe00u + uint32_t(seed);
        w[9] = bits(-0.0f);
        w[28] = first;
        w[29] = 0x80000000u;
        w[30] = 0xffffffffu;
        w[31] = uint32_t(seed);
        return w;
    };
    const std::array<uint32_t, 24> kWritten = {0, 1, 2, 4, 5, 8, 9, 10, 11, 12, 13, 16, 17, 18, 20, 21, 22, 24, 25, 26, 28, 29, 30, 31};
    const Block x = block(1, 0), y = block(2, kStride);
    Block z = x;  // x with f, one matrix column and the tag changed, the rest as the program holds it
    z[0] = bits(-3.5f);
    z[20] = bits(1e-3f);
    z[28] = 2 * kStride;
    Block x_again = x;
    x_again[28] = 3 * kStride;
    auto run = [&](const std::vector<std::pair<const rhi::Pipeline*, const Block*>>& steps) {
        auto cmd = d->begin_commands();
        cmd->begin_compute_pass({.name = "push layout"});
        for (const auto& [pipeline, values] : steps) {
            cmd->set_pipeline(*pipeline);
            cmd->set_bind_group(0, *group);
            cmd->push_constants(values->data(), 128);
            cmd->dispatch(1);
        }
        cmd->end_compute_pass();
        d->submit(*cmd);
    };
    run({{a.get(), &x}, {b.get(), &y}, {a.get(), &z}});
    run({{a.get(), &x_again}});
    const std::vector<std::byte> bytes = d->read_buffer(*out);
    REQUIRE(bytes.size() == kStride * kDispatches * 4);
    const Block* sent[kDispatches] = {&x, &y, &z, &x_again};
    for (uint32_t n = 0; n < kDispatches; ++n) {
        for (uint32_t k = 0; k < kWritten.size(); ++k) {
            uint32_t got;
            std::memcpy(&got, bytes.data() + (n * kStride + k) * 4, 4);
            INFO("dispatch " << n << ", block word " << kWritten[k]);
            CHECK(got == (*sent[n])[kWritten[k]]);
        }
    }
    test::require_no_messages(*d, "push constants");
}
