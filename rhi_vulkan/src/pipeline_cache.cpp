// The VkPipelineCache behind every pipeline, and its file (rhi::PipelineCacheFile): the
// driver's data is handed back to it only inside an envelope that proved it whole and written
// for this driver and device, and whose own VkPipelineCacheHeaderVersionOne names this device.
#include <cstdio>
#include <cstring>

#include "vk_internal.h"

namespace hm::vk {
namespace {

std::string hex(const uint8_t* bytes, size_t n) {
    std::string s;
    char buf[3];
    for (size_t i = 0; i < n; ++i) {
        std::snprintf(buf, sizeof buf, "%02x", bytes[i]);
        s += buf;
    }
    return s;
}

std::string identity_of(const VkPhysicalDeviceProperties& p, const std::string& driver) {
    char ids[96];
    std::snprintf(ids, sizeof ids, "vendor 0x%04x device 0x%04x driverVersion 0x%08x", p.vendorID, p.deviceID, p.driverVersion);
    return std::string("Vulkan | ") + p.deviceName + " | " + ids + " | " + driver + " | pipelineCacheUUID " +
           hex(p.pipelineCacheUUID, VK_UUID_SIZE);
}

// The driver's own header (Vulkan spec, "Pipeline Cache Header"), checked before the driver
// sees the data: a checksum proves the bytes are ours, this proves they are this device's.
std::string driver_header_problem(const std::vector<std::byte>& data, const VkPhysicalDeviceProperties& p) {
    if (data.size() < sizeof(VkPipelineCacheHeaderVersionOne)) return "the driver data is shorter than a VkPipelineCacheHeaderVersionOne";
    VkPipelineCacheHeaderVersionOne h;
    std::memcpy(&h, data.data(), sizeof h);
    if (h.headerVersion != VK_PIPELINE_CACHE_HEADER_VERSION_ONE || h.headerSize < sizeof h) return "the driver data has an unknown header";
    if (h.vendorID != p.vendorID || h.deviceID != p.deviceID || std::memcmp(h.pipelineCacheUUID, p.pipelineCacheUUID, VK_UUID_SIZE) != 0)
        return "the driver data names another device (vendor, device or pipelineCacheUUID)";
    return {};
}

}  // namespace

void VulkanDevice::open_pipeline_cache(const rhi::DeviceDesc& desc) {
    rhi::PipelineCacheStatus& status = info_.pipeline_cache;
    if (desc.pipeline_cache_dir.empty()) {
        // Off means off: pipelines are created without a cache object, as before the cache existed.
        status.note = "off (DeviceDesc::pipeline_cache_dir is empty)";
        return;
    }
    cache_file_.emplace(desc.pipeline_cache_dir, "vulkan", identity_of(physical_props_, info_.driver));
    status.path = cache_file_->path();
    std::vector<std::byte> initial;
    std::string problem;
    if (auto payload = cache_file_->load(problem)) {
        problem = driver_header_problem(*payload, physical_props_);
        if (problem.empty())
            initial = std::move(*payload);
        else
            problem = cache_file_->path() + ": " + problem + "; ignored, pipelines are built from source (the file is replaced at exit)";
    }
    if (!problem.empty()) {
        status.note = problem;
        add_message(rhi::MessageSeverity::Warning, rhi::MessageType::Other, "Vulkan pipeline cache: " + problem);
    }
    VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
    ci.initialDataSize = initial.size();
    ci.pInitialData = initial.data();
    VkResult r = vkCreatePipelineCache(device_, &ci, nullptr, &pipeline_cache_);
    if (r != VK_SUCCESS && !initial.empty()) {
        add_message(rhi::MessageSeverity::Warning, rhi::MessageType::Other,
                    "Vulkan pipeline cache: the driver refused " + cache_file_->path() + " (" + result_string(r) +
                        "); starting from an empty cache");
        initial.clear();
        ci.initialDataSize = 0;
        ci.pInitialData = nullptr;
        r = vkCreatePipelineCache(device_, &ci, nullptr, &pipeline_cache_);
    }
    check(r, "vkCreatePipelineCache", "device pipeline cache");
    status.loaded = !initial.empty();
    status.loaded_bytes = initial.size();
}

void VulkanDevice::save_pipeline_cache() {
    if (!pipeline_cache_) return;
    size_t size = 0;
    std::vector<std::byte> data;
    VkResult r = vkGetPipelineCacheData(device_, pipeline_cache_, &size, nullptr);
    if (r == VK_SUCCESS) {
        data.resize(size);
        r = vkGetPipelineCacheData(device_, pipeline_cache_, &size, data.data());
        data.resize(size);
    }
    vkDestroyPipelineCache(device_, pipeline_cache_, nullptr);
    pipeline_cache_ = VK_NULL_HANDLE;
    std::string problem;
    if (r != VK_SUCCESS)
        problem = std::string("pipeline cache: vkGetPipelineCacheData failed: ") + result_string(r) + "; nothing cached";
    else
        cache_file_->store(data, problem);
    // The device is going away: nobody will call take_messages() again.
    if (!problem.empty()) std::fprintf(stderr, "warning: Vulkan %s\n", problem.c_str());
}

}  // namespace hm::vk
