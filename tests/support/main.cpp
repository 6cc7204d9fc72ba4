// The one Catch2 main of every test executable.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>

namespace {
// LeakSanitizer reports at exit, after the Vulkan loader, libEGL and the GL backend have
// dlclose'd the drivers and the validation layer: their frames would print as "<unknown module>"
// and no suppression (tests/reliability/lsan.supp) could name the library a leak is in. Opening
// them once more with RTLD_NODELETE keeps them mapped to the end, so every frame is named.
// A library that is not installed is simply skipped.
[[maybe_unused]] const bool kDriversKeptMapped = [] {
    for (const char* lib : {"libVkLayer_khronos_validation.so", "libvulkan_lvp.so", "libOSMesa.so.8",
                            "/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so", "libEGL_mesa.so.0"})
        dlopen(lib, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    return true;
}();
}  // namespace
#endif
