// Conformance: submissions with frames in flight (device.h, "Submissions"): ids, bounded waits,
// results per submission, the write refusal on Upload buffers a pending submission reads,
// readbacks recorded in a list, and destruction right after submit. The [contract] cases need
// no image and run on the null device too.
#include <catch2/catch.hpp>

#include <array>

#include "../support/harness.h"
#include "../support/skip.h"
#include "conformance_common.h"

using namespace hm;

namespace {

std::vector<std::byte> pattern(size_t n, int seed) {
    std::vector<std::byte> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = std::byte(uint8_t((i * 13 + size_t(seed) * 29) & 0xff));
    return v;
}

// A list that only reads `vertices` as a vertex buffer (no draw: binding is the use).
rhi::SubmissionId submit_reading(rhi::Device& d, const rhi::Texture& target, const rhi::Buffer& vertices) {
    auto cmd = d.begin_commands();
    cmd->begin_render_pass({.colors = {{.texture = &target}}, .name = "reads the buffer"});
    cmd->set_vertex_buffer(0, vertices);
    cmd->end_render_pass();
    return d.submit(*cmd);
}

rhi::SubmissionId submit_empty(rhi::Device& d, const std::string& timer) {
    auto cmd = d.begin_commands();
    cmd->begin_timer(timer);
    cmd->end_timer();
    return d.submit(*cmd);
}

}  // namespace

TEST_CASE("submit returns increasing ids that wait and is_complete answer for", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    const rhi::SubmissionId first = d->last_submission();
    const rhi::SubmissionId a = submit_empty(*d, "a");
    const rhi::SubmissionId b = submit_empty(*d, "b");
    CHECK(a == first + 1);
    CHECK(b == a + 1);
    CHECK(d->last_submission() == b);
    d->wait(b);
    // Completion is in order: b complete says a is.
    CHECK(d->is_complete(a));
    CHECK(d->is_complete(b));
    d->wait(0);  // no submission: returns at once
    MISUSE(d->wait(b + 5), "submission " + std::to_string(b + 5) + " was never made");
    MISUSE(d->is_complete(b + 1), "was never made");
    test::require_no_messages(*d, "submission ids");
}

TEST_CASE("timers of a submission come back for that submission once it is known complete", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    const rhi::SubmissionId a = submit_empty(*d, "first");
    const rhi::SubmissionId b = submit_empty(*d, "second");
    // Not yet observed complete (no wait, no is_complete): no results, whatever the GPU did.
    MISUSE(d->timer_results(a), "submission " + std::to_string(a) + " has not completed yet");
    MISUSE(d->take_readbacks(b), "has not completed yet");
    d->wait(b);
    const auto ta = d->timer_results(a), tb = d->timer_results(b);
    REQUIRE(ta.size() == 1);
    REQUIRE(tb.size() == 1);
    CHECK(ta[0].name == "first");
    CHECK(tb[0].name == "second");
    CHECK(ta[0].ms >= 0.0);
    // The most recent submission's timers, as before frames in flight.
    CHECK(d->timer_results().at(0).name == "second");
    test::require_no_messages(*d, "timers per submission");
}

TEST_CASE("write_buffer refuses an Upload buffer that a pending submission reads, naming both", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    auto target =
        d->create_texture({.format = rhi::Format::RGBA8, .width = 4, .height = 4, .usage = rhi::kTextureRenderTarget, .name = "t"});
    auto upload = d->create_buffer({.size = 256, .usage = rhi::kBufferVertex, .memory = rhi::Memory::Upload, .name = "per-frame copy 0"});
    auto other = d->create_buffer({.size = 256, .usage = rhi::kBufferVertex, .memory = rhi::Memory::Upload, .name = "per-frame copy 1"});
    auto gpu = d->create_buffer({.size = 256, .usage = rhi::kBufferVertex, .name = "gpu only"});
    const auto data = pattern(256, 1);
    d->write_buffer(*upload, 0, data);  // nothing reads it yet

    const rhi::SubmissionId id = submit_reading(*d, *target, *upload);
    MISUSE(d->write_buffer(*upload, 0, data), "write_buffer('per-frame copy 0'): submission " + std::to_string(id));
    // The other copy is free, and GpuOnly buffers are written in queue order.
    d->write_buffer(*other, 0, data);
    const rhi::SubmissionId id2 = submit_reading(*d, *target, *gpu);
    d->write_buffer(*gpu, 0, data);
    d->wait(id);
    d->write_buffer(*upload, 0, data);  // known complete now

    // Through a bind group too (the group's buffers are what the list reads).
    auto layout = d->create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute}}, .name = "one buffer"});
    auto storage = d->create_buffer({.size = 256, .usage = rhi::kBufferStorage, .memory = rhi::Memory::Upload, .name = "light list"});
    auto group = d->create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = storage.get()}}, .name = "g"});
    auto cmd = d->begin_commands();
    cmd->begin_compute_pass({.name = "reads the group"});
    cmd->set_bind_group(0, *group);
    cmd->end_compute_pass();
    const rhi::SubmissionId id3 = d->submit(*cmd);
    MISUSE(d->write_buffer(*storage, 0, data), "'light list'): submission " + std::to_string(id3));
    CHECK(id2 < id3);
    d->wait(id3);
    d->write_buffer(*storage, 0, data);
    if (test::runs_no_work(*d))
        test::skip(test::kNoWorkReason);
    else
        CHECK(d->read_buffer(*storage) == data);
    test::require_no_messages(*d, "write refusal");
}

TEST_CASE("rhi::FrameRing writes each copy only after the submission that read it completed", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    auto target =
        d->create_texture({.format = rhi::Format::RGBA8, .width = 4, .height = 4, .usage = rhi::kTextureRenderTarget, .name = "t"});
    for (uint32_t k : {1u, 2u, 3u}) {
        INFO("copies " << k);
        rhi::FrameRing ring(k);
        std::vector<std::unique_ptr<rhi::Buffer>> copies;
        for (uint32_t i = 0; i < k; ++i)
            copies.push_back(d->create_buffer({.size = 64, .usage = rhi::kBufferVertex, .memory = rhi::Memory::Upload, .name = "copy"}));
        for (int frame = 0; frame < 10; ++frame) {
            const uint32_t slot = ring.next(*d);
            d->write_buffer(*copies[slot], 0, pattern(64, frame));  // never refused
            ring.submitted(submit_reading(*d, *target, *copies[slot]));
        }
    }
    d->wait_idle();
    test::require_no_messages(*d, "frame ring");
}

TEST_CASE("read_texture in a list delivers the bytes for its own submission", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    if (test::runs_no_work(*d)) return test::skip(test::kNoWorkReason);
    auto t = d->create_texture({.format = rhi::Format::RGBA8, .width = 8, .height = 4, .name = "uploaded"});
    const auto one = pattern(8 * 4 * 4, 1), two = pattern(8 * 4 * 4, 2);
    d->write_texture(*t, 0, 0, one);
    auto a = d->begin_commands();
    a->read_texture(*t);
    const rhi::SubmissionId ia = d->submit(*a);
    d->write_texture(*t, 0, 0, two);  // after a's copy, in queue order
    auto b = d->begin_commands();
    b->read_texture(*t);
    b->read_texture(*t);
    const rhi::SubmissionId ib = d->submit(*b);
    d->wait(ib);
    const auto ra = d->take_readbacks(ia), rb = d->take_readbacks(ib);
    REQUIRE(ra.size() == 1);
    REQUIRE(rb.size() == 2);
    CHECK(ra[0] == one);
    CHECK(rb[0] == two);
    CHECK(rb[1] == two);
    CHECK(d->take_readbacks(ia).empty());  // handed over once

    auto target =
        d->create_texture({.format = rhi::Format::RGBA8, .width = 4, .height = 4, .usage = rhi::kTextureRenderTarget, .name = "rt"});
    auto c = d->begin_commands();
    c->begin_render_pass({.colors = {{.texture = target.get()}}, .name = "open pass"});
    MISUSE(c->read_texture(*target), "inside pass 'open pass'; read textures between passes");
    c->end_render_pass();
    MISUSE(c->read_texture(*t, 1), "mip 1 layer 0 is out of range");
    test::require_no_messages(*d, "readbacks");
}

TEST_CASE("objects dropped right after the submit that uses them are freed once it completes", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    const uint64_t live = d->live_objects();
    rhi::SubmissionId id = 0;
    {
        auto target =
            d->create_texture({.format = rhi::Format::RGBA8, .width = 4, .height = 4, .usage = rhi::kTextureRenderTarget, .name = "t"});
        auto vb = d->create_buffer({.size = 64, .usage = rhi::kBufferVertex, .memory = rhi::Memory::Upload, .name = "vb"});
        auto layout = d->create_bind_group_layout(
            {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageCompute}}, .name = "l"});
        auto sb = d->create_buffer({.size = 256, .usage = rhi::kBufferStorage, .name = "sb"});
        auto group = d->create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = sb.get()}}, .name = "g"});
        auto cmd = d->begin_commands();
        cmd->begin_compute_pass({.name = "c"});
        cmd->set_bind_group(0, *group);
        cmd->end_compute_pass();
        cmd->begin_render_pass({.colors = {{.texture = target.get()}}, .name = "r"});
        cmd->set_vertex_buffer(0, *vb);
        cmd->end_render_pass();
        cmd->read_texture(*target);
        id = d->submit(*cmd);
    }  // everything dropped while the submission may be pending
    d->wait(id);
    CHECK(d->take_readbacks(id).size() == 1);
    d->wait_idle();
    CHECK(d->live_objects() == live);
    test::require_no_messages(*d, "drop after submit");
}

// Frames overlap: the second list clears the same target while the first one's copy of it is
// still to be delivered; each submission gets what its own list saw.
TEST_CASE("each submission's readback holds its own frame while the next one overwrites the target", "[conformance]") {
    auto d = test::make_device(test::backend_under_test());
    auto target =
        d->create_texture({.format = rhi::Format::RGBA8, .width = 8, .height = 8, .usage = rhi::kTextureRenderTarget, .name = "frame"});
    const std::array<std::array<float, 4>, 3> colours{{{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}}};
    std::vector<rhi::SubmissionId> ids;
    for (const auto& c : colours) {
        auto cmd = d->begin_commands();
        cmd->begin_render_pass({.colors = {{.texture = target.get(), .clear = c}}, .name = "clear"});
        cmd->end_render_pass();
        cmd->read_texture(*target);
        ids.push_back(d->submit(*cmd));
    }
    d->wait(ids.back());
    for (size_t i = 0; i < ids.size(); ++i) {
        const auto bytes = d->take_readbacks(ids[i]);
        REQUIRE(bytes.size() == 1);
        REQUIRE(bytes[0].size() == 8 * 8 * 4);
        for (size_t p = 0; p < 64; ++p)
            for (int ch = 0; ch < 4; ++ch) REQUIRE(uint8_t(bytes[0][p * 4 + ch]) == uint8_t(colours[i][ch] * 255.0f));
    }
    test::require_no_messages(*d, "overlapping readbacks");
}

TEST_CASE("a vertex buffer and pipeline dropped right after submit still draw", "[conformance]") {
    auto d = test::make_device(test::backend_under_test());
    auto target =
        d->create_texture({.format = rhi::Format::RGBA8, .width = 32, .height = 32, .usage = rhi::kTextureRenderTarget, .name = "target"});
    rhi::SubmissionId id = 0;
    {
        auto vs = test::load_shader(*d, "color.vert");
        auto fs = test::load_shader(*d, "color.frag");
        rhi::GraphicsPipelineDesc p;
        p.vertex = vs.get();
        p.fragment = fs.get();
        p.vertex_buffers = {{.stride = sizeof(test::ColorVertex)}};
        p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2, .offset = 0},
                        {.location = 1, .format = rhi::VertexFormat::Float3, .offset = 8}};
        p.layout.push_constant_size = sizeof(test::Push);
        p.color_formats = {rhi::Format::RGBA8};
        p.name = "color";
        auto pipeline = d->create_graphics_pipeline(p);
        // A full-screen red triangle.
        const std::vector<test::ColorVertex> tri = {{-1, -1, 1, 0, 0}, {3, -1, 1, 0, 0}, {-1, 3, 1, 0, 0}};
        auto vb = d->create_buffer({.size = sizeof(test::ColorVertex) * 3, .usage = rhi::kBufferVertex, .name = "dropped vertices"});
        d->write_buffer(*vb, 0, test::as_bytes(tri));
        auto cmd = d->begin_commands();
        cmd->begin_render_pass({.colors = {{.texture = target.get(), .clear = {0, 0, 1, 1}}}, .name = "draw"});
        cmd->set_pipeline(*pipeline);
        test::Push push;
        cmd->push_constants(&push, sizeof(push));
        cmd->set_vertex_buffer(0, *vb);
        cmd->draw(3);
        cmd->end_render_pass();
        cmd->read_texture(*target);
        id = d->submit(*cmd);
    }
    d->wait(id);
    const auto bytes = d->take_readbacks(id).at(0);
    for (size_t px : {size_t(0), size_t(31 * 32 + 31), size_t(16 * 32 + 5)}) {
        CHECK(uint8_t(bytes[px * 4 + 0]) == 255);
        CHECK(uint8_t(bytes[px * 4 + 2]) == 0);
    }
    test::require_no_messages(*d, "drop after submit, drawn");
}
