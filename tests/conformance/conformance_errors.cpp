// Conformance: misuse and bad shaders fail with a message that names the object, and leave
// the device usable.
#include <catch2/catch.hpp>

#include "../support/harness.h"
#include "hm/rhi/reflection.h"

using namespace hm;
using Catch::Matchers::Contains;

TEST_CASE("pipeline layout that misses a shader binding is rejected by name", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    auto vs = test::load_shader(*d, "textured.vert");
    auto fs = test::load_shader(*d, "uniform_color.frag");
    auto tex_layout = d->create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageFragment}}, .name = "textures"});
    rhi::GraphicsPipelineDesc p{.vertex = vs.get(), .fragment = fs.get()};
    p.vertex_buffers = {{.stride = 16}};
    p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2},
                    {.location = 1, .format = rhi::VertexFormat::Float2, .offset = 8}};
    p.color_formats = {rhi::Format::RGBA8};
    p.name = "missing set 1";
    p.layout = {.groups = {tex_layout.get()}};
    // uniform_color.frag reads set 1 binding 0, which the layout lacks.
    REQUIRE_THROWS_WITH(d->create_graphics_pipeline(p), Contains("uniform_color.frag") && Contains("set 1") && Contains("binding 0"));
    // Wrong type at the right place.
    auto wrong = d->create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::StorageBuffer, .stages = rhi::kStageFragment}}, .name = "wrong"});
    p.layout = {.groups = {tex_layout.get(), wrong.get()}};
    REQUIRE_THROWS_WITH(d->create_graphics_pipeline(p), Contains("uniform buffer") && Contains("storage buffer") && Contains("'wrong'"));
    // The device still works afterwards.
    auto ubo = d->create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::UniformBuffer, .stages = rhi::kStageFragment}}, .name = "params"});
    p.layout = {.groups = {tex_layout.get(), ubo.get()}};
    CHECK_NOTHROW(d->create_graphics_pipeline(p));
    test::require_no_messages(*d, "layout errors");
}

TEST_CASE("push constants larger than the layout are rejected", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    auto vs = test::load_shader(*d, "color.vert");
    rhi::GraphicsPipelineDesc p{.vertex = vs.get()};
    p.vertex_buffers = {{.stride = 20}};
    p.attributes = {{.location = 0, .format = rhi::VertexFormat::Float2},
                    {.location = 1, .format = rhi::VertexFormat::Float3, .offset = 8}};
    p.depth_format = rhi::Format::D32F;
    p.layout.push_constant_size = 16;  // shader declares 32
    p.name = "small push";
    REQUIRE_THROWS_WITH(d->create_graphics_pipeline(p), Contains("color.vert") && Contains("push-constant"));
}

TEST_CASE("a shader that fails to compile reports file and line", "[conformance][contract]") {
    const std::string source = "#version 460\nlayout(location = 0) out vec4 c;\nvoid main() {\n  c = vec4(undefined_name);\n}\n";
    auto r = rhi::compile_glsl_source(source, rhi::kStageFragment, "broken.frag", {});
    REQUIRE_FALSE(r.ok());
    CHECK_THAT(r.error, Contains("broken.frag:4") && Contains("undefined_name"));
    // A missing include names the include.
    auto inc =
        rhi::compile_glsl_source("#version 460\n#extension GL_GOOGLE_include_directive : require\n#include \"nope.glsl\"\nvoid main() {}\n",
                                 rhi::kStageFragment, "inc.frag", {});
    REQUIRE_FALSE(inc.ok());
    CHECK_THAT(inc.error, Contains("nope.glsl"));
    // A runtime compile of a good shader gives the same words as the build-time compile.
    auto good = rhi::compile_glsl_file(std::string(HM_TEST_SHADER_DIR) + "/color.frag", {});
    REQUIRE(good.ok());
    CHECK(good.spirv == test::test_spirv("color.frag"));
}

TEST_CASE("bind group entries are checked against their layout", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    auto layout = d->create_bind_group_layout(
        {.entries = {{.binding = 0, .type = rhi::BindingType::UniformBuffer}, {.binding = 1, .type = rhi::BindingType::SampledTexture}},
         .name = "pair"});
    auto ubo = d->create_buffer({.size = 16, .usage = rhi::kBufferUniform, .name = "ubo"});
    // Binding 1 missing.
    REQUIRE_THROWS_WITH(
        d->create_bind_group({.layout = layout.get(), .entries = {{.binding = 0, .buffer = ubo.get()}}, .name = "incomplete"}),
        Contains("incomplete") && Contains("1"));
    auto storage = d->create_buffer({.size = 16, .usage = rhi::kBufferStorage, .name = "not a ubo"});
    auto tex = d->create_texture({.format = rhi::Format::RGBA8, .width = 1, .height = 1, .name = "tex"});
    auto sampler = d->create_sampler({.name = "s"});
    // A buffer without uniform usage bound as a uniform buffer.
    REQUIRE_THROWS_WITH(d->create_bind_group({.layout = layout.get(),
                                              .entries = {{.binding = 0, .buffer = storage.get()},
                                                          {.binding = 1, .texture = tex.get(), .sampler = sampler.get()}},
                                              .name = "bad usage"}),
                        Contains("bad usage"));
    CHECK_NOTHROW(d->create_bind_group(
        {.layout = layout.get(),
         .entries = {{.binding = 0, .buffer = ubo.get()}, {.binding = 1, .texture = tex.get(), .sampler = sampler.get()}},
         .name = "good"}));
}

TEST_CASE("live objects return to their start when everything is dropped", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    const uint64_t start = d->live_objects();
    {
        auto buf = d->create_buffer({.size = 64, .usage = rhi::kBufferUniform, .name = "b"});
        auto tex = d->create_texture({.format = rhi::Format::RGBA8, .width = 4, .height = 4, .name = "t"});
        auto s = d->create_sampler({.name = "s"});
        CHECK(d->live_objects() == start + 3);
    }
    d->wait_idle();
    CHECK(d->live_objects() == start);
}

TEST_CASE("device info names the backend and driver", "[conformance][contract]") {
    auto d = test::make_device(test::backend_under_test());
    const auto& info = d->info();
    CHECK(info.backend == test::backend_under_test().backend);
    CHECK_FALSE(info.device_name.empty());
    CHECK_FALSE(info.api_version.empty());
    CHECK(info.max_texture_units >= 16);
    std::printf("[device] %s: %s | %s | %s\n", test::backend_under_test().name.c_str(), info.api_version.c_str(), info.device_name.c_str(),
                info.driver.c_str());
}
