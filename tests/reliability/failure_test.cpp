// Failure paths on every backend: each is forced, must give a clear error, and must leave the
// rest working (the renderer keeps rendering its previous scene bit for bit, the device keeps
// creating and reading back objects).
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>

#include "gltf_builder.h"
#include "harness.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/gltf.h"

using namespace hm;
using Catch::Matchers::Contains;

namespace {

constexpr uint32_t kW = 32, kH = 32;

renderer::RenderSettings cheap_settings() {
    renderer::RenderSettings s;
    s.shadow.resolution = 64;
    s.shadow.cascades = 1;
    return s;
}

struct Fixture {
    std::unique_ptr<rhi::Device> d = test::make_device(test::backend_under_test());
    scene::Scene demo = scene::make_demo_scene();
    std::unique_ptr<renderer::Renderer> r = std::make_unique<renderer::Renderer>(*d);
    std::unique_ptr<rhi::Texture> out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "output"});
    Fixture() { r->set_scene(demo); }
    test::Image render() {
        r->render(renderer::from_scene_camera(demo.cameras.at(0), float(kW) / kH, demo.bounds_min, demo.bounds_max), cheap_settings(),
                  *out);
        return test::read_image(*d, *out);
    }
};

// The device still works: a buffer round trip and a texture round trip.
void require_device_usable(rhi::Device& d) {
    std::vector<uint32_t> data = {1, 2, 3, 4};
    auto buf = d.create_buffer({.size = 16, .usage = rhi::kBufferStorage, .name = "after failure"});
    d.write_buffer(*buf, 0, test::as_bytes(data));
    const auto back = d.read_buffer(*buf);
    REQUIRE(back.size() == 16);
    CHECK(std::memcmp(back.data(), data.data(), 16) == 0);
    auto tex = d.create_texture({.format = rhi::Format::RGBA8, .width = 2, .height = 2, .name = "after failure"});
    std::vector<uint8_t> texels(16, 77);
    d.write_texture(*tex, 0, 0, test::as_bytes(texels));
    const auto t = d.read_texture(*tex);
    REQUIRE(t.size() == 16);
    CHECK(std::memcmp(t.data(), texels.data(), 16) == 0);
}

template <class F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "(nothing thrown)";
}

}  // namespace

TEST_CASE("glTF with a missing texture file is a LoadError and the previous scene keeps rendering", "[reliability][failure]") {
    Fixture fx;
    const test::Image before = fx.render();

    scene::test::TempDir dir;
    scene::test::GltfBuilder b;
    const int pos = b.add(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, scene::test::Component::Float, "VEC3");
    const int uv = b.add(std::vector<float>{0, 0, 1, 0, 0, 1}, scene::test::Component::Float, "VEC2");
    const std::string prim =
        R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"TEXCOORD_0":)" + std::to_string(uv) + R"(},"material":0})";
    const auto path = b.write(dir, "needs_texture.gltf",
                              scene::test::single_mesh_members(prim, "Tri",
                                                               R"("materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],)"
                                                               R"("textures":[{"source":0}],"images":[{"uri":"missing_albedo.png"}])"),
                              scene::test::GltfBuilder::BufferMode::Embedded);
    const std::string msg = error_of([&] { (void)scene::load_gltf(path); });
    INFO(msg);
    CHECK_THAT(msg, Contains("needs_texture.gltf") && Contains("missing_albedo.png"));
    CHECK_THROWS_AS(scene::load_gltf(path), scene::LoadError);

    CHECK(fx.r->scene()->name == fx.demo.name);
    CHECK(test::compare(before, fx.render()).differing_pixels == 0);
    test::require_no_messages(*fx.d, "missing texture");
}

TEST_CASE("set_scene with a texture the device cannot hold throws and keeps the previous scene", "[reliability][failure]") {
    Fixture fx;
    const test::Image before = fx.render();
    const uint64_t live_before = fx.d->live_objects();

    // A valid scene whose one image is wider than any 2D texture the device allows.
    scene::Scene bad = scene::make_demo_scene();
    bad.name = "too wide";
    scene::Image huge;
    huge.width = fx.d->info().max_texture_size * 2;
    huge.height = 1;
    huge.color_space = scene::ColorSpace::Srgb;
    huge.rgba8.assign(size_t(huge.width) * 4, 200);
    huge.source = "huge.png";
    bad.images.push_back(huge);
    bad.materials.at(0).base_color.image = int(bad.images.size() - 1);
    const std::string msg = error_of([&] { fx.r->set_scene(bad); });
    INFO(msg);
    CHECK_THAT(msg, Contains("huge.png") || Contains(std::to_string(huge.width)));
    (void)fx.d->take_messages();  // the failed creation may have been reported; it is handled
    fx.d->wait_idle();
    CHECK(fx.d->live_objects() == live_before);  // nothing half-built survives
    CHECK(fx.r->scene()->name == fx.demo.name);
    CHECK(test::compare(before, fx.render()).differing_pixels == 0);
    test::require_no_messages(*fx.d, "set_scene failure");
}

TEST_CASE("a device that cannot be created names the backend and suggests the other", "[reliability][failure]") {
    struct Case {
        const char* what;
        rhi::DeviceDesc desc;
        const char* backend;
        const char* suggestion;
    };
    std::vector<Case> cases;
    cases.push_back({"vulkan, no such adapter",
                     {.backend = rhi::Backend::Vulkan, .validation = true, .adapter = "no such gpu"},
                     "Vulkan",
                     "--backend gl"});
    cases.push_back({"gl egl, no such adapter",
                     {.backend = rhi::Backend::GL, .gl_context = rhi::GlContext::Egl, .validation = true, .adapter = "no such gpu"},
                     "egl",
                     "vulkan"});
    cases.push_back({"gl external, no window",
                     {.backend = rhi::Backend::GL, .gl_context = rhi::GlContext::External, .validation = true},
                     "external",
                     "vulkan"});
    for (const auto& c : cases) {
        INFO(c.what);
        std::string msg;
        try {
            (void)rhi::create_device(c.desc);
            FAIL("create_device did not throw");
        } catch (const rhi::Error& e) {
            msg = e.what();
        }
        INFO(msg);
        CHECK_THAT(msg, Contains(c.backend, Catch::CaseSensitive::No) && Contains(c.suggestion, Catch::CaseSensitive::No));
        CHECK_THAT(msg, Contains("no such gpu") || Contains("window"));
    }
    // The backend under test still starts and works afterwards.
    auto d = test::make_device(test::backend_under_test());
    require_device_usable(*d);
    test::require_no_messages(*d, "after failed device creation");
}

TEST_CASE("out-of-memory allocations throw rhi::Error and the device keeps working", "[reliability][failure]") {
    Fixture fx;
    const test::Image before = fx.render();
    const uint64_t live_before = fx.d->live_objects();
    const std::string buf_msg =
        error_of([&] { (void)fx.d->create_buffer({.size = uint64_t(1) << 40, .usage = rhi::kBufferStorage, .name = "one tebibyte"}); });
    INFO(buf_msg);
    CHECK_THAT(buf_msg, Contains("one tebibyte"));
    const std::string tex_msg = error_of(
        [&] { (void)fx.d->create_texture({.format = rhi::Format::RGBA32F, .width = 65536, .height = 65536, .name = "64 GiB texture"}); });
    INFO(tex_msg);
    CHECK_THAT(tex_msg, Contains("64 GiB texture"));
    (void)fx.d->take_messages();  // reports about the refused allocations are expected
    fx.d->wait_idle();
    CHECK(fx.d->live_objects() == live_before);
    require_device_usable(*fx.d);
    CHECK(test::compare(before, fx.render()).differing_pixels == 0);
    test::require_no_messages(*fx.d, "after out-of-memory");
}
