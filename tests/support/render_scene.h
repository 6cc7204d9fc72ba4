// Scenes through renderer::Renderer into small test images: the one frame helper of the
// renderer, image-based-lighting, screen-space, correctness, path-tracer and numerics tests
// (each used to carry its own copy), and the pass-list queries they share.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "harness.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/scene.h"

namespace hm::test {

struct Frame {
    Image ldr;  // the RGBA8_SRGB output
    Image hdr;  // the renderer's HDR target (empty if it has none)
    renderer::CameraView camera;
    renderer::FrameResult result;
    std::vector<std::string> allocated;  // renderer::Renderer::allocated_targets after the frame
    uint32_t max_target_samples = 1;     // of those targets (renderer::TestAccess::max_target_samples)
};

// The view the tests look through: the scene's first camera, or one framing its bounds.
renderer::CameraView scene_camera(const scene::Scene& s, uint32_t w, uint32_t h);

// One frame of `s` at w x h on a fresh renderer (set_scene with `options`), through
// `camera` or scene_camera. `forced`: passes kept even where the scene does not call for them
// (renderer::TestAccess::force_passes).
Frame render_frame(rhi::Device& d, const scene::Scene& s, const renderer::RenderSettings& settings, uint32_t w, uint32_t h,
                   const renderer::SceneOptions& options = {}, const std::set<std::string>& forced = {});
Frame render_frame(rhi::Device& d, const scene::Scene& s, const renderer::CameraView& camera, const renderer::RenderSettings& settings,
                   uint32_t w, uint32_t h, const renderer::SceneOptions& options = {}, const std::set<std::string>& forced = {});

// A small image-based-lighting bake (prefiltered environment 32 px, 64 samples): enough for
// tests, a fraction of the default's time.
renderer::SceneOptions small_bake();

// The passes that ran, in order; whether `name` ran; why it did not ("(no such pass)").
std::vector<std::string> ran_passes(const renderer::FrameResult& f);
bool pass_ran(const renderer::FrameResult& f, const std::string& name);
std::string pass_reason(const renderer::FrameResult& f, const std::string& name);

}  // namespace hm::test
