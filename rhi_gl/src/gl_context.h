// Where the GL context comes from. The provider is picked at run time (DeviceDesc::gl_context)
// so one binary runs on a CPU box (OSMesa or EGL on llvmpipe), on the GPU machine (EGL device
// platform, no OSMesa installed) and on a desktop (a GLFW window owns the context).
#pragma once

#include <memory>
#include <string>

#include "gl_api.h"
#include "hm/rhi/types.h"

namespace hm::gl {

// A GL 4.5 core context, current on the calling thread for the object's lifetime.
class Context {
public:
    virtual ~Context() = default;
    // "osmesa" / "egl" / "external": DeviceInfo::context and every message about the provider.
    virtual const char* kind() const = 0;
    virtual void* get_proc_address(const char* name) const = 0;
};

// Creates and makes current the context desc.gl_context names. Throws rhi::Error naming the
// provider, the reason, and the alternatives (other providers, --backend vulkan).
std::unique_ptr<Context> create_context(const rhi::DeviceDesc& desc);

// The text appended to every provider failure.
std::string provider_alternatives(rhi::GlContext failed);

}  // namespace hm::gl
