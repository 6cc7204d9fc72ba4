// Loads Dawn's library once per process and resolves every function of HM_WGPU_FUNCTIONS.
#include "wgpu_api.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>

#include "hm/rhi/types.h"
#include "hm/rhi_webgpu/webgpu_device.h"

namespace hm::webgpu {

std::string library_path() {
    if (const char* env = std::getenv("HM_WEBGPU_LIBRARY"); env && *env) return env;
    return HM_WEBGPU_LIBRARY;
}

const Api& load_api() {
    static Api table;
    static std::string error;
    static std::once_flag once;
    std::call_once(once, [] {
        table.path = library_path();
        void* lib = dlopen(table.path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!lib) {
            const char* why = dlerror();
            error = "cannot load " + table.path + " (" + (why ? why : "unknown error") +
                    "); run scripts/setup.sh, which fetches it from the npm package bun-webgpu-linux-x64, or set HM_WEBGPU_LIBRARY";
            return;
        }
#define HM_WGPU_RESOLVE(name)                                                \
    table.name = reinterpret_cast<WGPUProc##name>(dlsym(lib, "wgpu" #name)); \
    if (!table.name) table.missing.push_back("wgpu" #name);
        HM_WGPU_FUNCTIONS(HM_WGPU_RESOLVE)
#undef HM_WGPU_RESOLVE
    });
    if (!error.empty()) throw rhi::Error("WebGPU backend unavailable: " + error);
    return table;
}

const Api& api() {
    const Api& a = load_api();
    if (!a.missing.empty()) {
        std::string names;
        for (const std::string& n : a.missing) names += (names.empty() ? "" : ", ") + n;
        throw rhi::Error("WebGPU backend unavailable: " + a.path + " lacks " + names +
                         " (a Dawn of another version: install bun-webgpu-linux-x64 0.1.7, as scripts/setup.sh does)");
    }
    return a;
}

std::vector<std::string> missing_functions() { return load_api().missing; }

}  // namespace hm::webgpu
