#include "hm/frontend/device_options.h"

#include <cstdio>

namespace hm::frontend {

void print_device(const rhi::Device& device) {
    const auto& info = device.info();
    std::printf("device: %s | %s | %s (%s)\n", rhi::to_string(info.backend), info.api_version.c_str(), info.device_name.c_str(),
                info.context.c_str());
}

std::string device_label(const rhi::Device& device) {
    const auto& i = device.info();
    return i.device_name + " / " + i.api_version + " / " + i.driver;
}

}  // namespace hm::frontend
