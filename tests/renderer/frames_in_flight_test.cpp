// Frames in flight (RenderSettings::frames_in_flight): render() returns without waiting at 2
// and 3, each frame reads its own slot's global UBO, and the images of a sequence of changing
// frames are identical, pixel for pixel, at 1, 2 and 3 frames in flight on every device.
#include <catch2/catch.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "render_scene.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/builtin_scenes.h"

using namespace hm;

namespace {

constexpr uint32_t kW = 96, kH = 64, kFrames = 5;

struct Sequence {
    std::vector<std::vector<std::byte>> images;
    std::vector<renderer::FrameResult> frames;
};

// kFrames frames whose camera and exposure change every frame (so a frame reading another
// frame's uniforms would show), all submitted before any is completed.
Sequence render_sequence(rhi::Device& d, uint32_t frames_in_flight) {
    const auto demo = scene::make_demo_scene();
    renderer::Renderer r(d);
    r.set_scene(demo, test::small_bake());
    renderer::RenderSettings settings;
    settings.shadow.resolution = 256;
    settings.shadow.cascades = 2;
    settings.frames_in_flight = frames_in_flight;
    auto output = d.create_texture({.format = rhi::Format::RGBA8_SRGB,
                                    .width = kW,
                                    .height = kH,
                                    .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                    .name = "output"});
    const renderer::CameraView base = test::scene_camera(demo, kW, kH);
    Sequence out;
    for (uint32_t i = 0; i < kFrames; ++i) {
        renderer::CameraView cam = base;
        cam.view = glm::translate(base.view, glm::vec3(0.08f * float(i), 0.0f, 0.0f));
        cam.position = glm::vec3(glm::inverse(cam.view)[3]);
        settings.exposure = 0.6f + 0.2f * float(i);
        out.frames.push_back(r.render(cam, settings, *output, true));
        CHECK(out.frames.back().complete == (frames_in_flight == 1));
    }
    for (auto& f : out.frames) {
        r.complete(f);
        CHECK(f.complete);
        CHECK_FALSE(f.timers.empty());
        out.images.push_back(f.pixels);
    }
    // Completing again leaves the frame as it is.
    r.complete(out.frames.front());
    CHECK(out.frames.front().pixels == out.images.front());
    return out;
}

}  // namespace

TEST_CASE("frames in flight 1, 2 and 3 render identical images, each frame its own", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    const Sequence one = render_sequence(*d, 1);
    for (uint32_t i = 0; i + 1 < kFrames; ++i) CHECK(one.images[i] != one.images[i + 1]);  // the frames differ
    for (uint32_t k : {2u, 3u}) {
        INFO("frames in flight " << k);
        const Sequence many = render_sequence(*d, k);
        REQUIRE(many.images.size() == kFrames);
        for (uint32_t i = 0; i < kFrames; ++i) {
            INFO("frame " << i);
            REQUIRE(many.images[i].size() == size_t(kW) * kH * 4);
            CHECK(many.images[i] == one.images[i]);
            // The same passes ran, with a timer each.
            CHECK(test::ran_passes(many.frames[i]) == test::ran_passes(one.frames[i]));
            CHECK(many.frames[i].timers.size() == one.frames[i].timers.size());
        }
    }
    test::require_no_messages(*d, "frames in flight");
}

TEST_CASE("frames_in_flight outside 1..3 is an error naming the count", "[renderer]") {
    auto d = test::make_device(test::backend_under_test());
    const auto demo = scene::make_demo_scene();
    renderer::Renderer r(*d);
    r.set_scene(demo, test::small_bake());
    auto output =
        d->create_texture({.format = rhi::Format::RGBA8_SRGB, .width = 16, .height = 16, .usage = rhi::kTextureRenderTarget, .name = "o"});
    renderer::RenderSettings s;
    for (uint32_t k : {0u, 4u}) {
        s.frames_in_flight = k;
        REQUIRE_THROWS_WITH(r.render(test::scene_camera(demo, 16, 16), s, *output),
                            Catch::Matchers::Contains("frames_in_flight " + std::to_string(k) + " is not 1, 2 or 3"));
    }
}
