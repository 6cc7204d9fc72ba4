// The RHI-overhead micro benchmark, shared by its three forms (through the RHI, raw Vulkan,
// raw GL): the stress scene's uv sphere, `instances` copies on a screen-filling grid, a trivial
// shader (position only, one colour per instance), depth test on. Draw modes:
//   per_draw  = one draw call per instance, each preceded by a 16-byte push constant
//               (raw GL: glUniform4ui) holding the instance index; CPU-bound by design.
//   instanced = one instanced draw for all instances (the renderer's merged draws).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "hm/rhi/types.h"

namespace hm::bench {

struct GridGeometry {
    std::vector<float> positions;      // xyz per vertex
    std::vector<uint32_t> indices;     // triangle list
    std::vector<float> instance_data;  // xyzw per instance: offset xyz, scale w
};

// Builds the geometry from scene::make_stress_scene(instances, triangles_per_instance)'s mesh.
GridGeometry make_grid(uint32_t instances, uint32_t triangles_per_instance);

struct GridCase {
    uint32_t instances = 1000;
    uint32_t triangles = 100;  // per instance (requested; actual from the mesh)
    bool per_draw = true;
    // Raw GL, per draw: glProgramUniform4uiv and glDrawElementsInstancedBaseVertexBaseInstance
    // (the calls the GL backend replays) instead of glUniform4ui and glDrawElements (issue 34).
    bool rhi_calls = false;
    // With rhi_calls: also the shader features of the GLSL that SPIRV-Cross makes of the RHI's
    // grid shader: the instance index through ARB_shader_draw_parameters' gl_BaseInstanceARB, and
    // the push constants as one uniform struct (impl "raw-rhishader").
    bool rhi_shader = false;
    // GL only (issue 34): the driver taken out. The RHI loop runs with the GL backend's frame entry
    // points as no-op stubs (gl::set_stubbed_frame_calls), the raw loop calls the same stubs
    // (impls "rhi-nodriver" / "raw-nodriver"): what remains is our own record-and-replay cost.
    bool no_driver = false;
    uint32_t width = 1920, height = 1080;
    uint32_t warmup = 20, frames = 100;
    rhi::DeviceDesc device{.gl_context = rhi::GlContext::Egl};  // adapter (device-name substring) and GL context; the backend is the run's
};

struct GridResult {
    std::string device;          // as the API names it
    std::vector<double> cpu_ms;  // record + submit per frame (before the wait)
    // The RHI loop only: recording alone (cpu_ms less the submit; on GL the submit replays the
    // recorded stream into GL calls, on Vulkan it is vkQueueSubmit). Empty for the raw loops.
    std::vector<double> record_ms;
    std::vector<double> gpu_ms;    // GPU time of the pass per frame
    std::vector<double> frame_ms;  // whole frame incl. waiting, per frame
    bool gpu_wall_clock = false;   // GL on a software rasterizer: wall clock around glFinish
    uint32_t draws = 0;            // draw calls per frame
    uint64_t triangles = 0;        // per frame
    // no_driver: the stubs' calls per frame, by entry point (the RHI's replay against the raw loop's).
    std::vector<std::pair<std::string, double>> calls_per_frame;
};

// GLSL 4.60 for Vulkan / the RHI (compiled to SPIR-V by the project's glslang front end).
extern const char* const kGridVertexVk;
extern const char* const kGridFragmentVk;
// GLSL 4.50 for the raw GL loop.
extern const char* const kGridVertexGl;
extern const char* const kGridFragmentGl;

GridResult run_raw_vulkan(const GridCase& c);
GridResult run_raw_gl(const GridCase& c);
// The raw loop of GridCase::no_driver: raw-rhicalls' calls, made to the GL backend's stubs.
GridResult run_raw_stubs(const GridCase& c);
// Built where the WebGPU backend is (HM_HAVE_WEBGPU); elsewhere it throws, saying so.
GridResult run_raw_webgpu(const GridCase& c);
// `backend` Null isolates the validation layer's own cost per call (the null backend does
// nothing per draw).
GridResult run_rhi_grid(const GridCase& c, rhi::Backend backend);

}  // namespace hm::bench
