// What every program (hm_render, hm_viewer, hm_bench, hm_sweep) says about its device: the
// words of --backend and --gl-context, and the lines it prints about the device it opened.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "hm/rhi/device.h"

namespace hm::apps {

inline const std::vector<std::pair<std::string, rhi::Backend>> kBackendChoices = {{"vulkan", rhi::Backend::Vulkan},
                                                                                  {"gl", rhi::Backend::GL}};
inline const std::vector<std::pair<std::string, rhi::GlContext>> kGlContextChoices = {{"osmesa", rhi::GlContext::Osmesa},
                                                                                      {"egl", rhi::GlContext::Egl}};

// The "device: BACKEND | API VERSION | NAME (CONTEXT)" line, on stdout.
void print_device(const rhi::Device& device);
// "NAME / API VERSION / DRIVER": the device column of the benchmarks' tables.
std::string device_label(const rhi::Device& device);

}  // namespace hm::apps
