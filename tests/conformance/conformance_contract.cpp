// Conformance: the parts of the contract that produce no image (uploads and readbacks, timers,
// memory accounting). They run on every device, the null backend included.
#include <catch2/catch.hpp>

#include <cmath>

#include "../support/harness.h"
#include "../support/skip.h"

using namespace hm;

namespace {
std::vector<std::byte> pattern(size_t n, int seed) {
    std::vector<std::byte> v(n);
    for (size_t i = 0; i < n; ++i) v[i] = std::byte(uint8_t((i * 7 + size_t(seed)) & 0xff));
    return v;
}
}  // namespace

TEST_CASE("buffers and textures read back what was written", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    if (test::runs_no_work(*d)) return test::skip(test::kNoWorkReason);
    for (rhi::Memory memory : {rhi::Memory::GpuOnly, rhi::Memory::Upload, rhi::Memory::Readback}) {
        auto b = d->create_buffer({.size = 1024, .usage = rhi::kBufferStorage, .memory = memory, .name = "b"});
        const auto data = pattern(1024, int(memory));
        d->write_buffer(*b, 0, data);
        CHECK(d->read_buffer(*b) == data);
        // A sub-range write and a sub-range read.
        const auto part = pattern(100, 9);
        d->write_buffer(*b, 300, part);
        CHECK(d->read_buffer(*b, 300, 100) == part);
        CHECK(d->read_buffer(*b, 0, 300) == std::vector<std::byte>(data.begin(), data.begin() + 300));
    }
    auto t = d->create_texture(
        {.type = rhi::TextureType::Tex2DArray, .format = rhi::Format::RGBA8, .width = 8, .height = 4, .layers = 2, .mips = 2, .name = "t"});
    const auto level0 = pattern(8 * 4 * 4, 1), level1 = pattern(4 * 2 * 4, 2);
    d->write_texture(*t, 0, 1, level0);
    d->write_texture(*t, 1, 1, level1);
    CHECK(d->read_texture(*t, 0, 1) == level0);
    CHECK(d->read_texture(*t, 1, 1) == level1);
    test::require_no_messages(*d, "round trips");
}

TEST_CASE("timer results come back in recording order, inside and outside passes", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    auto target =
        d->create_texture({.format = rhi::Format::RGBA8, .width = 8, .height = 8, .usage = rhi::kTextureRenderTarget, .name = "target"});
    auto cmd = d->begin_commands();
    cmd->begin_timer("outside");
    cmd->end_timer();
    cmd->begin_render_pass({.colors = {{.texture = target.get()}}, .name = "pass"});
    cmd->begin_timer("inside");
    cmd->end_timer();
    cmd->end_render_pass();
    cmd->begin_timer("around a pass");
    cmd->begin_render_pass({.colors = {{.texture = target.get()}}, .name = "pass 2"});
    cmd->end_render_pass();
    cmd->end_timer();
    d->submit(*cmd);
    d->wait_idle();
    const auto timers = d->timer_results();
    REQUIRE(timers.size() == 3);
    CHECK(timers[0].name == "outside");
    CHECK(timers[1].name == "inside");
    CHECK(timers[2].name == "around a pass");
    for (const auto& t : timers) {
        CHECK(std::isfinite(t.ms));
        CHECK(t.ms >= 0.0);
        CHECK((d->info().backend == rhi::Backend::Null) == (t.source == rhi::TimerSource::NotMeasured));
    }
    test::require_no_messages(*d, "timers");
}

TEST_CASE("allocated bytes grow with buffers and textures and fall when they are freed", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    d->wait_idle();
    const uint64_t start = d->allocated_bytes();
    const uint64_t buffer_bytes = 1u << 20;
    const uint64_t texture_bytes = 256 * 256 * 4;
    {
        auto b = d->create_buffer({.size = buffer_bytes, .usage = rhi::kBufferStorage, .name = "b"});
        auto t = d->create_texture({.format = rhi::Format::RGBA8, .width = 256, .height = 256, .name = "t"});
        CHECK(d->allocated_bytes() >= start + buffer_bytes + texture_bytes);
        CHECK(d->peak_allocated_bytes() >= d->allocated_bytes());
    }
    d->wait_idle();
    CHECK(d->allocated_bytes() < start + buffer_bytes);
    CHECK(d->peak_allocated_bytes() >= start + buffer_bytes + texture_bytes);
    test::require_no_messages(*d, "allocation accounting");
}
