// The GL backend's context providers as a public seam: a program that makes its own GL calls
// (bench/raw_gl.cpp, the raw baseline of the RHI's cost) takes its context from the same
// providers as the backend, without reaching into rhi_gl/src. The provider is picked at run time
// (DeviceDesc::gl_context) so one binary runs on a CPU box (OSMesa or EGL on llvmpipe), on the
// GPU machine (EGL device platform, no OSMesa installed) and on a desktop (a GLFW window).
#pragma once

#include <memory>

#include "hm/rhi/types.h"

namespace hm::gl {

// A GL 4.5 core context, current on the calling thread for the object's lifetime.
class Context {
public:
    virtual ~Context() = default;
    // "osmesa" / "egl" / "external": DeviceInfo::context and every message about the provider.
    virtual const char* kind() const = 0;
    // An entry point of this context (glGetString, glCreateBuffers, ...), or null.
    virtual void* get_proc_address(const char* name) const = 0;
};

// Creates and makes current the context desc.gl_context names. Throws rhi::Error naming the
// provider, the reason, and the alternatives (other providers, --backend vulkan).
std::unique_ptr<Context> create_context(const rhi::DeviceDesc& desc);

}  // namespace hm::gl
