// Graphics (dynamic rendering) and compute pipelines with their pipeline layouts.
#include "hm/rhi/reflection.h"
#include "vk_internal.h"

namespace hm::vk {
namespace {

VkBlendFactor to_vk(rhi::BlendFactor f) {
    using B = rhi::BlendFactor;
    switch (f) {
        case B::Zero: return VK_BLEND_FACTOR_ZERO;
        case B::One: return VK_BLEND_FACTOR_ONE;
        case B::SrcColor: return VK_BLEND_FACTOR_SRC_COLOR;
        case B::OneMinusSrcColor: return VK_BLEND_FACTOR_ONE_MINUS_SRC_COLOR;
        case B::SrcAlpha: return VK_BLEND_FACTOR_SRC_ALPHA;
        case B::OneMinusSrcAlpha: return VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        case B::DstColor: return VK_BLEND_FACTOR_DST_COLOR;
        case B::OneMinusDstColor: return VK_BLEND_FACTOR_ONE_MINUS_DST_COLOR;
        case B::DstAlpha: return VK_BLEND_FACTOR_DST_ALPHA;
        case B::OneMinusDstAlpha: return VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA;
    }
    return VK_BLEND_FACTOR_ONE;
}

VkBlendOp to_vk(rhi::BlendOp op) {
    using O = rhi::BlendOp;
    switch (op) {
        case O::Add: return VK_BLEND_OP_ADD;
        case O::Subtract: return VK_BLEND_OP_SUBTRACT;
        case O::ReverseSubtract: return VK_BLEND_OP_REVERSE_SUBTRACT;
        case O::Min: return VK_BLEND_OP_MIN;
        case O::Max: return VK_BLEND_OP_MAX;
    }
    return VK_BLEND_OP_ADD;
}

VkPrimitiveTopology to_vk(rhi::Topology t) {
    switch (t) {
        case rhi::Topology::TriangleList: return VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
        case rhi::Topology::TriangleStrip: return VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP;
        case rhi::Topology::LineList: return VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
        case rhi::Topology::PointList: return VK_PRIMITIVE_TOPOLOGY_POINT_LIST;
    }
    return VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
}

VkCullModeFlags to_vk(rhi::CullMode c) {
    switch (c) {
        case rhi::CullMode::None: return VK_CULL_MODE_NONE;
        case rhi::CullMode::Front: return VK_CULL_MODE_FRONT_BIT;
        case rhi::CullMode::Back: return VK_CULL_MODE_BACK_BIT;
    }
    return VK_CULL_MODE_NONE;
}

const VulkanShader& shader_for(const rhi::Shader* s, rhi::ShaderStage stage, const std::string& pipeline,
                               const char* slot) {
    if (!s) fail("Vulkan: pipeline '" + pipeline + "': " + slot + " shader is null");
    if (s->stage() != stage) {
        fail("Vulkan: pipeline '" + pipeline + "': shader '" + s->name() + "' is a " + rhi::to_string(s->stage()) +
             " shader but is used as the " + slot + " shader");
    }
    return static_cast<const VulkanShader&>(*s);
}

VkPipelineShaderStageCreateInfo stage_info(VkShaderStageFlagBits stage, const VulkanShader& s) {
    VkPipelineShaderStageCreateInfo si{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    si.stage = stage;
    si.module = s.module();
    si.pName = "main";
    return si;
}

}  // namespace

void VulkanPipeline::create_layout(const rhi::PipelineLayoutDesc& desc) {
    if (desc.groups.size() > rhi::kMaxBindGroups) {
        fail("Vulkan: pipeline '" + name() + "': " + std::to_string(desc.groups.size()) +
             " bind groups, at most rhi::kMaxBindGroups (" + std::to_string(rhi::kMaxBindGroups) + ")");
    }
    if (desc.push_constant_size > rhi::kMaxPushConstantBytes || desc.push_constant_size % 4 != 0) {
        fail("Vulkan: pipeline '" + name() + "': push_constant_size " + std::to_string(desc.push_constant_size) +
             " must be a multiple of 4 and at most rhi::kMaxPushConstantBytes (" +
             std::to_string(rhi::kMaxPushConstantBytes) + ")");
    }
    std::vector<VkDescriptorSetLayout> sets;
    for (const rhi::BindGroupLayout* g : desc.groups) {
        // A gap (null) still needs a set layout so later set numbers keep their index.
        sets.push_back(g ? static_cast<const VulkanBindGroupLayout*>(g)->handle() : device_.empty_set_layout());
    }
    VkPushConstantRange range{push_stages_, 0, desc.push_constant_size};
    VkPipelineLayoutCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    ci.setLayoutCount = uint32_t(sets.size());
    ci.pSetLayouts = sets.data();
    ci.pushConstantRangeCount = desc.push_constant_size ? 1 : 0;
    ci.pPushConstantRanges = &range;
    check(vkCreatePipelineLayout(device_.device(), &ci, nullptr, &layout_handle_), "vkCreatePipelineLayout", name());
}

VulkanPipeline::VulkanPipeline(VulkanDevice& device, const rhi::GraphicsPipelineDesc& desc)
    : rhi::Pipeline(desc.name, false, desc.layout), device_(device) {
    const auto& vs = shader_for(desc.vertex, rhi::kStageVertex, desc.name, "vertex");
    const VulkanShader* fs = desc.fragment ? &shader_for(desc.fragment, rhi::kStageFragment, desc.name, "fragment")
                                           : nullptr;
    rhi::validate_layout(vs.name(), rhi::kStageVertex, vs.spirv(), desc.layout);
    if (fs) rhi::validate_layout(fs->name(), rhi::kStageFragment, fs->spirv(), desc.layout);
    const std::string who = "Vulkan: create_graphics_pipeline('" + desc.name + "')";
    if (desc.depth.clamp && !device.caps().depth_clamp) fail(who + ": depth clamp is not supported by this device");
    if (!desc.blend.empty() && desc.blend.size() != desc.color_formats.size()) {
        fail(who + ": " + std::to_string(desc.blend.size()) + " blend states for " +
             std::to_string(desc.color_formats.size()) + " colour formats; give one per target or none");
    }
    if (desc.color_formats.empty() && desc.depth_format == rhi::Format::Undefined) {
        fail(who + ": no colour formats and no depth format");
    }
    if (desc.depth_format != rhi::Format::Undefined && !rhi::is_depth(desc.depth_format)) {
        fail(who + ": depth_format " + rhi::to_string(desc.depth_format) + " is not a depth format");
    }
    for (auto f : desc.color_formats) {
        if (rhi::is_depth(f) || f == rhi::Format::Undefined) {
            fail(who + ": colour format " + rhi::to_string(f) + " is not a colour format; use depth_format");
        }
    }

    push_stages_ = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    create_layout(desc.layout);

    try {
        std::vector<VkPipelineShaderStageCreateInfo> stages{stage_info(VK_SHADER_STAGE_VERTEX_BIT, vs)};
        if (fs) stages.push_back(stage_info(VK_SHADER_STAGE_FRAGMENT_BIT, *fs));

        std::vector<VkVertexInputBindingDescription> vbindings;
        for (uint32_t i = 0; i < desc.vertex_buffers.size(); ++i) {
            const auto& vb = desc.vertex_buffers[i];
            vbindings.push_back({i, vb.stride, vb.per_instance ? VK_VERTEX_INPUT_RATE_INSTANCE : VK_VERTEX_INPUT_RATE_VERTEX});
        }
        std::vector<VkVertexInputAttributeDescription> vattrs;
        for (const auto& a : desc.attributes) {
            if (a.buffer >= desc.vertex_buffers.size()) {
                fail(who + ": attribute at location " + std::to_string(a.location) + " uses vertex buffer " +
                     std::to_string(a.buffer) + " but only " + std::to_string(desc.vertex_buffers.size()) +
                     " are described");
            }
            vattrs.push_back({a.location, a.buffer, vk::to_vk(a.format), a.offset});
        }
        VkPipelineVertexInputStateCreateInfo vi{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
        vi.vertexBindingDescriptionCount = uint32_t(vbindings.size());
        vi.pVertexBindingDescriptions = vbindings.data();
        vi.vertexAttributeDescriptionCount = uint32_t(vattrs.size());
        vi.pVertexAttributeDescriptions = vattrs.data();

        VkPipelineInputAssemblyStateCreateInfo ia{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
        ia.topology = to_vk(desc.topology);

        VkPipelineViewportStateCreateInfo vp{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
        vp.viewportCount = 1;
        vp.scissorCount = 1;

        VkPipelineRasterizationStateCreateInfo rs{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
        rs.polygonMode = VK_POLYGON_MODE_FILL;
        rs.cullMode = to_vk(desc.cull);
        // The renderer flips Y in the projection and keeps the viewport positive (PLATFORM.md),
        // so the RHI's winding maps straight through.
        rs.frontFace = desc.front_face == rhi::FrontFace::CounterClockwise ? VK_FRONT_FACE_COUNTER_CLOCKWISE
                                                                           : VK_FRONT_FACE_CLOCKWISE;
        rs.depthClampEnable = desc.depth.clamp ? VK_TRUE : VK_FALSE;
        rs.depthBiasEnable = (desc.depth.bias_constant != 0.0f || desc.depth.bias_slope != 0.0f) ? VK_TRUE : VK_FALSE;
        rs.depthBiasConstantFactor = desc.depth.bias_constant;
        rs.depthBiasSlopeFactor = desc.depth.bias_slope;
        rs.lineWidth = 1.0f;

        VkPipelineMultisampleStateCreateInfo ms{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
        ms.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;

        VkPipelineDepthStencilStateCreateInfo ds{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
        ds.depthTestEnable = desc.depth.test;
        ds.depthWriteEnable = desc.depth.write;
        ds.depthCompareOp = vk::to_vk(desc.depth.compare);

        std::vector<VkPipelineColorBlendAttachmentState> blends;
        for (size_t i = 0; i < desc.color_formats.size(); ++i) {
            const rhi::BlendState b = desc.blend.empty() ? rhi::BlendState{} : desc.blend[i];
            VkPipelineColorBlendAttachmentState s{};
            s.blendEnable = b.enable;
            s.srcColorBlendFactor = to_vk(b.src_color);
            s.dstColorBlendFactor = to_vk(b.dst_color);
            s.colorBlendOp = to_vk(b.color_op);
            s.srcAlphaBlendFactor = to_vk(b.src_alpha);
            s.dstAlphaBlendFactor = to_vk(b.dst_alpha);
            s.alphaBlendOp = to_vk(b.alpha_op);
            s.colorWriteMask = b.write_mask & 0xF;  // RGBA bits match VkColorComponentFlagBits
            blends.push_back(s);
        }
        VkPipelineColorBlendStateCreateInfo cb{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
        cb.attachmentCount = uint32_t(blends.size());
        cb.pAttachments = blends.data();

        const VkDynamicState dyn[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
        VkPipelineDynamicStateCreateInfo dy{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
        dy.dynamicStateCount = 2;
        dy.pDynamicStates = dyn;

        std::vector<VkFormat> color_formats;
        for (auto f : desc.color_formats) color_formats.push_back(vk::to_vk(f));
        VkPipelineRenderingCreateInfo ri{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
        ri.colorAttachmentCount = uint32_t(color_formats.size());
        ri.pColorAttachmentFormats = color_formats.data();
        ri.depthAttachmentFormat = vk::to_vk(desc.depth_format);

        VkGraphicsPipelineCreateInfo ci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
        ci.pNext = &ri;
        ci.stageCount = uint32_t(stages.size());
        ci.pStages = stages.data();
        ci.pVertexInputState = &vi;
        ci.pInputAssemblyState = &ia;
        ci.pViewportState = &vp;
        ci.pRasterizationState = &rs;
        ci.pMultisampleState = &ms;
        ci.pDepthStencilState = &ds;
        ci.pColorBlendState = &cb;
        ci.pDynamicState = &dy;
        ci.layout = layout_handle_;
        check(vkCreateGraphicsPipelines(device.device(), VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline_),
              "vkCreateGraphicsPipelines", desc.name);
    } catch (...) {
        vkDestroyPipelineLayout(device.device(), layout_handle_, nullptr);
        throw;
    }
    device.set_object_name(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<uint64_t>(pipeline_), desc.name);
    device_.object_created();
}

VulkanPipeline::VulkanPipeline(VulkanDevice& device, const rhi::ComputePipelineDesc& desc)
    : rhi::Pipeline(desc.name, true, desc.layout), device_(device) {
    const auto& cs = shader_for(desc.compute, rhi::kStageCompute, desc.name, "compute");
    rhi::validate_layout(cs.name(), rhi::kStageCompute, cs.spirv(), desc.layout);
    push_stages_ = VK_SHADER_STAGE_COMPUTE_BIT;
    create_layout(desc.layout);
    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = stage_info(VK_SHADER_STAGE_COMPUTE_BIT, cs);
    ci.layout = layout_handle_;
    VkResult r = vkCreateComputePipelines(device.device(), VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline_);
    if (r != VK_SUCCESS) {
        vkDestroyPipelineLayout(device.device(), layout_handle_, nullptr);
        check(r, "vkCreateComputePipelines", desc.name);
    }
    device.set_object_name(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<uint64_t>(pipeline_), desc.name);
    device_.object_created();
}

VulkanPipeline::~VulkanPipeline() {
    device_.defer([dev = device_.device(), p = pipeline_, l = layout_handle_] {
        vkDestroyPipeline(dev, p, nullptr);
        vkDestroyPipelineLayout(dev, l, nullptr);
    });
    device_.object_destroyed();
}

}  // namespace hm::vk
