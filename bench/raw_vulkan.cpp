// The grid drawn by a minimal direct Vulkan 1.3 loop (no RHI): the baseline for the RHI's own
// cost. Same geometry, shader (SPIR-V from the same GLSL), attachments, push constants and
// draws as run_rhi_grid. One command buffer re-recorded each frame, one fence, two timestamps.
#include <vulkan/vulkan.h>

#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "grid.h"
#include "hm/rhi/shader_compiler.h"

namespace hm::bench {
namespace {

void vk_check(VkResult r, const char* what) {
    if (r != VK_SUCCESS) throw std::runtime_error(std::string("raw Vulkan: ") + what + " failed (" + std::to_string(int(r)) + ")");
}

struct RawVk {
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice phys = VK_NULL_HANDLE;
    VkDevice dev = VK_NULL_HANDLE;
    VkQueue queue = VK_NULL_HANDLE;
    uint32_t family = 0;
    VkPhysicalDeviceMemoryProperties mem{};
    float ts_period = 1;
    std::vector<std::pair<VkBuffer, VkDeviceMemory>> buffers;
    std::vector<std::pair<VkImage, VkDeviceMemory>> images;
    std::vector<VkImageView> views;
    ~RawVk() {
        if (dev) {
            vkDeviceWaitIdle(dev);
            for (auto v : views) vkDestroyImageView(dev, v, nullptr);
            for (auto [i, m] : images) vkDestroyImage(dev, i, nullptr), vkFreeMemory(dev, m, nullptr);
            for (auto [b, m] : buffers) vkDestroyBuffer(dev, b, nullptr), vkFreeMemory(dev, m, nullptr);
            vkDestroyDevice(dev, nullptr);
        }
        if (instance) vkDestroyInstance(instance, nullptr);
    }
    uint32_t type(uint32_t bits, VkMemoryPropertyFlags want) const {
        // Host-visible requests prefer device-local memory (the BAR heap NVIDIA exposes): the
        // RHI's GpuOnly buffers are device local, and vertex fetch over PCIe would skew the GPU time.
        if (want & VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT)
            for (uint32_t i = 0; i < mem.memoryTypeCount; ++i) {
                const VkMemoryPropertyFlags f = mem.memoryTypes[i].propertyFlags;
                if ((bits & (1u << i)) && (f & want) == want && (f & VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT)) return i;
            }
        for (uint32_t i = 0; i < mem.memoryTypeCount; ++i)
            if ((bits & (1u << i)) && (mem.memoryTypes[i].propertyFlags & want) == want) return i;
        throw std::runtime_error("raw Vulkan: no memory type");
    }
    VkDeviceMemory alloc(VkMemoryRequirements req, VkMemoryPropertyFlags want) {
        VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        ai.allocationSize = req.size;
        ai.memoryTypeIndex = type(req.memoryTypeBits, want);
        VkDeviceMemory m;
        vk_check(vkAllocateMemory(dev, &ai, nullptr, &m), "vkAllocateMemory");
        return m;
    }
    // Host-visible buffers, device-local where the driver offers that (see type()).
    VkBuffer buffer(const void* data, size_t size, VkBufferUsageFlags usage) {
        VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
        ci.size = size;
        ci.usage = usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
        VkBuffer b;
        vk_check(vkCreateBuffer(dev, &ci, nullptr, &b), "vkCreateBuffer");
        VkMemoryRequirements req;
        vkGetBufferMemoryRequirements(dev, b, &req);
        VkDeviceMemory m = alloc(req, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
        vk_check(vkBindBufferMemory(dev, b, m, 0), "vkBindBufferMemory");
        void* p;
        vk_check(vkMapMemory(dev, m, 0, VK_WHOLE_SIZE, 0, &p), "vkMapMemory");
        std::memcpy(p, data, size);
        vkUnmapMemory(dev, m);
        buffers.push_back({b, m});
        return b;
    }
    std::pair<VkImage, VkImageView> image(VkFormat format, uint32_t w, uint32_t h, VkImageUsageFlags usage, VkImageAspectFlags aspect) {
        VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
        ci.imageType = VK_IMAGE_TYPE_2D;
        ci.format = format;
        ci.extent = {w, h, 1};
        ci.mipLevels = 1;
        ci.arrayLayers = 1;
        ci.samples = VK_SAMPLE_COUNT_1_BIT;
        ci.tiling = VK_IMAGE_TILING_OPTIMAL;
        ci.usage = usage;
        VkImage img;
        vk_check(vkCreateImage(dev, &ci, nullptr, &img), "vkCreateImage");
        VkMemoryRequirements req;
        vkGetImageMemoryRequirements(dev, img, &req);
        VkDeviceMemory m = alloc(req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
        vk_check(vkBindImageMemory(dev, img, m, 0), "vkBindImageMemory");
        images.push_back({img, m});
        VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        vi.image = img;
        vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
        vi.format = format;
        vi.subresourceRange = {aspect, 0, 1, 0, 1};
        VkImageView v;
        vk_check(vkCreateImageView(dev, &vi, nullptr, &v), "vkCreateImageView");
        views.push_back(v);
        return {img, v};
    }
};

}  // namespace

GridResult run_raw_vulkan(const GridCase& c) {
    using clock = std::chrono::steady_clock;
    const GridGeometry g = make_grid(c.instances, c.triangles);
    RawVk vk;
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "hm_bench raw";
    app.apiVersion = VK_API_VERSION_1_3;
    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ici.pApplicationInfo = &app;
    vk_check(vkCreateInstance(&ici, nullptr, &vk.instance), "vkCreateInstance");
    uint32_t n = 0;
    vkEnumeratePhysicalDevices(vk.instance, &n, nullptr);
    std::vector<VkPhysicalDevice> pds(n);
    vkEnumeratePhysicalDevices(vk.instance, &n, pds.data());
    if (pds.empty()) throw std::runtime_error("raw Vulkan: no physical device");
    // Same choice as the RHI: a name match if asked, else the first discrete GPU, else the first.
    VkPhysicalDeviceProperties props{};
    for (int pass = 0; pass < 3 && !vk.phys; ++pass)
        for (auto pd : pds) {
            vkGetPhysicalDeviceProperties(pd, &props);
            const bool ok = pass == 0
                                ? (!c.device.adapter.empty() && std::string(props.deviceName).find(c.device.adapter) != std::string::npos)
                            : pass == 1 ? props.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU
                                        : true;
            if (ok) {
                vk.phys = pd;
                break;
            }
        }
    vkGetPhysicalDeviceProperties(vk.phys, &props);
    vk.ts_period = props.limits.timestampPeriod;
    vkGetPhysicalDeviceMemoryProperties(vk.phys, &vk.mem);
    vkGetPhysicalDeviceQueueFamilyProperties(vk.phys, &n, nullptr);
    std::vector<VkQueueFamilyProperties> qf(n);
    vkGetPhysicalDeviceQueueFamilyProperties(vk.phys, &n, qf.data());
    for (uint32_t i = 0; i < n; ++i)
        if (qf[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) {
            vk.family = i;
            break;
        }
    const float prio = 1;
    VkDeviceQueueCreateInfo qci{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qci.queueFamilyIndex = vk.family;
    qci.queueCount = 1;
    qci.pQueuePriorities = &prio;
    VkPhysicalDeviceVulkan13Features f13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    f13.dynamicRendering = VK_TRUE;
    VkDeviceCreateInfo dci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    dci.pNext = &f13;
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &qci;
    vk_check(vkCreateDevice(vk.phys, &dci, nullptr, &vk.dev), "vkCreateDevice");
    vkGetDeviceQueue(vk.dev, vk.family, 0, &vk.queue);
    VkDevice dev = vk.dev;

    GridResult r;
    r.device = props.deviceName;
    VkBuffer vb = vk.buffer(g.positions.data(), g.positions.size() * 4, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    VkBuffer ib = vk.buffer(g.indices.data(), g.indices.size() * 4, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    VkBuffer sb = vk.buffer(g.instance_data.data(), g.instance_data.size() * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    auto [color, color_view] = vk.image(VK_FORMAT_R8G8B8A8_UNORM, c.width, c.height,
                                        VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    auto [depth, depth_view] =
        vk.image(VK_FORMAT_D32_SFLOAT, c.width, c.height, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);

    // Descriptors and pipeline.
    VkDescriptorSetLayoutBinding b0{0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo dslci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    dslci.bindingCount = 1;
    dslci.pBindings = &b0;
    VkDescriptorSetLayout dsl;
    vk_check(vkCreateDescriptorSetLayout(dev, &dslci, nullptr, &dsl), "vkCreateDescriptorSetLayout");
    VkDescriptorPoolSize ps{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1};
    VkDescriptorPoolCreateInfo dpci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    dpci.maxSets = 1;
    dpci.poolSizeCount = 1;
    dpci.pPoolSizes = &ps;
    VkDescriptorPool pool;
    vk_check(vkCreateDescriptorPool(dev, &dpci, nullptr, &pool), "vkCreateDescriptorPool");
    VkDescriptorSetAllocateInfo dsai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    dsai.descriptorPool = pool;
    dsai.descriptorSetCount = 1;
    dsai.pSetLayouts = &dsl;
    VkDescriptorSet set;
    vk_check(vkAllocateDescriptorSets(dev, &dsai, &set), "vkAllocateDescriptorSets");
    VkDescriptorBufferInfo dbi{sb, 0, VK_WHOLE_SIZE};
    VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstSet = set;
    w.descriptorCount = 1;
    w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    w.pBufferInfo = &dbi;
    vkUpdateDescriptorSets(dev, 1, &w, 0, nullptr);
    VkPushConstantRange pcr{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, 80};
    VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    plci.setLayoutCount = 1;
    plci.pSetLayouts = &dsl;
    plci.pushConstantRangeCount = 1;
    plci.pPushConstantRanges = &pcr;
    VkPipelineLayout layout;
    vk_check(vkCreatePipelineLayout(dev, &plci, nullptr, &layout), "vkCreatePipelineLayout");
    auto module = [&](const char* src, rhi::ShaderStage st, const char* name) {
        auto res = rhi::compile_glsl_source(src, st, name, {});
        if (!res.ok()) throw std::runtime_error(std::string(name) + ": " + res.error);
        VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
        ci.codeSize = res.spirv.size() * 4;
        ci.pCode = res.spirv.data();
        VkShaderModule m;
        vk_check(vkCreateShaderModule(dev, &ci, nullptr, &m), "vkCreateShaderModule");
        return m;
    };
    VkShaderModule vsm = module(kGridVertexVk, rhi::kStageVertex, "grid.vert");
    VkShaderModule fsm = module(kGridFragmentVk, rhi::kStageFragment, "grid.frag");
    VkPipelineShaderStageCreateInfo stages[2] = {{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO},
                                                 {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO}};
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = vsm;
    stages[0].pName = "main";
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = fsm;
    stages[1].pName = "main";
    VkVertexInputBindingDescription vbd{0, 12, VK_VERTEX_INPUT_RATE_VERTEX};
    VkVertexInputAttributeDescription vad{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0};
    VkPipelineVertexInputStateCreateInfo vis{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    vis.vertexBindingDescriptionCount = 1;
    vis.pVertexBindingDescriptions = &vbd;
    vis.vertexAttributeDescriptionCount = 1;
    vis.pVertexAttributeDescriptions = &vad;
    VkPipelineInputAssemblyStateCreateInfo ias{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    ias.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo vps{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    vps.viewportCount = 1;
    vps.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    rs.polygonMode = VK_POLYGON_MODE_FILL;
    rs.cullMode = VK_CULL_MODE_NONE;
    rs.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    rs.lineWidth = 1;
    VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    ds.depthTestEnable = VK_TRUE;
    ds.depthWriteEnable = VK_TRUE;
    ds.depthCompareOp = VK_COMPARE_OP_GREATER;
    VkPipelineColorBlendAttachmentState cba{};
    cba.colorWriteMask = 0xf;
    VkPipelineColorBlendStateCreateInfo cbs{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    cbs.attachmentCount = 1;
    cbs.pAttachments = &cba;
    const VkDynamicState dyn[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dys{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dys.dynamicStateCount = 2;
    dys.pDynamicStates = dyn;
    const VkFormat color_format = VK_FORMAT_R8G8B8A8_UNORM;
    VkPipelineRenderingCreateInfo prci{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    prci.colorAttachmentCount = 1;
    prci.pColorAttachmentFormats = &color_format;
    prci.depthAttachmentFormat = VK_FORMAT_D32_SFLOAT;
    VkGraphicsPipelineCreateInfo gpci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    gpci.pNext = &prci;
    gpci.stageCount = 2;
    gpci.pStages = stages;
    gpci.pVertexInputState = &vis;
    gpci.pInputAssemblyState = &ias;
    gpci.pViewportState = &vps;
    gpci.pRasterizationState = &rs;
    gpci.pMultisampleState = &ms;
    gpci.pDepthStencilState = &ds;
    gpci.pColorBlendState = &cbs;
    gpci.pDynamicState = &dys;
    gpci.layout = layout;
    VkPipeline pipe;
    vk_check(vkCreateGraphicsPipelines(dev, VK_NULL_HANDLE, 1, &gpci, nullptr, &pipe), "vkCreateGraphicsPipelines");

    VkCommandPoolCreateInfo cpci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    cpci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    cpci.queueFamilyIndex = vk.family;
    VkCommandPool cpool;
    vk_check(vkCreateCommandPool(dev, &cpci, nullptr, &cpool), "vkCreateCommandPool");
    VkCommandBufferAllocateInfo cbai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    cbai.commandPool = cpool;
    cbai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    cbai.commandBufferCount = 1;
    VkCommandBuffer cb;
    vk_check(vkAllocateCommandBuffers(dev, &cbai, &cb), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VkFence fence;
    vk_check(vkCreateFence(dev, &fci, nullptr, &fence), "vkCreateFence");
    VkQueryPoolCreateInfo qpci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qpci.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qpci.queryCount = 2;
    VkQueryPool qp;
    vk_check(vkCreateQueryPool(dev, &qpci, nullptr, &qp), "vkCreateQueryPool");

    const float identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const uint32_t index_count = uint32_t(g.indices.size());
    r.draws = c.per_draw ? c.instances : 1;
    r.triangles = uint64_t(index_count / 3) * c.instances;
    const VkShaderStageFlags pc_stages = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    for (uint32_t f = 0; f < c.warmup + c.frames; ++f) {
        const auto t0 = clock::now();
        vk_check(vkResetCommandBuffer(cb, 0), "vkResetCommandBuffer");
        VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        vk_check(vkBeginCommandBuffer(cb, &bi), "vkBeginCommandBuffer");
        vkCmdResetQueryPool(cb, qp, 0, 2);
        // Attachments from UNDEFINED each frame (cleared anyway), as a renderer's transient targets.
        VkImageMemoryBarrier bars[2] = {{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER}, {VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER}};
        bars[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
        bars[0].oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
        bars[0].newLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        bars[0].srcQueueFamilyIndex = bars[0].dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
        bars[0].image = color;
        bars[0].subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        bars[1] = bars[0];
        bars[1].dstAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
        bars[1].newLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
        bars[1].image = depth;
        bars[1].subresourceRange = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
        vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT,
                             VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                                 VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                             0, 0, nullptr, 0, nullptr, 2, bars);
        vkCmdWriteTimestamp(cb, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, qp, 0);
        VkRenderingAttachmentInfo ca{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
        ca.imageView = color_view;
        ca.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        ca.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
        ca.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        ca.clearValue.color = {{0.1f, 0.1f, 0.1f, 1}};
        VkRenderingAttachmentInfo da{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
        da.imageView = depth_view;
        da.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
        da.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
        da.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        da.clearValue.depthStencil = {0.0f, 0};
        VkRenderingInfo ri{VK_STRUCTURE_TYPE_RENDERING_INFO};
        ri.renderArea = {{0, 0}, {c.width, c.height}};
        ri.layerCount = 1;
        ri.colorAttachmentCount = 1;
        ri.pColorAttachments = &ca;
        ri.pDepthAttachment = &da;
        vkCmdBeginRendering(cb, &ri);
        const VkViewport vp{0, 0, float(c.width), float(c.height), 0, 1};
        const VkRect2D sc{{0, 0}, {c.width, c.height}};
        vkCmdSetViewport(cb, 0, 1, &vp);
        vkCmdSetScissor(cb, 0, 1, &sc);
        vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
        vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, layout, 0, 1, &set, 0, nullptr);
        const VkDeviceSize zero = 0;
        vkCmdBindVertexBuffers(cb, 0, 1, &vb, &zero);
        vkCmdBindIndexBuffer(cb, ib, 0, VK_INDEX_TYPE_UINT32);
        vkCmdPushConstants(cb, layout, pc_stages, 0, 64, identity);
        if (c.per_draw) {
            for (uint32_t i = 0; i < c.instances; ++i) {
                const uint32_t pc[4] = {i, 0, 0, 0};
                vkCmdPushConstants(cb, layout, pc_stages, 64, 16, pc);
                vkCmdDrawIndexed(cb, index_count, 1, 0, 0, 0);
            }
        } else {
            const uint32_t pc[4] = {0, 0, 0, 0};
            vkCmdPushConstants(cb, layout, pc_stages, 64, 16, pc);
            vkCmdDrawIndexed(cb, index_count, c.instances, 0, 0, 0);
        }
        vkCmdEndRendering(cb);
        vkCmdWriteTimestamp(cb, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, qp, 1);
        vk_check(vkEndCommandBuffer(cb), "vkEndCommandBuffer");
        VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        si.commandBufferCount = 1;
        si.pCommandBuffers = &cb;
        vk_check(vkQueueSubmit(vk.queue, 1, &si, fence), "vkQueueSubmit");
        const auto t1 = clock::now();
        vk_check(vkWaitForFences(dev, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
        vk_check(vkResetFences(dev, 1, &fence), "vkResetFences");
        uint64_t ts[2] = {0, 0};
        vk_check(vkGetQueryPoolResults(dev, qp, 0, 2, sizeof ts, ts, 8, VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
                 "vkGetQueryPoolResults");
        const auto t2 = clock::now();
        if (f < c.warmup) continue;
        r.cpu_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        r.frame_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
        r.gpu_ms.push_back(double(ts[1] - ts[0]) * vk.ts_period * 1e-6);
    }
    vkDeviceWaitIdle(dev);
    vkDestroyQueryPool(dev, qp, nullptr);
    vkDestroyFence(dev, fence, nullptr);
    vkDestroyCommandPool(dev, cpool, nullptr);
    vkDestroyPipeline(dev, pipe, nullptr);
    vkDestroyShaderModule(dev, vsm, nullptr);
    vkDestroyShaderModule(dev, fsm, nullptr);
    vkDestroyPipelineLayout(dev, layout, nullptr);
    vkDestroyDescriptorPool(dev, pool, nullptr);
    vkDestroyDescriptorSetLayout(dev, dsl, nullptr);
    return r;
}

}  // namespace hm::bench
