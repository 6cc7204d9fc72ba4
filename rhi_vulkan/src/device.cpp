// Instance, physical/logical device, submission, deferred destruction, uploads and readbacks.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <type_traits>

#include "hm/rhi_vulkan/vulkan_device.h"
#include "vk_internal.h"

namespace hm::vk {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
// Lavapipe forwards this from its SPIR-V front end (vk_nir.c) for glslang's invariant
// gl_Position; spirv-val accepts the module (PLATFORM.md). The only message we drop.
constexpr const char* kLavapipeFalseWarning = "Decoration not allowed on struct members: SpvDecorationInvariant";
constexpr const char* kTryGl = "; try --backend gl";

bool has_extension(const std::vector<VkExtensionProperties>& list, const char* name) {
    return std::any_of(list.begin(), list.end(), [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

std::vector<VkExtensionProperties> instance_extensions(const char* layer) {
    uint32_t n = 0;
    if (vkEnumerateInstanceExtensionProperties(layer, &n, nullptr) != VK_SUCCESS) return {};
    std::vector<VkExtensionProperties> out(n);
    vkEnumerateInstanceExtensionProperties(layer, &n, out.data());
    out.resize(n);
    return out;
}

std::string version_string(uint32_t v) {
    return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
           std::to_string(VK_API_VERSION_PATCH(v));
}

}  // namespace

VkBool32 VKAPI_PTR debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT types,
                                  const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* device = static_cast<VulkanDevice*>(user);
    std::string text = data && data->pMessage ? data->pMessage : "(no message)";
    if (text.find(kLavapipeFalseWarning) != std::string::npos) return VK_FALSE;
    const auto sev = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)     ? rhi::MessageSeverity::Error
                     : (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) ? rhi::MessageSeverity::Warning
                                                                                    : rhi::MessageSeverity::Info;
    // A message of the validation layer proper wins over a performance one; the rest (driver,
    // loader) is "other". Tests report performance notes without failing on them.
    const auto type = (types & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT)    ? rhi::MessageType::Validation
                      : (types & VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT) ? rhi::MessageType::Performance
                                                                                  : rhi::MessageType::Other;
    device->add_message(sev, type, "Vulkan: " + text);
    return VK_FALSE;
}

VulkanDevice::VulkanDevice(const rhi::DeviceDesc& desc) {
    info_.backend = rhi::Backend::Vulkan;
    info_.context = desc.window ? "window" : "headless";
    info_.presentable = desc.window.has_value();
    try {
        create_instance(desc);
        pick_physical_device(desc);
        create_logical_device(desc);
        open_pipeline_cache(desc);
    } catch (...) {
        // The destructor does not run for a throwing constructor: free what exists.
        if (pipeline_cache_) vkDestroyPipelineCache(device_, pipeline_cache_, nullptr);
        if (device_) vkDestroyDevice(device_, nullptr);
        if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
        if (messenger_) {
            auto destroy =
                reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
            if (destroy) destroy(instance_, messenger_, nullptr);
        }
        if (instance_) vkDestroyInstance(instance_, nullptr);
        throw;
    }
}

void VulkanDevice::create_instance(const rhi::DeviceDesc& desc) {
    uint32_t loader_version = 0;
    if (vkEnumerateInstanceVersion(&loader_version) != VK_SUCCESS || loader_version < VK_API_VERSION_1_3) {
        fail("Vulkan: the Vulkan loader supports only " + version_string(loader_version) + ", Vulkan 1.3 is required" + kTryGl);
    }

    std::vector<const char*> layers;
    std::vector<const char*> extensions;
    const auto available = instance_extensions(nullptr);
    bool validation_features = false;
    if (desc.validation) {
        uint32_t n = 0;
        vkEnumerateInstanceLayerProperties(&n, nullptr);
        std::vector<VkLayerProperties> props(n);
        vkEnumerateInstanceLayerProperties(&n, props.data());
        bool found = std::any_of(props.begin(), props.end(),
                                 [](const VkLayerProperties& p) { return std::strcmp(p.layerName, kValidationLayer) == 0; });
        if (!found) {
            fail(
                "Vulkan: validation was requested but VK_LAYER_KHRONOS_validation is not installed "
                "(apt-get install vulkan-validationlayers), or run without validation");
        }
        layers.push_back(kValidationLayer);
        if (has_extension(instance_extensions(kValidationLayer), VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME)) {
            extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
            validation_features = true;
        }
    }
    // debug_utils gives labels and object names for tools even without validation.
    caps_.debug_utils = has_extension(available, VK_EXT_DEBUG_UTILS_EXTENSION_NAME) ||
                        (desc.validation && has_extension(instance_extensions(kValidationLayer), VK_EXT_DEBUG_UTILS_EXTENSION_NAME));
    if (caps_.debug_utils) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (desc.window) {
        extensions.push_back(VK_KHR_SURFACE_EXTENSION_NAME);
        static const std::vector<std::string> none;
        // A reference, not a copy: `extensions` keeps c_str() pointers into these strings.
        const std::vector<std::string>& wanted = desc.window->vulkan ? desc.window->vulkan->instance_extensions : none;
        for (const auto& e : wanted) {
            if (std::none_of(extensions.begin(), extensions.end(), [&](const char* x) { return e == x; })) {
                extensions.push_back(e.c_str());
            }
        }
    }

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "himalaya";
    app.pEngineName = "himalaya";
    app.apiVersion = VK_API_VERSION_1_3;

    VkDebugUtilsMessengerCreateInfoEXT messenger_info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = debug_callback;
    messenger_info.pUserData = this;

    VkValidationFeatureEnableEXT sync_validation = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = &sync_validation;

    VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ci.pApplicationInfo = &app;
    ci.enabledLayerCount = uint32_t(layers.size());
    ci.ppEnabledLayerNames = layers.data();
    ci.enabledExtensionCount = uint32_t(extensions.size());
    ci.ppEnabledExtensionNames = extensions.data();
    // Chained so that messages during vkCreateInstance/vkDestroyInstance are caught too.
    const void* chain = nullptr;
    if (caps_.debug_utils && desc.validation) {
        messenger_info.pNext = chain;
        chain = &messenger_info;
    }
    if (validation_features && desc.sync_validation) {
        features.pNext = chain;
        chain = &features;
    }
    ci.pNext = chain;
    VkResult r = vkCreateInstance(&ci, nullptr, &instance_);
    if (r != VK_SUCCESS) {
        fail(std::string("Vulkan: vkCreateInstance failed: ") + result_string(r) +
             " (no Vulkan 1.3 driver installed, or a window extension is missing)" + kTryGl);
    }

    if (caps_.debug_utils) {
        if (desc.validation) {
            auto create =
                reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
            messenger_info.pNext = nullptr;
            if (create) check(create(instance_, &messenger_info, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT", "device");
        }
        cmd_begin_label =
            reinterpret_cast<PFN_vkCmdBeginDebugUtilsLabelEXT>(vkGetInstanceProcAddr(instance_, "vkCmdBeginDebugUtilsLabelEXT"));
        cmd_end_label = reinterpret_cast<PFN_vkCmdEndDebugUtilsLabelEXT>(vkGetInstanceProcAddr(instance_, "vkCmdEndDebugUtilsLabelEXT"));
        set_object_name_fn_ =
            reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(vkGetInstanceProcAddr(instance_, "vkSetDebugUtilsObjectNameEXT"));
    }

    if (desc.window) {
        if (!desc.window->vulkan || !desc.window->vulkan->create_surface) fail("Vulkan: WindowSystem::vulkan (create_surface) is not set");
        surface_ = reinterpret_cast<VkSurfaceKHR>(desc.window->vulkan->create_surface(instance_));
        if (!surface_) fail("Vulkan: the window system could not create a VkSurfaceKHR" + std::string(kTryGl));
    }
}

void VulkanDevice::pick_physical_device(const rhi::DeviceDesc& desc) {
    uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance_, &n, nullptr);
    std::vector<VkPhysicalDevice> all(n);
    vkEnumeratePhysicalDevices(instance_, &n, all.data());
    all.resize(n);

    struct Candidate {
        VkPhysicalDevice device;
        VkPhysicalDeviceProperties props;
        uint32_t family;
    };
    std::vector<Candidate> usable;
    std::string rejected;
    for (VkPhysicalDevice pd : all) {
        VkPhysicalDeviceProperties props;
        vkGetPhysicalDeviceProperties(pd, &props);
        if (props.apiVersion < VK_API_VERSION_1_3) {
            rejected += std::string(" ") + props.deviceName + " (Vulkan " + version_string(props.apiVersion) + ")";
            continue;
        }
        uint32_t qn = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(pd, &qn, nullptr);
        std::vector<VkQueueFamilyProperties> families(qn);
        vkGetPhysicalDeviceQueueFamilyProperties(pd, &qn, families.data());
        std::optional<uint32_t> family;
        for (uint32_t i = 0; i < qn && !family; ++i) {
            const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
            if ((families[i].queueFlags & need) != need) continue;
            if (surface_) {
                VkBool32 present = VK_FALSE;
                vkGetPhysicalDeviceSurfaceSupportKHR(pd, i, surface_, &present);
                if (!present) continue;
            }
            family = i;
        }
        if (!family) {
            rejected += std::string(" ") + props.deviceName + " (no graphics+compute" + (surface_ ? "+present" : "") + " queue)";
            continue;
        }
        usable.push_back({pd, props, *family});
    }
    if (usable.empty()) {
        fail("Vulkan: no Vulkan 1.3 device found" + (rejected.empty() ? std::string() : "; rejected:" + rejected) + kTryGl);
    }

    const Candidate* pick = nullptr;
    if (!desc.adapter.empty()) {
        for (const auto& c : usable) {
            if (std::string(c.props.deviceName).find(desc.adapter) != std::string::npos) {
                pick = &c;
                break;
            }
        }
        if (!pick) {
            std::string names;
            for (const auto& c : usable) names += std::string(" '") + c.props.deviceName + "'";
            fail("Vulkan: no device name contains '" + desc.adapter + "'; available:" + names + kTryGl);
        }
    }
    if (!pick) {
        for (const auto& c : usable) {
            if (c.props.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU) {
                pick = &c;
                break;
            }
        }
    }
    if (!pick) pick = &usable.front();
    physical_ = pick->device;
    queue_family_ = pick->family;
    vkGetPhysicalDeviceMemoryProperties(physical_, &memory_props_);

    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceDepthStencilResolveProperties resolve{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DEPTH_STENCIL_RESOLVE_PROPERTIES};
    VkPhysicalDeviceDescriptorIndexingProperties indexing{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DESCRIPTOR_INDEXING_PROPERTIES};
    VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
    props2.pNext = &driver;
    driver.pNext = &resolve;
    resolve.pNext = &indexing;
    vkGetPhysicalDeviceProperties2(physical_, &props2);
    const auto& props = props2.properties;
    physical_props_ = props;
    info_.api_version = "Vulkan " + version_string(props.apiVersion);
    info_.device_name = props.deviceName;
    info_.driver = std::string(driver.driverName) + " " + driver.driverInfo;
    info_.software = props.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
    info_.max_texture_units = props.limits.maxPerStageDescriptorSamplers;
    info_.max_texture_size = props.limits.maxImageDimension2D;
    info_.subpixel_bits = props.limits.subPixelPrecisionBits;
    // A texture array's set is update-after-bind (resources.cpp), so these limits hold it and
    // every other set of a pipeline (the plain limits, SwiftShader's 64 samplers, only the others).
    caps_.max_stage_sampled_images =
        std::min({indexing.maxPerStageDescriptorUpdateAfterBindSamplers, indexing.maxPerStageDescriptorUpdateAfterBindSampledImages,
                  indexing.maxPerStageUpdateAfterBindResources, indexing.maxDescriptorSetUpdateAfterBindSamplers,
                  indexing.maxDescriptorSetUpdateAfterBindSampledImages});
    // VkSampleCountFlagBits are the counts themselves (VK_SAMPLE_COUNT_4_BIT = 4).
    info_.color_sample_counts = props.limits.framebufferColorSampleCounts & rhi::kKnownSampleCounts;
    info_.depth_sample_counts = props.limits.framebufferDepthSampleCounts & rhi::kKnownSampleCounts;
    // Depth-stencil resolve is core in Vulkan 1.2 (the device needs 1.3); SAMPLE_ZERO is the
    // RHI's rule and required of every implementation, checked all the same.
    info_.depth_resolve = (resolve.supportedDepthResolveModes & VK_RESOLVE_MODE_SAMPLE_ZERO_BIT) != 0;
    caps_.timestamp_period_ns = props.limits.timestampPeriod;
    caps_.max_anisotropy = props.limits.maxSamplerAnisotropy;

    uint32_t qn = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &qn, nullptr);
    std::vector<VkQueueFamilyProperties> families(qn);
    vkGetPhysicalDeviceQueueFamilyProperties(physical_, &qn, families.data());
    caps_.timestamp_valid_bits = families[queue_family_].timestampValidBits;
}

void VulkanDevice::create_logical_device(const rhi::DeviceDesc& desc) {
    VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
    VkPhysicalDeviceFeatures2 f2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    f2.pNext = &f13;
    f13.pNext = &f12;
    f12.pNext = &f11;
    vkGetPhysicalDeviceFeatures2(physical_, &f2);
    if (!f13.dynamicRendering || !f13.synchronization2) {
        fail("Vulkan: '" + info_.device_name + "' lacks dynamicRendering or synchronization2" + kTryGl);
    }
    info_.bc_compression = f2.features.textureCompressionBC;
    // Texture arrays (BindingLayoutEntry::array_count): runtime-sized, partially bound,
    // update-after-bind (for its larger limits), indexed non-uniformly; 64 of the limit stay for
    // the pipeline's other bindings.
    info_.bindless = f12.runtimeDescriptorArray && f12.descriptorBindingPartiallyBound && f12.shaderSampledImageArrayNonUniformIndexing &&
                     f12.descriptorBindingSampledImageUpdateAfterBind && caps_.max_stage_sampled_images > 128;
    info_.max_bindless_textures = info_.bindless ? caps_.max_stage_sampled_images - 64 : 0;
    info_.bindless_note = info_.bindless ? "descriptor indexing" : "no descriptor indexing";
    caps_.depth_clamp = f2.features.depthClamp;
    info_.depth_clamp = caps_.depth_clamp;
    caps_.anisotropy = f2.features.samplerAnisotropy;
    info_.max_anisotropy = caps_.anisotropy ? caps_.max_anisotropy : 1.0f;
    // A count past one record needs multiDrawIndirect too (maxDrawCount <= 1 without it).
    info_.draw_indirect_count = f12.drawIndirectCount && f2.features.multiDrawIndirect;
    info_.indirect_first_instance = f2.features.drawIndirectFirstInstance;
    rhi::apply_known_driver_defects(info_, desc);
    // A Vulkan-level workaround, so it lives here (write_texture): see cube_blit_refresh_.
    cube_blit_refresh_ = info_.device_name.find("SwiftShader") != std::string::npos;
    if (cube_blit_refresh_)
        info_.driver_notes.push_back(
            "SwiftShader prepares cube-map face borders only for draws and blits, not compute: uploaded cube "
            "levels are refreshed with a blit (rhi_vulkan write_texture)");

    // Enable only what the renderer uses, and only where present (all optional except the 1.3 pair).
    const VkPhysicalDeviceFeatures& have = f2.features;
    VkPhysicalDeviceFeatures want{};
    want.depthClamp = have.depthClamp;
    want.samplerAnisotropy = have.samplerAnisotropy;
    want.textureCompressionBC = have.textureCompressionBC;
    want.independentBlend = have.independentBlend;
    want.imageCubeArray = have.imageCubeArray;
    want.fragmentStoresAndAtomics = have.fragmentStoresAndAtomics;
    want.vertexPipelineStoresAndAtomics = have.vertexPipelineStoresAndAtomics;
    want.shaderStorageImageWriteWithoutFormat = have.shaderStorageImageWriteWithoutFormat;
    want.shaderClipDistance = have.shaderClipDistance;
    want.depthBiasClamp = have.depthBiasClamp;
    want.fillModeNonSolid = have.fillModeNonSolid;
    want.multiDrawIndirect = have.multiDrawIndirect;
    want.drawIndirectFirstInstance = have.drawIndirectFirstInstance;

    VkPhysicalDeviceVulkan13Features e13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    e13.dynamicRendering = VK_TRUE;
    e13.synchronization2 = VK_TRUE;
    // Relaxed vertex->fragment interface matching: a depth-only fragment stage may ignore
    // outputs of a shared vertex shader without a performance warning.
    e13.maintenance4 = f13.maintenance4;
    VkPhysicalDeviceVulkan11Features e11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES};
    e11.shaderDrawParameters = f11.shaderDrawParameters;  // gl_BaseInstance / gl_DrawID
    VkPhysicalDeviceVulkan12Features e12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    e12.drawIndirectCount = info_.draw_indirect_count;  // draw_indexed_indirect_count
    e12.runtimeDescriptorArray = info_.bindless;        // texture arrays (bindless)
    e12.descriptorBindingPartiallyBound = info_.bindless;
    e12.shaderSampledImageArrayNonUniformIndexing = info_.bindless;
    e12.descriptorBindingSampledImageUpdateAfterBind = info_.bindless;
    e13.pNext = &e12;
    e12.pNext = &e11;
    VkPhysicalDeviceFeatures2 enable{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    enable.features = want;
    enable.pNext = &e13;

    float priority = 1.0f;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = queue_family_;
    qci.queueCount = 1;
    qci.pQueuePriorities = &priority;

    std::vector<const char*> extensions;
    if (desc.window) extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);

    VkDeviceCreateInfo ci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    ci.pNext = &enable;
    ci.queueCreateInfoCount = 1;
    ci.pQueueCreateInfos = &qci;
    ci.enabledExtensionCount = uint32_t(extensions.size());
    ci.ppEnabledExtensionNames = extensions.data();
    VkResult r = vkCreateDevice(physical_, &ci, nullptr, &device_);
    if (r != VK_SUCCESS) {
        fail(std::string("Vulkan: vkCreateDevice failed for '") + info_.device_name + "': " + result_string(r) + kTryGl);
    }
    vkGetDeviceQueue(device_, queue_family_, 0, &queue_);
    auto load = [&](auto& f, const char* name) {
        f = reinterpret_cast<std::remove_reference_t<decltype(f)>>(vkGetDeviceProcAddr(device_, name));
        if (!f) fail(std::string("Vulkan: '") + info_.device_name + "' gives no " + name + kTryGl);
    };
    load(command_fns_.bind_pipeline, "vkCmdBindPipeline");
    load(command_fns_.bind_descriptor_sets, "vkCmdBindDescriptorSets");
    load(command_fns_.push_constants, "vkCmdPushConstants");
    load(command_fns_.bind_vertex_buffers, "vkCmdBindVertexBuffers");
    load(command_fns_.bind_index_buffer, "vkCmdBindIndexBuffer");
    load(command_fns_.draw, "vkCmdDraw");
    load(command_fns_.draw_indexed, "vkCmdDrawIndexed");
    load(command_fns_.dispatch, "vkCmdDispatch");
    load(command_fns_.draw_indirect, "vkCmdDrawIndirect");
    load(command_fns_.draw_indexed_indirect, "vkCmdDrawIndexedIndirect");
    load(command_fns_.dispatch_indirect, "vkCmdDispatchIndirect");
    if (info_.draw_indirect_count) load(command_fns_.draw_indexed_indirect_count, "vkCmdDrawIndexedIndirectCount");
    command_fns_.multi_draw_indirect = have.multiDrawIndirect;

    VkCommandPoolCreateInfo pci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    // Reset per buffer: retired recordings are recorded again (begin_recording).
    pci.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT | VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pci.queueFamilyIndex = queue_family_;
    check(vkCreateCommandPool(device_, &pci, nullptr, &command_pool_), "vkCreateCommandPool", "device");

    VkDescriptorSetLayoutCreateInfo empty{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    check(vkCreateDescriptorSetLayout(device_, &empty, nullptr, &empty_set_layout_), "vkCreateDescriptorSetLayout", "empty set layout");
}

VulkanDevice::~VulkanDevice() {
    if (device_) {
        vkDeviceWaitIdle(device_);
        retire(true);
        completed_serial_ = next_serial_;
        run_deferred();
        if (live_ != 0) {
            // Their destructors will call back into a dead device: a caller bug worth a loud note.
            std::fprintf(stderr, "hm::vk: device destroyed with %llu RHI objects still alive\n", static_cast<unsigned long long>(live_));
        }
        for (auto& rec : spare_recordings_) free_recording(*rec);
        save_pipeline_cache();
        for (VkDescriptorPool p : descriptor_pools_) vkDestroyDescriptorPool(device_, p, nullptr);
        vkDestroyDescriptorSetLayout(device_, empty_set_layout_, nullptr);
        vkDestroyCommandPool(device_, command_pool_, nullptr);
        vkDestroyDevice(device_, nullptr);
    }
    if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
    if (messenger_) {
        auto destroy =
            reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy) destroy(instance_, messenger_, nullptr);
    }
    if (instance_) vkDestroyInstance(instance_, nullptr);
}

// ---- objects -----------------------------------------------------------------------------------

std::unique_ptr<rhi::Buffer> VulkanDevice::do_create_buffer(const rhi::BufferDesc& desc) {
    return std::make_unique<VulkanBuffer>(*this, desc);
}
std::unique_ptr<rhi::Texture> VulkanDevice::do_create_texture(const rhi::TextureDesc& desc) {
    // The size limit (past it Vulkan's behaviour is undefined, not an error code) is checked once,
    // in the validation layer, against DeviceInfo::max_texture_size.
    return std::make_unique<VulkanTexture>(*this, desc);
}
std::unique_ptr<rhi::Sampler> VulkanDevice::do_create_sampler(const rhi::SamplerDesc& desc) {
    return std::make_unique<VulkanSampler>(*this, desc);
}
std::unique_ptr<rhi::Shader> VulkanDevice::do_create_shader(const rhi::ShaderDesc& desc) {
    return std::make_unique<VulkanShader>(*this, desc);
}
std::unique_ptr<rhi::BindGroupLayout> VulkanDevice::do_create_bind_group_layout(const rhi::BindGroupLayoutDesc& desc) {
    return std::make_unique<VulkanBindGroupLayout>(*this, desc);
}
std::unique_ptr<rhi::BindGroup> VulkanDevice::do_create_bind_group(const rhi::BindGroupDesc& desc) {
    return std::make_unique<VulkanBindGroup>(*this, desc);
}
std::unique_ptr<rhi::Pipeline> VulkanDevice::do_create_graphics_pipeline(const rhi::GraphicsPipelineDesc& desc) {
    return std::make_unique<VulkanPipeline>(*this, desc);
}
std::unique_ptr<rhi::Pipeline> VulkanDevice::do_create_compute_pipeline(const rhi::ComputePipelineDesc& desc) {
    return std::make_unique<VulkanPipeline>(*this, desc);
}
std::unique_ptr<rhi::Swapchain> VulkanDevice::do_create_swapchain(uint32_t width, uint32_t height, bool vsync) {
    return make_swapchain(*this, width, height, vsync);
}

uint32_t VulkanDevice::memory_type(uint32_t type_bits, rhi::Memory memory, const std::string& object) const {
    VkMemoryPropertyFlags need = 0, prefer = 0;
    switch (memory) {
        case rhi::Memory::GpuOnly: prefer = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT; break;
        case rhi::Memory::Upload: need = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT; break;
        case rhi::Memory::Readback:
            need = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
            prefer = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;  // CPU reads of uncached memory are slow
            break;
    }
    std::optional<uint32_t> fallback;
    for (uint32_t i = 0; i < memory_props_.memoryTypeCount; ++i) {
        if (!(type_bits & (1u << i))) continue;
        VkMemoryPropertyFlags f = memory_props_.memoryTypes[i].propertyFlags;
        if ((f & need) != need) continue;
        if ((f & prefer) == prefer) return i;
        if (!fallback) fallback = i;
    }
    if (!fallback) fail("Vulkan: no suitable memory type for '" + object + "'");
    return *fallback;
}

void VulkanDevice::set_object_name(VkObjectType type, uint64_t handle, const std::string& name) const {
    if (!set_object_name_fn_ || name.empty()) return;
    VkDebugUtilsObjectNameInfoEXT ni{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
    ni.objectType = type;
    ni.objectHandle = handle;
    ni.pObjectName = name.c_str();
    set_object_name_fn_(device_, &ni);
}

VkDescriptorSet VulkanDevice::allocate_descriptor_set(VkDescriptorSetLayout layout, VkDescriptorPool& pool, const std::string& name) {
    auto try_alloc = [&](VkDescriptorPool p, VkDescriptorSet& set) {
        VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        ai.descriptorPool = p;
        ai.descriptorSetCount = 1;
        ai.pSetLayouts = &layout;
        return vkAllocateDescriptorSets(device_, &ai, &set);
    };
    VkDescriptorSet set = VK_NULL_HANDLE;
    // Newest pool first: older ones are usually full.
    for (auto it = descriptor_pools_.rbegin(); it != descriptor_pools_.rend(); ++it) {
        VkResult r = try_alloc(*it, set);
        if (r == VK_SUCCESS) {
            pool = *it;
            return set;
        }
        if (r != VK_ERROR_OUT_OF_POOL_MEMORY && r != VK_ERROR_FRAGMENTED_POOL) {
            check(r, "vkAllocateDescriptorSets", name);
        }
        if (std::distance(descriptor_pools_.rbegin(), it) >= 1) break;  // don't scan every old pool
    }
    const VkDescriptorPoolSize sizes[] = {
        {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1024},
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1024},
        {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 2048},
        {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 512},
    };
    VkDescriptorPoolCreateInfo ci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    ci.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    ci.maxSets = 512;
    ci.poolSizeCount = uint32_t(std::size(sizes));
    ci.pPoolSizes = sizes;
    VkDescriptorPool p = VK_NULL_HANDLE;
    check(vkCreateDescriptorPool(device_, &ci, nullptr, &p), "vkCreateDescriptorPool", name);
    descriptor_pools_.push_back(p);
    check(try_alloc(p, set), "vkAllocateDescriptorSets", name);
    pool = p;
    return set;
}

// ---- submission and lifetime -------------------------------------------------------------------

std::unique_ptr<Recording> VulkanDevice::begin_recording() {
    std::unique_ptr<Recording> rec;
    if (!spare_recordings_.empty()) {
        rec = std::move(spare_recordings_.back());
        spare_recordings_.pop_back();
    } else {
        rec = std::make_unique<Recording>();
        try {
            VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
            ai.commandPool = command_pool_;
            ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
            ai.commandBufferCount = 1;
            check(vkAllocateCommandBuffers(device_, &ai, &rec->cmd), "vkAllocateCommandBuffers", "command list");
            VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
            check(vkCreateFence(device_, &fci, nullptr, &rec->fence), "vkCreateFence", "submission");
            if (caps_.timestamp_valid_bits > 0) {
                VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
                qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
                qi.queryCount = rhi::kMaxTimersPerList * 2;
                check(vkCreateQueryPool(device_, &qi, nullptr, &rec->queries), "vkCreateQueryPool", "command list timers");
            }
        } catch (...) {
            free_recording(*rec);
            throw;
        }
    }
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    // A recycled buffer was reset when its submission retired: it is in the initial state.
    if (VkResult r = vkBeginCommandBuffer(rec->cmd, &bi); r != VK_SUCCESS) {
        free_recording(*rec);
        check(r, "vkBeginCommandBuffer", "command list");
    }
    return rec;
}

void VulkanDevice::free_recording(Recording& rec) {
    if (rec.cmd) vkFreeCommandBuffers(device_, command_pool_, 1, &rec.cmd);
    if (rec.queries) vkDestroyQueryPool(device_, rec.queries, nullptr);
    if (rec.fence) vkDestroyFence(device_, rec.fence, nullptr);
    rec = {};
}

uint64_t VulkanDevice::submit_recording(std::unique_ptr<Recording> rec, VkSemaphore wait, VkSemaphore signal, rhi::SubmissionId id) {
    check(vkEndCommandBuffer(rec->cmd), "vkEndCommandBuffer", "command list");
    const VkFence fence = rec->fence;

    VkCommandBufferSubmitInfo cbi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    cbi.commandBuffer = rec->cmd;
    VkSemaphoreSubmitInfo wi{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    wi.semaphore = wait;
    wi.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    VkSemaphoreSubmitInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_SUBMIT_INFO};
    si.semaphore = signal;
    si.stageMask = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
    VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    submit.commandBufferInfoCount = 1;
    submit.pCommandBufferInfos = &cbi;
    submit.waitSemaphoreInfoCount = wait ? 1 : 0;
    submit.pWaitSemaphoreInfos = &wi;
    submit.signalSemaphoreInfoCount = signal ? 1 : 0;
    submit.pSignalSemaphoreInfos = &si;
    VkResult r = vkQueueSubmit2(queue_, 1, &submit, fence);
    if (r != VK_SUCCESS) {
        free_recording(*rec);
        check(r, "vkQueueSubmit2", "command list");
    }
    const uint64_t serial = next_serial_++;
    in_flight_.push_back({serial, std::move(rec), id});
    retire(false);
    return serial;
}

void VulkanDevice::do_submit(rhi::CommandList& commands, rhi::SubmissionId id) {
    auto& list = static_cast<VulkanCommandList&>(commands);
    submit_recording(list.finish(), take_pending_acquire(), VK_NULL_HANDLE, id);
}

void VulkanDevice::retire_one(InFlight& f) {
    if (f.id) {
        SubmissionResults& out = results_[f.id];
        for (const auto& rb : f.rec->readbacks) {
            out.readbacks.emplace_back(rb->size());
            std::memcpy(out.readbacks.back().data(), rb->mapped(), rb->size());
        }
        f.rec->readbacks.clear();
        const auto& names = f.rec->timer_names;
        if (!names.empty()) {
            std::vector<uint64_t> ticks(names.size() * 2);
            check(vkGetQueryPoolResults(device_, f.rec->queries, 0, uint32_t(ticks.size()), ticks.size() * sizeof(uint64_t), ticks.data(),
                                        sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
                  "vkGetQueryPoolResults", "timers");
            const uint64_t mask = caps_.timestamp_valid_bits >= 64 ? ~0ull : ((1ull << caps_.timestamp_valid_bits) - 1);
            for (size_t i = 0; i < names.size(); ++i) {
                const uint64_t delta = (ticks[2 * i + 1] - ticks[2 * i]) & mask;
                out.timers.push_back({names[i], double(delta) * caps_.timestamp_period_ns * 1e-6, rhi::TimerSource::GpuTimestamp});
            }
        }
        completed_id_ = f.id;
    }
    completed_serial_ = std::max(completed_serial_, f.serial);
    // Kept for the next list: the command buffer and the fence are reset here, once the GPU is
    // done with them (off the recording path, where the old code freed them), the queries by the
    // next list's vkCmdResetQueryPool.
    if (spare_recordings_.size() < kSpareRecordings && vkResetCommandBuffer(f.rec->cmd, 0) == VK_SUCCESS &&
        vkResetFences(device_, 1, &f.rec->fence) == VK_SUCCESS) {
        f.rec->timer_names.clear();
        spare_recordings_.push_back(std::move(f.rec));
    } else {
        free_recording(*f.rec);
    }
}

void VulkanDevice::discard_recording(std::unique_ptr<Recording> rec) {
    if (rec) free_recording(*rec);
}

void VulkanDevice::retire(bool block) {
    while (!in_flight_.empty()) {
        InFlight& f = in_flight_.front();
        if (block) {
            check(vkWaitForFences(device_, 1, &f.rec->fence, VK_TRUE, UINT64_MAX), "vkWaitForFences", "submission");
        } else if (vkGetFenceStatus(device_, f.rec->fence) != VK_SUCCESS) {
            break;
        }
        retire_one(f);
        in_flight_.pop_front();
    }
    run_deferred();
}

void VulkanDevice::wait_serial(uint64_t serial) {
    while (completed_serial_ < serial && !in_flight_.empty()) {
        InFlight& f = in_flight_.front();
        check(vkWaitForFences(device_, 1, &f.rec->fence, VK_TRUE, UINT64_MAX), "vkWaitForFences", "submission");
        retire_one(f);
        in_flight_.pop_front();
    }
    run_deferred();
}

void VulkanDevice::defer(std::function<void()> destroy) {
    // Everything submitted so far may still reference the object.
    deferred_.emplace_back(next_serial_ - 1, std::move(destroy));
}

void VulkanDevice::run_deferred() {
    while (!deferred_.empty() && deferred_.front().first <= completed_serial_) {
        auto fn = std::move(deferred_.front().second);
        deferred_.pop_front();
        fn();
    }
}

void VulkanDevice::do_wait_idle() {
    check(vkDeviceWaitIdle(device_), "vkDeviceWaitIdle", "device");
    retire(true);
}

bool VulkanDevice::do_wait(rhi::SubmissionId id, std::chrono::nanoseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (completed_id_ < id && !in_flight_.empty()) {
        InFlight& f = in_flight_.front();
        const auto left = std::max(std::chrono::nanoseconds(0), deadline - std::chrono::steady_clock::now());
        const VkResult r = vkWaitForFences(device_, 1, &f.rec->fence, VK_TRUE, uint64_t(left.count()));
        if (r == VK_TIMEOUT) return false;
        check(r, "vkWaitForFences", "submission " + std::to_string(id));
        retire_one(f);
        in_flight_.pop_front();
    }
    run_deferred();
    return true;
}

bool VulkanDevice::do_is_complete(rhi::SubmissionId id) {
    retire(false);
    return completed_id_ >= id;
}

rhi::Device::SubmissionResults VulkanDevice::do_collect(rhi::SubmissionId id) {
    auto it = results_.find(id);
    if (it == results_.end()) return {};
    SubmissionResults r = std::move(it->second);
    results_.erase(it);
    return r;
}

void VulkanDevice::add_message(rhi::MessageSeverity severity, rhi::MessageType type, std::string text) {
    std::lock_guard lock(messages_mutex_);
    messages_.push_back({severity, std::move(text), type});
}

std::vector<rhi::Message> VulkanDevice::do_take_messages() {
    std::lock_guard lock(messages_mutex_);
    return std::exchange(messages_, {});
}

std::unique_ptr<rhi::CommandList> VulkanDevice::do_begin_commands() { return std::make_unique<VulkanCommandList>(*this); }

void VulkanDevice::immediate(const std::function<void(VkCommandBuffer)>& record) {
    auto rec = begin_recording();
    emit_barriers(rec->cmd, {});
    record(rec->cmd);
    emit_barriers(rec->cmd, {});
    wait_serial(submit_recording(std::move(rec), VK_NULL_HANDLE, VK_NULL_HANDLE, 0));
}

// ---- uploads and readbacks ---------------------------------------------------------------------

void VulkanDevice::do_write_buffer(rhi::Buffer& buffer, uint64_t offset, std::span<const std::byte> data) {
    auto& b = static_cast<VulkanBuffer&>(buffer);
    if (b.mapped()) {
        std::memcpy(b.mapped() + offset, data.data(), data.size());
        return;
    }
    if (data.empty()) return;
    // Through one staging buffer of at most kStagingChunk bytes, reused chunk by chunk: a
    // whole-size one doubled a large upload's memory (10^6 instance records: 128 MB more).
    constexpr uint64_t kStagingChunk = uint64_t(16) << 20;
    const uint64_t chunk = std::min<uint64_t>(data.size(), kStagingChunk);
    RawBuffer staging(*this, chunk, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, rhi::Memory::Upload, b.name() + " (staging)");
    for (uint64_t done = 0; done < data.size(); done += chunk) {
        const uint64_t n = std::min<uint64_t>(chunk, data.size() - done);
        std::memcpy(staging.mapped(), data.data() + done, n);
        immediate([&](VkCommandBuffer cmd) {
            VkBufferCopy region{0, offset + done, n};
            vkCmdCopyBuffer(cmd, staging.handle(), b.handle(), 1, &region);
        });
    }
}

namespace {
VkBufferImageCopy copy_region(const VulkanTexture& t, uint32_t mip, uint32_t layer) {
    VkBufferImageCopy region{};
    region.imageSubresource = {t.aspect(), mip, layer, 1};
    region.imageExtent = {t.width(mip), t.height(mip), 1};
    return region;  // bufferRowLength 0: rows tightly packed
}
}  // namespace

void VulkanDevice::do_write_texture(rhi::Texture& texture, uint32_t mip, uint32_t layer, std::span<const std::byte> data) {
    auto& t = static_cast<VulkanTexture&>(texture);
    RawBuffer staging(*this, data.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, rhi::Memory::Upload, t.name() + " (staging)");
    std::memcpy(staging.mapped(), data.data(), data.size());
    // SwiftShader: does this write complete a cube level (the other five faces written)? Then
    // it gets the border refresh below, through a scratch texture made before recording
    // (creating a texture may submit work of its own) and freed when this call returns.
    std::unique_ptr<rhi::Texture> scratch_texture;
    if (cube_blit_refresh_ && t.desc().type == rhi::TextureType::Cube) {
        bool others = true;
        for (uint32_t f = 0; f < 6; ++f) others = others && (f == layer || t.state(mip, f) == rhi::TextureAccess::Sampled);
        if (others)
            scratch_texture = create_texture({.type = rhi::TextureType::Tex2DArray,
                                              .format = t.desc().format,
                                              .width = 1,
                                              .height = 1,
                                              .layers = 6,
                                              .name = "cube border refresh (SwiftShader)"});
    }
    immediate([&](VkCommandBuffer cmd) {
        std::vector<VkImageMemoryBarrier2> barriers;
        add_transition(barriers, t, mip, 1, layer, 1, rhi::TextureAccess::CopyDst);
        emit_barriers(cmd, barriers);
        VkBufferImageCopy region = copy_region(t, mip, layer);
        vkCmdCopyBufferToImage(cmd, staging.handle(), t.image(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        barriers.clear();
        add_transition(barriers, t, mip, 1, layer, 1, rhi::TextureAccess::Sampled);
        emit_barriers(cmd, barriers);
        // SwiftShader derives the cross-face border texels that seamless cube filtering reads
        // only when a draw or a blit reads the image (its Renderer and Image::blitTo call
        // prepareForSampling; compute dispatches never do), so a cube written here and sampled
        // in a compute shader (the IBL prefilter) read zero across every face edge: a uniform
        // environment prefiltered to 0.79 at roughness 1 (issue 14). Once all six faces of a
        // level are written, a blit from the level into a scratch texture prepares it.
        if (scratch_texture) {
            auto& scratch = static_cast<VulkanTexture&>(*scratch_texture);
            barriers.clear();
            add_transition(barriers, t, mip, 1, 0, 6, rhi::TextureAccess::CopySrc);
            add_transition(barriers, scratch, 0, 1, 0, 6, rhi::TextureAccess::CopyDst);
            emit_barriers(cmd, barriers);
            VkImageBlit blit{};
            blit.srcSubresource = {t.aspect(), mip, 0, 6};
            blit.srcOffsets[1] = {1, 1, 1};
            blit.dstSubresource = {scratch.aspect(), 0, 0, 6};
            blit.dstOffsets[1] = {1, 1, 1};
            vkCmdBlitImage(cmd, t.image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, scratch.image(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                           &blit, VK_FILTER_NEAREST);
            barriers.clear();
            add_transition(barriers, t, mip, 1, 0, 6, rhi::TextureAccess::Sampled);
            emit_barriers(cmd, barriers);
        }
    });
}

std::vector<std::byte> VulkanDevice::do_read_texture(const rhi::Texture& texture, uint32_t mip, uint32_t layer) {
    const auto& t = static_cast<const VulkanTexture&>(texture);
    do_wait_idle();
    const uint64_t bytes = image_bytes(t.desc().format, t.width(mip), t.height(mip));
    RawBuffer staging(*this, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, rhi::Memory::Readback, t.name() + " (readback)");
    const rhi::TextureAccess before = t.state(mip, layer);
    immediate([&](VkCommandBuffer cmd) {
        std::vector<VkImageMemoryBarrier2> barriers;
        add_transition(barriers, t, mip, 1, layer, 1, rhi::TextureAccess::CopySrc);
        emit_barriers(cmd, barriers);
        VkBufferImageCopy region = copy_region(t, mip, layer);
        vkCmdCopyImageToBuffer(cmd, t.image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.handle(), 1, &region);
        // Put it back so the tracked state of later recordings stays true.
        if (before != rhi::TextureAccess::Undefined) {
            barriers.clear();
            add_transition(barriers, t, mip, 1, layer, 1, before);
            emit_barriers(cmd, barriers);
        }
    });
    std::vector<std::byte> out(bytes);
    std::memcpy(out.data(), staging.mapped(), bytes);
    return out;
}

std::vector<std::byte> VulkanDevice::do_read_buffer(const rhi::Buffer& buffer, uint64_t offset, uint64_t size) {
    const auto& b = static_cast<const VulkanBuffer&>(buffer);
    do_wait_idle();
    std::vector<std::byte> out(size);
    if (b.mapped()) {
        std::memcpy(out.data(), b.mapped() + offset, size);
        return out;
    }
    RawBuffer staging(*this, size, VK_BUFFER_USAGE_TRANSFER_DST_BIT, rhi::Memory::Readback, b.name() + " (readback)");
    immediate([&](VkCommandBuffer cmd) {
        VkBufferCopy region{offset, 0, size};
        vkCmdCopyBuffer(cmd, b.handle(), staging.handle(), 1, &region);
    });
    std::memcpy(out.data(), staging.mapped(), size);
    return out;
}

std::unique_ptr<rhi::Device> create_device(const rhi::DeviceDesc& desc) { return std::make_unique<VulkanDevice>(desc); }

}  // namespace hm::vk
