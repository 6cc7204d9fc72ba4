// Hooks for tests only: nothing in renderer/ (but renderer.cpp, which defines them), apps/ or
// bench/ includes this header. They reach the private state of the frame graph and the
// renderer, so the production API carries no test switches.
#pragma once

#include <algorithm>
#include <set>
#include <string>
#include <utility>

#include "hm/renderer/frame_graph.h"
#include "hm/renderer/renderer.h"

namespace hm::renderer {

struct TestAccess {
    // Keeps the named pass even when the scene does not call for it (its report says "forced
    // on"); it is still culled when nothing that reaches an output reads what it writes.
    static void force_pass(FrameGraph& graph, const std::string& name) { graph.forced_.insert(name); }
    // The same for every graph the renderer builds from now on (empty: none).
    static void force_passes(Renderer& renderer, std::set<std::string> names);
    // Slots per view of the visible lists of the cullers made from now on (0: one per
    // instance), so a test can have more visible instances than slots (gpu_cull.h's clamp).
    static void set_gpu_cull_capacity(Renderer& renderer, uint32_t slots);
    // GPU memory of the current scene's culler (0: none made).
    static uint64_t gpu_culler_bytes(const Renderer& renderer);
    // The most samples of any texture the frame graph holds (1 = nothing multisampled).
    static uint32_t max_target_samples(const Renderer& renderer);
};

}  // namespace hm::renderer
