// The OpenGL 4.5 core backend. Context from OSMesa, EGL (surfaceless / device) or an external
// window, chosen at run time (libOSMesa is loaded with dlopen, so it need not exist).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "hm/rhi/device.h"

namespace hm::gl {

// Throws rhi::Error when the requested context provider cannot start (message suggests the
// other providers and --backend vulkan).
std::unique_ptr<rhi::Device> create_device(const rhi::DeviceDesc& desc);

// For timing the backend's own cost without the driver's (bench/, issue 34). While on, the entry
// points that a submission's replay calls for state, bindings, uniforms, clears, draws and
// dispatches are no-op stubs that count their calls; fences, queries, glFlush / glFinish and
// object creation stay real. The device's record of what GL holds (uniforms, bindings) goes
// stale: use it for timing only afterwards. Throws rhi::Error if `device` is not a GL device.
void set_stubbed_frame_calls(rhi::Device& device, bool on);
// The calls made to the stubs since they were last switched on, by entry point ("glDrawArrays...").
std::vector<std::pair<std::string, uint64_t>> stubbed_calls();
// The bits of each glMemoryBarrier made to the stubs since they were switched on, in order
// (what a pass or a transfer waits for, issue 34).
std::vector<uint32_t> stubbed_barrier_bits();
// The stub of one entry point ("glProgramUniform4uiv"), for a raw loop that calls the same no-op
// functions; null for an entry point that set_stubbed_frame_calls leaves real.
void* stub_proc_address(const char* name);

}  // namespace hm::gl
