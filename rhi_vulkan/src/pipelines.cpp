// Graphics (dynamic rendering) and compute pipelines with their pipeline layouts.
#include <array>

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
        case rhi::Topology::LineStrip: return VK_PRIMITIVE_TOPOLOGY_LINE_STRIP;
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

VkPipelineShaderStageCreateInfo stage_info(VkShaderStageFlagBits stage, const VulkanShader& s) {
    VkPipelineShaderStageCreateInfo si{VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    si.stage = stage;
    si.module = s.module();
    si.pName = "main";
    return si;
}

}  // namespace

void VulkanPipeline::create_layout(const rhi::PipelineLayoutDesc& desc) {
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

namespace {

// The fixed-function state of a graphics pipeline, each part built from the desc by one
// function; the structs point into each other, so the whole set lives in one object.
struct GraphicsState {
    std::vector<VkPipelineShaderStageCreateInfo> stages;
    std::vector<VkVertexInputBindingDescription> bindings;
    std::vector<VkVertexInputAttributeDescription> attributes;
    VkPipelineVertexInputStateCreateInfo vertex_input{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    VkPipelineInputAssemblyStateCreateInfo input_assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    VkPipelineDepthStencilStateCreateInfo depth{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    std::vector<VkPipelineColorBlendAttachmentState> blends;
    VkPipelineColorBlendStateCreateInfo blend{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    std::array<VkDynamicState, 2> dynamic_states{VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    std::vector<VkFormat> color_formats;
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
};

void build_vertex_input(GraphicsState& g, const rhi::GraphicsPipelineDesc& desc) {
    for (uint32_t i = 0; i < desc.vertex_buffers.size(); ++i) {
        const auto& vb = desc.vertex_buffers[i];
        g.bindings.push_back({i, vb.stride, vb.per_instance ? VK_VERTEX_INPUT_RATE_INSTANCE : VK_VERTEX_INPUT_RATE_VERTEX});
    }
    for (const auto& a : desc.attributes) g.attributes.push_back({a.location, a.buffer, vk::to_vk(a.format), a.offset});
    g.vertex_input.vertexBindingDescriptionCount = uint32_t(g.bindings.size());
    g.vertex_input.pVertexBindingDescriptions = g.bindings.data();
    g.vertex_input.vertexAttributeDescriptionCount = uint32_t(g.attributes.size());
    g.vertex_input.pVertexAttributeDescriptions = g.attributes.data();
    g.input_assembly.topology = to_vk(desc.topology);
}

void build_raster_and_depth(GraphicsState& g, const rhi::GraphicsPipelineDesc& desc) {
    g.viewport.viewportCount = 1;
    g.viewport.scissorCount = 1;
    g.raster.polygonMode = VK_POLYGON_MODE_FILL;
    g.raster.cullMode = to_vk(desc.cull);
    // The renderer flips Y in the projection and keeps the viewport positive (PLATFORM.md),
    // so the RHI's winding maps straight through.
    g.raster.frontFace = desc.front_face == rhi::FrontFace::CounterClockwise ? VK_FRONT_FACE_COUNTER_CLOCKWISE : VK_FRONT_FACE_CLOCKWISE;
    g.raster.depthClampEnable = desc.depth.clamp ? VK_TRUE : VK_FALSE;
    g.raster.depthBiasEnable = (desc.depth.bias_constant != 0.0f || desc.depth.bias_slope != 0.0f) ? VK_TRUE : VK_FALSE;
    g.raster.depthBiasConstantFactor = desc.depth.bias_constant;
    g.raster.depthBiasSlopeFactor = desc.depth.bias_slope;
    g.raster.lineWidth = 1.0f;
    g.multisample.rasterizationSamples = VkSampleCountFlagBits(desc.samples);  // the bits are the counts
    g.depth.depthTestEnable = desc.depth.test;
    g.depth.depthWriteEnable = desc.depth.write;
    g.depth.depthCompareOp = vk::to_vk(desc.depth.compare);
}

void build_blend_and_targets(GraphicsState& g, const rhi::GraphicsPipelineDesc& desc) {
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
        g.blends.push_back(s);
    }
    g.blend.attachmentCount = uint32_t(g.blends.size());
    g.blend.pAttachments = g.blends.data();
    g.dynamic.dynamicStateCount = uint32_t(g.dynamic_states.size());
    g.dynamic.pDynamicStates = g.dynamic_states.data();
    for (auto f : desc.color_formats) g.color_formats.push_back(vk::to_vk(f));
    g.rendering.colorAttachmentCount = uint32_t(g.color_formats.size());
    g.rendering.pColorAttachmentFormats = g.color_formats.data();
    g.rendering.depthAttachmentFormat = vk::to_vk(desc.depth_format);
}

}  // namespace

VulkanPipeline::VulkanPipeline(VulkanDevice& device, const rhi::GraphicsPipelineDesc& desc) : rhi::Pipeline(desc), device_(device) {
    push_stages_ = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    create_layout(desc.layout);
    GraphicsState g;
    g.stages.push_back(stage_info(VK_SHADER_STAGE_VERTEX_BIT, static_cast<const VulkanShader&>(*desc.vertex)));
    if (desc.fragment) g.stages.push_back(stage_info(VK_SHADER_STAGE_FRAGMENT_BIT, static_cast<const VulkanShader&>(*desc.fragment)));
    build_vertex_input(g, desc);
    build_raster_and_depth(g, desc);
    build_blend_and_targets(g, desc);

    VkGraphicsPipelineCreateInfo ci{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    ci.pNext = &g.rendering;
    ci.stageCount = uint32_t(g.stages.size());
    ci.pStages = g.stages.data();
    ci.pVertexInputState = &g.vertex_input;
    ci.pInputAssemblyState = &g.input_assembly;
    ci.pViewportState = &g.viewport;
    ci.pRasterizationState = &g.raster;
    ci.pMultisampleState = &g.multisample;
    ci.pDepthStencilState = &g.depth;
    ci.pColorBlendState = &g.blend;
    ci.pDynamicState = &g.dynamic;
    ci.layout = layout_handle_;
    const VkResult r = vkCreateGraphicsPipelines(device.device(), device.pipeline_cache(), 1, &ci, nullptr, &pipeline_);
    if (r != VK_SUCCESS) {
        vkDestroyPipelineLayout(device.device(), layout_handle_, nullptr);
        check(r, "vkCreateGraphicsPipelines", desc.name);
    }
    device.set_object_name(VK_OBJECT_TYPE_PIPELINE, reinterpret_cast<uint64_t>(pipeline_), desc.name);
    device_.object_created();
}

VulkanPipeline::VulkanPipeline(VulkanDevice& device, const rhi::ComputePipelineDesc& desc) : rhi::Pipeline(desc), device_(device) {
    push_stages_ = VK_SHADER_STAGE_COMPUTE_BIT;
    create_layout(desc.layout);
    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = stage_info(VK_SHADER_STAGE_COMPUTE_BIT, static_cast<const VulkanShader&>(*desc.compute));
    ci.layout = layout_handle_;
    VkResult r = vkCreateComputePipelines(device.device(), device.pipeline_cache(), 1, &ci, nullptr, &pipeline_);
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
