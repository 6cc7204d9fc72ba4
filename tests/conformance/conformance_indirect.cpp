// Conformance: indirect draws and dispatches (CommandList::draw_indirect, draw_indexed_indirect,
// draw_indexed_indirect_count, dispatch_indirect). Each image case renders the same scene with
// direct draws and with indirect ones on the device under test and requires the two images to
// be equal byte for byte (the claim is "indirect = direct", so no second device is needed);
// the expected colours at a few pixels come from the scene's own numbers. The misuse case runs
// on every device, the null backend included.
#include <catch2/catch.hpp>

#include <array>
#include <cstring>
#include <functional>

#include "../support/harness.h"
#include "../support/skip.h"
#include "conformance_common.h"

using namespace hm;
using hm::test::Image;

namespace {

using test::Push;

constexpr uint32_t kSize = 32;

// Two quad shapes (vertex_offset 0: a 0.4-wide quad around the instance's offset; 4: a small
// quad at (0.5..0.9), which instance 0 moves next to the centre) and three instances: red top
// left, green top right, blue bottom left.
const std::vector<float> kQuads = {-0.2f, -0.2f, 0.2f, -0.2f, 0.2f, 0.2f, -0.2f, 0.2f,   // shape A
                                   0.5f,  0.5f,  0.9f, 0.5f,  0.9f, 0.9f, 0.5f,  0.9f};  // shape B
const std::vector<uint16_t> kQuadIndices = {0, 1, 2, 0, 2, 3};
const std::vector<float> kInstances = {
    -0.6f, -0.6f, 0, 0, 1, 0, 0, 1,  // 0: red, top left
    0.6f,  -0.6f, 0, 0, 0, 1, 0, 1,  // 1: green, top right
    -0.6f, 0.6f,  0, 0, 0, 0, 1, 1,  // 2: blue, bottom left
};
// Pixels inside each instance's shape-A quad and inside shape B (drawn with instance 0: at
// (0.5..0.9) + (-0.6, -0.6) = (-0.1..0.3) in x and y, just right of and below the centre).
struct Px {
    uint32_t x, y;
};
constexpr Px kRedAt{6, 6}, kGreenAt{25, 6}, kBlueAt{6, 25}, kShapeBAt{17, 17};

// What one image case draws with: an instanced pipeline (instanced.vert: per-instance offset
// and colour from a storage buffer at gl_InstanceIndex), the quads and a target.
struct Scene {
    rhi::Device& d;
    std::unique_ptr<rhi::Shader> vs = test::load_shader(d, "instanced.vert");
    std::unique_ptr<rhi::Shader> fs = test::load_shader(d, "color.frag");
    std::unique_ptr<rhi::BindGroupLayout> layout = d.create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageVertex}}, .name = "instances"});
    std::unique_ptr<rhi::Pipeline> pipeline = d.create_graphics_pipeline(pipeline_desc());
    std::unique_ptr<rhi::Buffer> vb = d.create_buffer({.size = kQuads.size() * 4, .usage = rhi::kBufferVertex, .name = "quads"});
    std::unique_ptr<rhi::Buffer> ib =
        d.create_buffer({.size = kQuadIndices.size() * 2, .usage = rhi::kBufferIndex, .name = "quad indices"});
    std::unique_ptr<rhi::Buffer> sb = d.create_buffer({.size = kInstances.size() * 4, .usage = rhi::kBufferStorage, .name = "instances"});
    std::unique_ptr<rhi::BindGroup> group =
        d.create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = sb.get()}}, .name = "instances"});
    std::unique_ptr<rhi::Texture> target = d.create_texture(
        {.format = rhi::Format::RGBA8, .width = kSize, .height = kSize, .usage = rhi::kTextureRenderTarget, .name = "target"});

    explicit Scene(rhi::Device& device) : d(device) {
        d.write_buffer(*vb, 0, test::as_bytes(kQuads));
        d.write_buffer(*ib, 0, test::as_bytes(kQuadIndices));
        d.write_buffer(*sb, 0, test::as_bytes(kInstances));
    }
    rhi::GraphicsPipelineDesc pipeline_desc() const {
        rhi::GraphicsPipelineDesc p;
        p.vertex = vs.get();
        p.fragment = fs.get();
        p.vertex_buffers = {{.stride = 8}};
        p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2}};
        p.layout = {.groups = {layout.get()}, .push_constant_size = sizeof(Push)};
        p.color_formats = {rhi::Format::RGBA8};
        p.name = "instanced";
        return p;
    }
    // One render pass with everything bound; `draw` records the draws. Optional `before` records
    // work ahead of the pass (a compute pass writing the arguments).
    Image render(const std::function<void(rhi::CommandList&)>& draw, const std::function<void(rhi::CommandList&)>& before = {}) {
        auto cmd = d.begin_commands();
        if (before) before(*cmd);
        cmd->begin_render_pass({.colors = {{.texture = target.get(), .clear = {0, 0, 0, 1}}}, .name = "indirect"});
        cmd->set_pipeline(*pipeline);
        Push push;
        cmd->push_constants(&push, sizeof(push));
        cmd->set_bind_group(0, *group);
        cmd->set_vertex_buffer(0, *vb);
        cmd->set_index_buffer(*ib, rhi::IndexType::U16);
        draw(*cmd);
        cmd->end_render_pass();
        d.submit(*cmd);
        return test::read_image(d, *target);
    }
    std::unique_ptr<rhi::Buffer> args(const std::vector<uint32_t>& words, uint32_t usage = rhi::kBufferIndirect) {
        auto b = d.create_buffer({.size = words.size() * 4, .usage = usage, .name = "indirect args"});
        d.write_buffer(*b, 0, test::as_bytes(words));
        return b;
    }
};

void require_same(const Image& a, const Image& b) {
    REQUIRE(a.width == b.width);
    REQUIRE(a.height == b.height);
    CHECK(a.bytes == b.bytes);
}

// The colour at p is exactly (r, g, b) (the quads are flat-coloured and opaque).
void check_color(const Image& img, Px p, float r, float g, float b) {
    INFO("pixel " << p.x << "," << p.y);
    CHECK(img.channel(p.x, p.y, 0) == r);
    CHECK(img.channel(p.x, p.y, 1) == g);
    CHECK(img.channel(p.x, p.y, 2) == b);
}

}  // namespace

TEST_CASE("indirect draws equal the direct draws with the same arguments", "[conformance]") {
    auto dev = test::make_device(test::backend_under_test());
    Scene s(*dev);
    // Three instances of shape A, then shape B (vertex_offset 4) with instance 0.
    const Image direct = s.render([](rhi::CommandList& c) {
        c.draw_indexed(6, 3, 0, 0, 0);
        c.draw_indexed(6, 1, 0, 4, 0);
    });
    check_color(direct, kRedAt, 1, 0, 0);
    check_color(direct, kGreenAt, 0, 1, 0);
    check_color(direct, kBlueAt, 0, 0, 1);
    check_color(direct, kShapeBAt, 1, 0, 0);
    check_color(direct, {kSize - 2, kSize - 2}, 0, 0, 0);  // nothing at the bottom right

    SECTION("two records in one call, tightly packed") {
        auto a = s.args({6, 3, 0, 0, 0, 6, 1, 0, 4, 0});
        require_same(s.render([&](rhi::CommandList& c) { c.draw_indexed_indirect(*a, 0, 2); }), direct);
    }
    SECTION("one call per record, at an offset, with a padded stride") {
        // 4 words of padding ahead and a 32-byte stride (12 bytes of padding per record).
        auto a = s.args({9, 9, 9, 9, 6, 3, 0, 0, 0, 7, 7, 7, 6, 1, 0, 4, 0, 7, 7, 7});
        require_same(s.render([&](rhi::CommandList& c) { c.draw_indexed_indirect(*a, 16, 2, 32); }), direct);
    }
    SECTION("non-indexed: draw_indirect") {
        // Shape B's first triangle (vertices 4, 5, 6) for the three instances.
        const Image tri = s.render([](rhi::CommandList& c) { c.draw(3, 3, 4, 0); });
        auto a = s.args({3, 3, 4, 0});
        require_same(s.render([&](rhi::CommandList& c) { c.draw_indirect(*a); }), tri);
    }
    test::require_no_messages(*dev, "indirect draws");
}

TEST_CASE("an indirect draw's non-zero first_instance, where the device reads it", "[conformance]") {
    auto dev = test::make_device(test::backend_under_test());
    if (!dev->info().indirect_first_instance) return test::skip("DeviceInfo::indirect_first_instance is false on this device");
    Scene s(*dev);
    const Image two = s.render([](rhi::CommandList& c) { c.draw_indexed(6, 2, 0, 0, 1); });
    check_color(two, kRedAt, 0, 0, 0);  // instance 0 not drawn
    check_color(two, kGreenAt, 0, 1, 0);
    check_color(two, kBlueAt, 0, 0, 1);
    auto a = s.args({6, 2, 0, 0, 1});
    require_same(s.render([&](rhi::CommandList& c) { c.draw_indexed_indirect(*a); }), two);
    test::require_no_messages(*dev, "indirect first instance");
}

TEST_CASE("a compute pass writes the indirect arguments that a later draw consumes", "[conformance]") {
    auto dev = test::make_device(test::backend_under_test());
    Scene s(*dev);
    auto cs = test::load_shader(*dev, "indirect_args.comp");
    auto layout = dev->create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute}}, .name = "args"});
    auto writer = dev->create_compute_pipeline(
        {.compute = cs.get(), .layout = {.groups = {layout.get()}, .push_constant_size = 64}, .name = "write args"});
    // Starts as two empty records: only the compute pass's values can draw anything.
    auto a = s.args(std::vector<uint32_t>(10, 0), rhi::kBufferIndirect | rhi::kBufferStorage);
    auto group = dev->create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = a.get()}}, .name = "args"});
    struct {
        std::array<uint32_t, 12> values{6, 3, 0, 0, 0, 6, 1, 0, 4, 0};
        std::array<uint32_t, 4> words{10, 0, 0, 0};
    } push;
    const Image direct = s.render([](rhi::CommandList& c) {
        c.draw_indexed(6, 3, 0, 0, 0);
        c.draw_indexed(6, 1, 0, 4, 0);
    });
    const Image written = s.render([&](rhi::CommandList& c) { c.draw_indexed_indirect(*a, 0, 2); },
                                   [&](rhi::CommandList& c) {
                                       c.begin_compute_pass({.name = "write args"});
                                       c.set_pipeline(*writer);
                                       c.set_bind_group(0, *group);
                                       c.push_constants(&push, sizeof(push));
                                       c.dispatch(1);
                                       c.end_compute_pass();
                                   });
    require_same(written, direct);
    check_color(written, kGreenAt, 0, 1, 0);  // drawn at all
    test::require_no_messages(*dev, "compute-written arguments");
}

TEST_CASE("dispatch_indirect runs the workgroups its buffer names, also when a compute pass wrote them", "[conformance]") {
    auto dev = test::make_device(test::backend_under_test());
    auto& d = *dev;
    auto ids_cs = test::load_shader(d, "workgroup_ids.comp");
    auto args_cs = test::load_shader(d, "indirect_args.comp");
    auto layout = d.create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute}}, .name = "one buffer"});
    auto ids = d.create_compute_pipeline({.compute = ids_cs.get(), .layout = {.groups = {layout.get()}}, .name = "workgroup ids"});
    auto writer = d.create_compute_pipeline(
        {.compute = args_cs.get(), .layout = {.groups = {layout.get()}, .push_constant_size = 64}, .name = "write args"});
    auto out = d.create_buffer({.size = 16 * 4, .usage = rhi::kBufferStorage, .name = "ids"});
    auto out_group = d.create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = out.get()}}, .name = "ids"});
    auto args = d.create_buffer({.size = 16, .usage = rhi::kBufferIndirect | rhi::kBufferStorage, .name = "dispatch args"});
    auto args_group = d.create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = args.get()}}, .name = "args"});
    // The groups (x, y) ran are the non-zero entries 1 + x + 10 y at y * 4 + x.
    auto expected = [](uint32_t gx, uint32_t gy) {
        std::vector<uint32_t> v(16, 0);
        for (uint32_t y = 0; y < gy; ++y)
            for (uint32_t x = 0; x < gx; ++x) v[y * 4 + x] = 1 + x + 10 * y;
        return v;
    };
    auto run = [&](bool gpu_written) {
        d.write_buffer(*out, 0, std::vector<std::byte>(64));
        auto cmd = d.begin_commands();
        if (gpu_written) {
            struct {
                std::array<uint32_t, 12> values{0, 2, 3, 1};  // at offset 4: (2, 3, 1)
                std::array<uint32_t, 4> words{4, 0, 0, 0};
            } push;
            cmd->begin_compute_pass({.name = "write args"});
            cmd->set_pipeline(*writer);
            cmd->set_bind_group(0, *args_group);
            cmd->push_constants(&push, sizeof(push));
            cmd->dispatch(1);
            cmd->end_compute_pass();
        }
        cmd->begin_compute_pass({.name = "indirect"});
        cmd->set_pipeline(*ids);
        cmd->set_bind_group(0, *out_group);
        cmd->dispatch_indirect(*args, 4);
        cmd->end_compute_pass();
        d.submit(*cmd);
        const auto bytes = d.read_buffer(*out);
        std::vector<uint32_t> got(16);
        std::memcpy(got.data(), bytes.data(), 64);
        return got;
    };
    const std::vector<uint32_t> uploaded = {0, 3, 2, 1};  // at offset 4: (3, 2, 1)
    d.write_buffer(*args, 0, test::as_bytes(uploaded));
    CHECK(run(false) == expected(3, 2));
    CHECK(run(true) == expected(2, 3));
    test::require_no_messages(d, "dispatch_indirect");
}

TEST_CASE("draw_indexed_indirect_count draws min(count, max_draws) records, or says the device cannot", "[conformance]") {
    auto dev = test::make_device(test::backend_under_test());
    Scene s(*dev);
    // Record 0: red instance 0; record 1: shape B; record 2: all three instances.
    auto a = s.args({6, 1, 0, 0, 0, 6, 1, 0, 4, 0, 6, 3, 0, 0, 0});
    auto count = s.args({0, 0});
    if (!dev->info().draw_indirect_count) {
        auto cmd = dev->begin_commands();
        cmd->begin_render_pass({.colors = {{.texture = s.target.get()}}, .name = "count"});
        cmd->set_pipeline(*s.pipeline);
        UNSUPPORTED(cmd->draw_indexed_indirect_count(*a, 0, *count, 4, 3), "indirect draw count");
        return test::skip("DeviceInfo::draw_indirect_count is false: the call is refused as Unsupported (checked)");
    }
    auto with_count = [&](uint32_t n, uint32_t max_draws) {
        const std::vector<uint32_t> words = {99, n};
        dev->write_buffer(*count, 0, test::as_bytes(words));
        return s.render([&](rhi::CommandList& c) { c.draw_indexed_indirect_count(*a, 0, *count, 4, max_draws); });
    };
    const Image two = s.render([](rhi::CommandList& c) {
        c.draw_indexed(6, 1, 0, 0, 0);
        c.draw_indexed(6, 1, 0, 4, 0);
    });
    check_color(two, kShapeBAt, 1, 0, 0);
    check_color(two, kGreenAt, 0, 0, 0);
    const Image none = s.render([](rhi::CommandList&) {});
    require_same(with_count(2, 3), two);
    require_same(with_count(5, 2), two);  // clamped to max_draws: record 2 is never read
    require_same(with_count(0, 3), none);
    test::require_no_messages(*dev, "indirect count");
}

TEST_CASE("misuse: indirect draws and dispatches", "[conformance][contract]") {
    auto dev = test::make_device(test::backend_under_test());
    auto& d = *dev;
    Scene s(d);
    auto a = s.args({6, 1, 0, 0, 0});  // 20 bytes
    auto plain = d.create_buffer({.size = 64, .usage = rhi::kBufferStorage, .name = "plain"});
    auto in_pass = [&] {
        auto cmd = d.begin_commands();
        cmd->begin_render_pass({.colors = {{.texture = s.target.get()}}, .name = "misuse"});
        cmd->set_pipeline(*s.pipeline);
        Push push;
        cmd->push_constants(&push, sizeof(push));
        cmd->set_bind_group(0, *s.group);
        cmd->set_vertex_buffer(0, *s.vb);
        cmd->set_index_buffer(*s.ib, rhi::IndexType::U16);
        return cmd;
    };
    MISUSE(in_pass()->draw_indexed_indirect(*plain), "the buffer lacks kBufferIndirect; add it to BufferDesc::usage");
    MISUSE(in_pass()->draw_indexed_indirect(*a, 2), "offset 2 is not a multiple of kIndirectOffsetAlignment (4)");
    MISUSE(in_pass()->draw_indexed_indirect(*a, 0, 0), "the draw count is 0");
    MISUSE(in_pass()->draw_indexed_indirect(*a, 0, 2), "end at byte 40, past the buffer's 20 bytes");
    MISUSE(in_pass()->draw_indexed_indirect(*a, 4), "end at byte 24, past the buffer's 20 bytes");
    MISUSE(in_pass()->draw_indexed_indirect(*a, 0, 1, 16), "stride 16 must be a multiple of 4 and at least the record's 20 bytes");
    MISUSE(in_pass()->draw_indirect(*a, 8), "end at byte 24, past the buffer's 20 bytes");
    {
        auto cmd = in_pass();
        cmd->set_index_buffer(*s.ib, rhi::IndexType::U16, 2);
        MISUSE(cmd->draw_indexed_indirect(*a), "the index buffer is bound at offset 2");
    }
    {
        auto cmd = d.begin_commands();
        MISUSE(cmd->draw_indexed_indirect(*a), "rhi::draw_indexed_indirect: outside a pass");
        MISUSE(cmd->dispatch_indirect(*a), "rhi::dispatch_indirect: outside a pass");
    }
    MISUSE(in_pass()->dispatch_indirect(*a), "rhi::dispatch_indirect in pass 'misuse': belongs in a compute pass");
    {
        // The pipeline's bindings are checked as for a direct draw.
        auto cmd = d.begin_commands();
        cmd->begin_render_pass({.colors = {{.texture = s.target.get()}}, .name = "misuse"});
        cmd->set_pipeline(*s.pipeline);
        MISUSE(cmd->draw_indexed_indirect(*a), "uses set 0");
    }
    if (d.info().draw_indirect_count) {
        auto count = s.args({1});
        MISUSE(in_pass()->draw_indexed_indirect_count(*a, 0, *count, 4, 1), "end at byte 8, past the buffer's 4 bytes");
        MISUSE(in_pass()->draw_indexed_indirect_count(*a, 0, *plain, 0, 1),
               "rhi::draw_indexed_indirect_count('plain') in pass 'misuse': the buffer lacks kBufferIndirect");
        MISUSE(in_pass()->draw_indexed_indirect_count(*a, 0, *count, 0, 2), "end at byte 40, past the buffer's 20 bytes");
        MISUSE(in_pass()->draw_indexed_indirect_count(*a, 0, *count, 0, 0), "the draw count is 0");
    } else {
        UNSUPPORTED(in_pass()->draw_indexed_indirect_count(*a, 0, *a, 0, 1), "indirect draw count");
    }
    {
        auto cs = test::load_shader(d, "workgroup_ids.comp");
        auto layout = d.create_bind_group_layout(
            {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute}}, .name = "ids"});
        auto ids = d.create_compute_pipeline({.compute = cs.get(), .layout = {.groups = {layout.get()}}, .name = "workgroup ids"});
        auto group = d.create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = plain.get()}}, .name = "ids"});
        auto cmd = d.begin_commands();
        cmd->begin_compute_pass({.name = "misuse"});
        cmd->set_pipeline(*ids);
        cmd->set_bind_group(0, *group);
        MISUSE(cmd->dispatch_indirect(*a, 12), "end at byte 24, past the buffer's 20 bytes");
        MISUSE(cmd->dispatch_indirect(*plain), "the buffer lacks kBufferIndirect");
        MISUSE(cmd->draw_indirect(*a), "rhi::draw_indirect in pass 'misuse': belongs in a render pass");
    }
    test::require_no_messages(d, "indirect misuse");
}
