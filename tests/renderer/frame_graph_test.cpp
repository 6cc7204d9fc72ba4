// Frame graph v2 on every backend: versioned writes (a stale read or write is refused, naming
// the passes), culling that follows versions, pass handles that say whether a pass ran, typed
// pass data, pooled textures whose generation changes exactly when they are re-created, and
// bind groups kept across frames that still follow every re-created texture.
#include <catch2/catch.hpp>

#include <algorithm>

#include "../../renderer/passes/pass_common.h"
#include "harness.h"
#include "hm/renderer/frame_graph.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/builtin_scenes.h"

using namespace hm;
using Catch::Matchers::Contains;
using renderer::FgNoData;
using renderer::FgTexture;
using renderer::PassBuilder;
using renderer::PassContext;
using renderer::PassKind;
using renderer::PassNeed;

namespace {

const rhi::TextureDesc kTarget{
    .format = rhi::Format::RGBA8, .width = 4, .height = 4, .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled};

void no_record(rhi::CommandList&, const PassContext&, const FgNoData&) {}

// A device, a pool, and a graph that imports a 4x4 output.
struct Bench {
    std::unique_ptr<rhi::Device> d = test::make_device(test::backend_under_test());
    renderer::TexturePool pool{*d};
    std::unique_ptr<rhi::Texture> output =
        d->create_texture({.format = rhi::Format::RGBA8, .width = 4, .height = 4, .usage = rhi::kTextureRenderTarget, .name = "output"});
    renderer::FrameGraph g{pool};
    FgTexture out = g.import("output", *output);
};

// A graph where "make" creates "t" (version 0) and "paint" writes it (version 1).
struct Painted {
    FgTexture v0, v1;
};
Painted make_and_paint(renderer::FrameGraph& g) {
    Painted p;
    g.add_pass(
        "make", PassKind::Render, PassNeed::yes(), [&](PassBuilder& b, FgNoData&) { p.v0 = b.create_color("t", kTarget); }, no_record);
    g.add_pass(
        "paint", PassKind::Render, PassNeed::yes(), [&](PassBuilder& b, FgNoData&) { p.v1 = b.write_color(p.v0); }, no_record);
    return p;
}

}  // namespace

TEST_CASE("frame graph: a write makes a new version, and reading or writing an older one is refused", "[frame-graph]") {
    auto d = test::make_device(test::backend_under_test());
    renderer::TexturePool pool(*d);
    {
        renderer::FrameGraph g(pool);
        const Painted p = make_and_paint(g);
        CHECK(p.v1.index == p.v0.index);
        CHECK(p.v0.version == 0);
        CHECK(p.v1.version == 1);
        CHECK_THROWS_WITH(g.add_pass(
                              "late", PassKind::Render, PassNeed::yes(), [&](PassBuilder& b, FgNoData&) { b.sample(p.v0); }, no_record),
                          Contains("pass 'late' reads version 0 of 't', but pass 'paint' wrote version 1 after it"));
    }
    {
        renderer::FrameGraph g(pool);
        const Painted p = make_and_paint(g);
        CHECK_THROWS_WITH(
            g.add_pass(
                "fork", PassKind::Render, PassNeed::yes(), [&](PassBuilder& b, FgNoData&) { (void)b.write_color(p.v0); }, no_record),
            Contains("pass 'fork' writes version 0 of 't', but pass 'paint' wrote version 1"));
    }
    {
        renderer::FrameGraph g(pool);
        const Painted p = make_and_paint(g);
        g.mark_output(p.v0);
        CHECK_THROWS_WITH(g.compile(), Contains("mark_output() marks as an output version 0 of 't', but pass 'paint' wrote version 1"));
    }
    {
        // The newest version is fine, and a pass that declares its own target twice (created,
        // then bound as storage) makes one version.
        renderer::FrameGraph g(pool);
        const Painted p = make_and_paint(g);
        FgTexture again;
        g.add_pass(
            "reread", PassKind::Render, PassNeed::yes(),
            [&](PassBuilder& b, FgNoData&) {
                b.sample(p.v1);
                again = b.write_color(b.create_color("u", kTarget));
            },
            no_record);
        CHECK(again.version == 0);
        g.mark_output(again);
        CHECK_NOTHROW(g.compile());
    }
}

TEST_CASE("frame graph: culling follows versions, and pass data reaches the record function", "[frame-graph]") {
    Bench bench;
    auto& [d, pool, output, g, out] = bench;
    struct Use {
        FgTexture t, out;
    };
    int recorded = 0;
    const rhi::Texture* seen = nullptr;
    uint32_t seen_version = 99;
    const auto count = [&](rhi::CommandList&, const PassContext&, const auto&) { ++recorded; };
    FgTexture v0;
    g.add_pass(
        "make", PassKind::Render, PassNeed::yes("makes t"), [&](PassBuilder& b, FgNoData&) { v0 = b.create_color("t", kTarget); }, count);
    // Culled by its condition: the version it would have made is the one before it.
    const auto skipped = g.add_pass<FgTexture>(
        "skipped", PassKind::Render, PassNeed::no("not today"), [&](PassBuilder& b, FgTexture& v) { v = b.write_color(v0); }, count);
    const auto use = g.add_pass<Use>(
        "use", PassKind::Render, PassNeed::yes("reads t"),
        [&](PassBuilder& b, Use& data) {
            data.t = skipped.data();
            b.sample(data.t);
            data.out = b.write_color(out);
        },
        [&](rhi::CommandList&, const PassContext& ctx, const Use& data) {
            ++recorded;
            seen = ctx.texture(data.t);
            seen_version = data.t.version;
        });
    // A later version nothing reads: culled, though an earlier version of the same texture is read.
    const auto after = g.add_pass(
        "after", PassKind::Render, PassNeed::yes(), [&](PassBuilder& b, FgNoData&) { (void)b.write_color(skipped.data()); }, count);
    const auto orphan = g.add_pass(
        "orphan", PassKind::Render, PassNeed::yes(), [&](PassBuilder& b, FgNoData&) { b.create_color("u", kTarget); }, count);
    g.mark_output(use->out);
    const auto& report = g.compile();

    CHECK_FALSE(skipped.ran());
    CHECK(use.ran());
    CHECK_FALSE(after.ran());
    CHECK_FALSE(orphan.ran());
    REQUIRE(report.size() == 5);
    CHECK((report[0].name == "make" && report[0].ran));
    CHECK(report[1].reason == "not today");
    CHECK(report[3].reason == "nothing that reaches the output reads what it writes");
    CHECK(report[4].reason == "nothing that reaches the output reads what it writes");
    CHECK(pool.names() == std::vector<std::string>{"t"});  // the orphan's target is not allocated

    auto cmd = d->begin_commands();
    g.execute(*cmd);
    d->submit(*cmd);
    d->wait_idle();
    CHECK(recorded == 2);  // make and use
    CHECK(seen == pool.find("t"));
    CHECK(seen_version == 1);
    test::require_no_messages(*d, "versioned culling");
}

TEST_CASE("frame graph: a pass handle says whether the pass ran, once the graph is compiled", "[frame-graph]") {
    Bench bench;
    auto& [d, pool, output, g, out] = bench;
    FgTexture written;
    const auto kept = g.add_pass(
        "kept", PassKind::Render, PassNeed::yes(), [&](PassBuilder& b, FgNoData&) { written = b.write_color(out); }, no_record);
    const auto cut = g.add_pass(
        "cut", PassKind::Render, PassNeed::no("off"), [&](PassBuilder& b, FgNoData&) { b.create_color("t", kTarget); }, no_record);
    g.mark_output(written);
    CHECK(kept.name() == "kept");
    CHECK_THROWS_WITH(kept.ran(), Contains("whether pass 'kept' ran is known only after compile()"));
    CHECK_THROWS_WITH(renderer::FgPassHandle{}.ran(), Contains("empty pass handle"));
    g.compile();
    CHECK(kept.ran());
    CHECK_FALSE(cut.ran());
    CHECK_THROWS_WITH(g.compile(), Contains("compile() twice"));
}

TEST_CASE("texture pool: the generation changes exactly when the texture is re-created", "[frame-graph]") {
    auto d = test::make_device(test::backend_under_test());
    renderer::TexturePool pool(*d);
    const auto a = pool.acquire("a", kTarget);
    const auto a_again = pool.acquire("a", kTarget);
    CHECK(a_again.texture == a.texture);
    CHECK(a_again.generation == a.generation);
    const auto b = pool.acquire("b", kTarget);
    CHECK(b.generation != a.generation);
    rhi::TextureDesc bigger = kTarget;
    bigger.width = 8;
    const auto resized = pool.acquire("a", bigger);
    CHECK(resized.texture->width() == 8);
    CHECK(resized.generation != a.generation);
    CHECK(resized.generation != b.generation);
    pool.release_unused({"b"});
    CHECK(pool.find("a") == nullptr);
    const auto back = pool.acquire("a", bigger);  // freed, then made anew: possibly at the same address
    CHECK(back.generation != resized.generation);
    CHECK(pool.acquire("b", kTarget).generation == b.generation);
    const uint64_t external = pool.new_generation();
    for (uint64_t g : {a.generation, b.generation, resized.generation, back.generation}) CHECK(external != g);
    CHECK(a.generation != renderer::FrameGraph::kUntracked);
}

TEST_CASE("a cached bind group is made again only when its key changes", "[frame-graph]") {
    auto d = test::make_device(test::backend_under_test());
    auto layout =
        d->create_bind_group_layout({.entries = {{.binding = 0, .type = rhi::BindingType::UniformBuffer, .stages = rhi::kStageAll}}});
    auto buffer = d->create_buffer({.size = 16, .usage = rhi::kBufferUniform, .name = "ubo"});
    int made = 0;
    const auto make = [&] {
        ++made;
        return d->create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = buffer.get()}}, .name = "cached"});
    };
    renderer::CachedBindGroup cache;
    CHECK(cache.empty());
    const rhi::BindGroup* first = &cache.get({1, 2}, make);
    CHECK(&cache.get({1, 2}, make) == first);
    CHECK(made == 1);
    cache.get({1, 3}, make);
    CHECK(made == 2);
    cache.reset();
    cache.get({1, 3}, make);
    CHECK(made == 3);
}

TEST_CASE("bind groups kept across frames follow every re-created texture", "[frame-graph]") {
    // One renderer through a resize, a re-baked LUT, a new environment and a new shadow-map
    // size: each frame equals a fresh renderer's, so no kept group points at a replaced texture.
    auto d = test::make_device(test::backend_under_test());
    renderer::SceneOptions bake;
    bake.ibl.prefilter_size = 32;
    bake.ibl.prefilter_samples = 64;
    auto sky = scene::make_demo_scene();
    sky.environment = scene::make_synthetic_sky();
    auto furnace = sky;
    furnace.environment = scene::make_synthetic_sky(0.5f);
    renderer::RenderSettings settings;
    settings.shadow.resolution = 256;
    settings.shadow.cascades = 2;
    settings.ibl.lut_size = 32;
    settings.ibl.lut_samples = 128;

    renderer::Renderer kept(*d);
    const auto frame = [&](renderer::Renderer& r, const scene::Scene& s, uint32_t w, uint32_t h) {
        auto out = d->create_texture(
            {.format = rhi::Format::RGBA8_SRGB, .width = w, .height = h, .usage = rhi::kTextureRenderTarget, .name = "output"});
        r.render(renderer::from_scene_camera(s.cameras.at(0), float(w) / float(h), s.bounds_min, s.bounds_max), settings, *out);
        return test::read_image(*d, *out);
    };
    const auto check = [&](const scene::Scene& s, uint32_t w, uint32_t h, const char* step) {
        INFO(step);
        const test::Image mine = frame(kept, s, w, h);
        renderer::Renderer fresh(*d);
        fresh.set_scene(s, bake);
        const auto cmp = test::compare(frame(fresh, s, w, h), mine);
        INFO(cmp.summary());
        CHECK(cmp.differing_pixels == 0);
    };
    kept.set_scene(sky, bake);
    check(sky, 160, 96, "first frame");
    check(sky, 160, 96, "the same frame again (every group kept)");
    check(sky, 96, 64, "resized");
    settings.ibl.lut_size = 16;
    check(sky, 96, 64, "LUT re-baked");
    kept.set_scene(furnace, bake);
    check(furnace, 96, 64, "new environment");
    settings.shadow.resolution = 128;
    check(furnace, 96, 64, "shadow map re-created");
    test::require_no_messages(*d, "kept bind groups");
}

// Imported buffers (the skinning pass's posed vertices): a write is a version, kept when the
// version is an output or read by a kept pass, culled otherwise; a culled writer's reader reads
// the version before it, and a stale buffer version is refused like a texture's.
TEST_CASE("frame graph: writes of an imported buffer are versioned and culled like a texture's", "[frame-graph]") {
    Bench b;
    auto buffer = b.d->create_buffer({.size = 64, .usage = rhi::kBufferStorage | rhi::kBufferVertex, .name = "posed"});
    const renderer::FgBuffer v0 = b.g.import_buffer("posed", *buffer);
    renderer::FgBuffer written, skipped;
    const auto writer = b.g.add_pass(
        "write", PassKind::Compute, PassNeed::yes(), [&](PassBuilder& p, FgNoData&) { written = p.write_buffer(v0); }, no_record);
    const auto unwanted = b.g.add_pass(
        "unwanted", PassKind::Compute, PassNeed::no("not needed"), [&](PassBuilder& p, FgNoData&) { skipped = p.write_buffer(written); },
        no_record);
    const auto reader = b.g.add_pass(
        "draw", PassKind::Render, PassNeed::yes(),
        [&](PassBuilder& p, FgNoData&) {
            p.read_buffer(skipped);
            b.out = p.write_color(b.out);
        },
        no_record);
    const auto orphan = b.g.add_pass(
        "orphan", PassKind::Compute, PassNeed::yes(), [&](PassBuilder& p, FgNoData&) { (void)p.write_buffer(skipped); }, no_record);
    CHECK(written.version == 1);
    CHECK(skipped.version == 2);
    b.g.mark_output(b.out);
    b.g.compile();
    CHECK(writer.ran());  // the reader needs version 2, which the culled pass would have made from version 1
    CHECK_FALSE(unwanted.ran());
    CHECK_FALSE(orphan.ran());  // nothing reads or outputs what it writes
    CHECK(reader.ran());
    auto cmd = b.d->begin_commands();
    b.g.execute(*cmd);
    b.d->submit(*cmd);
    b.d->wait_idle();

    renderer::FrameGraph g2(b.pool);
    const renderer::FgBuffer w0 = g2.import_buffer("posed", *buffer);
    renderer::FgBuffer w1;
    g2.add_pass(
        "first", PassKind::Compute, PassNeed::yes(), [&](PassBuilder& p, FgNoData&) { w1 = p.write_buffer(w0); }, no_record);
    CHECK_THROWS_WITH(
        g2.add_pass(
            "stale", PassKind::Compute, PassNeed::yes(), [&](PassBuilder& p, FgNoData&) { (void)p.write_buffer(w0); }, no_record),
        Contains("'posed'") && Contains("pass 'first' wrote version 1"));
    test::require_no_messages(*b.d, "buffer graph");
}
