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

// The RHI's one state tracker (rhi::Texture::state / transition, docs/porting.md): what each
// subresource is in follows what passes and uploads declare, a readback leaves it as it was, and
// transition() reports each range that changes, once when the range was in one state.
TEST_CASE("the state tracker follows declarations and uploads, and transition reports what changes", "[conformance][contract]") {
    using A = rhi::TextureAccess;
    auto d = test::make_device(test::backend_under_test());
    auto t = d->create_texture({.type = rhi::TextureType::Tex2DArray,
                                .format = rhi::Format::RGBA8,
                                .width = 8,
                                .height = 4,
                                .layers = 2,
                                .mips = 2,
                                .usage = rhi::kTextureSampled | rhi::kTextureRenderTarget,
                                .name = "tracked"});
    auto states = [&] { return std::vector<A>{t->state(0, 0), t->state(0, 1), t->state(1, 0), t->state(1, 1)}; };
    CHECK(states() == std::vector<A>{A::Undefined, A::Undefined, A::Undefined, A::Undefined});
    d->write_texture(*t, 0, 1, pattern(8 * 4 * 4, 3));
    CHECK(states() == std::vector<A>{A::Undefined, A::Sampled, A::Undefined, A::Undefined});
    if (!test::runs_no_work(*d)) {
        (void)d->read_texture(*t, 0, 1);
        CHECK(states() == std::vector<A>{A::Undefined, A::Sampled, A::Undefined, A::Undefined});
    }
    auto storage = d->create_texture(
        {.format = rhi::Format::RGBA8, .width = 4, .height = 4, .usage = rhi::kTextureSampled | rhi::kTextureStorage, .name = "storage"});
    auto cmd = d->begin_commands();
    cmd->begin_render_pass({.colors = {{.texture = t.get(), .mip = 1, .layer = 0}}, .name = "mip 1, layer 0"});
    cmd->end_render_pass();
    CHECK(states() == std::vector<A>{A::Undefined, A::Sampled, A::Attachment, A::Undefined});
    cmd->begin_compute_pass({.sampled = {t.get()}, .storage = {storage.get()}, .name = "sample all, write storage"});
    cmd->end_compute_pass();
    CHECK(states() == std::vector<A>{A::Sampled, A::Sampled, A::Sampled, A::Sampled});
    CHECK(storage->state(0, 0) == A::Storage);
    d->submit(*cmd);
    d->wait_idle();
    test::require_no_messages(*d, "declarations");

    // transition() on a texture no command uses (so no backend state is out of step with it).
    auto u = d->create_texture({.type = rhi::TextureType::Tex2DArray,
                                .format = rhi::Format::RGBA8,
                                .width = 4,
                                .height = 4,
                                .layers = 2,
                                .mips = 2,
                                .name = "transitions"});
    struct Change {
        A from;
        uint32_t mip, mips, layer, layers;
        bool operator==(const Change&) const = default;
    };
    std::vector<Change> changes;
    auto record = [&](A from, uint32_t m, uint32_t mc, uint32_t l, uint32_t lc) { changes.push_back({from, m, mc, l, lc}); };
    u->transition(0, 1, 1, 1, A::CopyDst, record);  // one subresource
    CHECK(changes == std::vector<Change>{{A::Undefined, 0, 1, 1, 1}});
    changes.clear();
    u->transition(0, 2, 0, 2, A::CopyDst, record);  // mixed: each subresource not yet there
    CHECK(changes == std::vector<Change>{{A::Undefined, 0, 1, 0, 1}, {A::Undefined, 1, 1, 0, 1}, {A::Undefined, 1, 1, 1, 1}});
    changes.clear();
    u->transition(0, 2, 0, 2, A::Sampled, record);  // uniform: the whole range at once
    CHECK(changes == std::vector<Change>{{A::CopyDst, 0, 2, 0, 2}});
    changes.clear();
    u->transition(0, 2, 0, 2, A::Sampled, record);  // nothing changes
    CHECK(changes.empty());
    CHECK(u->state(1, 1) == A::Sampled);
}
