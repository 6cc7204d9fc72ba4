// What every program (hm_render, hm_viewer, hm_bench, hm_sweep) says about its device: the
// words of --backend and --gl-context, and the lines it prints about the device it opened.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "hm/rhi/device.h"

namespace hm::frontend {

// The backends.def entries marked for programs, in its order (a backend this build lacks says so
// when the device is made).
inline const std::vector<std::pair<std::string, rhi::Backend>> kBackendChoices = [] {
    std::vector<std::pair<std::string, rhi::Backend>> choices;
#define HM_BACKEND(Enum, name, ns, build, programs) \
    if (programs) choices.push_back({#name, rhi::Backend::Enum});
#include "hm/rhi/backends.def"
#undef HM_BACKEND
    return choices;
}();
// "vulkan|gl|webgpu": the words of kBackendChoices, for --help.
inline std::string backend_words(const char* separator = "|") {
    std::string words;
    for (const auto& [word, backend] : kBackendChoices) words += (words.empty() ? "" : separator) + word;
    return words;
}
inline const std::vector<std::pair<std::string, rhi::GlContext>> kGlContextChoices = {{"osmesa", rhi::GlContext::Osmesa},
                                                                                      {"egl", rhi::GlContext::Egl}};

// The "device: BACKEND | API VERSION | NAME (CONTEXT)" line, on stdout.
void print_device(const rhi::Device& device);
// "NAME / API VERSION / DRIVER": the device column of the benchmarks' tables.
std::string device_label(const rhi::Device& device);

}  // namespace hm::frontend
