#include "gl_api.h"

#include "hm/rhi/types.h"

namespace hm::gl {

GlApi load_gl_api(const GetProcAddress& get_proc, const std::string& provider) {
    GlApi api;
#define HM_GL_LOAD(name, upper)                                                                \
    api.name = reinterpret_cast<PFNGL##upper##PROC>(get_proc("gl" #name));                     \
    if (!api.name)                                                                             \
        throw rhi::Error(rhi::ErrorCode::Driver, "GL backend (" + provider +                   \
                                                     "): the driver does not provide gl" #name \
                                                     " (OpenGL 4.5 core needs it). Try another GL context provider or --backend vulkan.");
    HM_GL_FUNCTIONS(HM_GL_LOAD)
#undef HM_GL_LOAD
    return api;
}

}  // namespace hm::gl
