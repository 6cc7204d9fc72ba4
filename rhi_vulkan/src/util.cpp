// Error reporting and the mapping from RHI enums to Vulkan ones.
#include "vk_internal.h"

namespace hm::vk {

void fail(const std::string& message) { throw rhi::Error(rhi::ErrorCode::Driver, message); }

const char* result_string(VkResult r) {
    switch (r) {
        case VK_SUCCESS: return "VK_SUCCESS";
        case VK_NOT_READY: return "VK_NOT_READY";
        case VK_TIMEOUT: return "VK_TIMEOUT";
        case VK_INCOMPLETE: return "VK_INCOMPLETE";
        case VK_SUBOPTIMAL_KHR: return "VK_SUBOPTIMAL_KHR";
        case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
        case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
        case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
        case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
        case VK_ERROR_MEMORY_MAP_FAILED: return "VK_ERROR_MEMORY_MAP_FAILED";
        case VK_ERROR_LAYER_NOT_PRESENT: return "VK_ERROR_LAYER_NOT_PRESENT";
        case VK_ERROR_EXTENSION_NOT_PRESENT: return "VK_ERROR_EXTENSION_NOT_PRESENT";
        case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
        case VK_ERROR_INCOMPATIBLE_DRIVER: return "VK_ERROR_INCOMPATIBLE_DRIVER";
        case VK_ERROR_TOO_MANY_OBJECTS: return "VK_ERROR_TOO_MANY_OBJECTS";
        case VK_ERROR_FORMAT_NOT_SUPPORTED: return "VK_ERROR_FORMAT_NOT_SUPPORTED";
        case VK_ERROR_FRAGMENTED_POOL: return "VK_ERROR_FRAGMENTED_POOL";
        case VK_ERROR_OUT_OF_POOL_MEMORY: return "VK_ERROR_OUT_OF_POOL_MEMORY";
        case VK_ERROR_SURFACE_LOST_KHR: return "VK_ERROR_SURFACE_LOST_KHR";
        case VK_ERROR_NATIVE_WINDOW_IN_USE_KHR: return "VK_ERROR_NATIVE_WINDOW_IN_USE_KHR";
        case VK_ERROR_OUT_OF_DATE_KHR: return "VK_ERROR_OUT_OF_DATE_KHR";
        default: return "VkResult (unlisted)";
    }
}

void check(VkResult r, const char* call, const std::string& object) {
    if (r >= 0) return;  // VK_SUCCESS and the positive status codes (SUBOPTIMAL, INCOMPLETE)
    fail(std::string("Vulkan: ") + call + " failed for '" + object + "': " + result_string(r) + " (" + std::to_string(static_cast<int>(r)) +
         ")");
}

VkFormat to_vk(rhi::Format f) {
    using F = rhi::Format;
    switch (f) {
        case F::Undefined: return VK_FORMAT_UNDEFINED;
        case F::RGBA8: return VK_FORMAT_R8G8B8A8_UNORM;
        case F::RGBA8_SRGB: return VK_FORMAT_R8G8B8A8_SRGB;
        case F::BGRA8: return VK_FORMAT_B8G8R8A8_UNORM;
        case F::BGRA8_SRGB: return VK_FORMAT_B8G8R8A8_SRGB;
        case F::RGBA16F: return VK_FORMAT_R16G16B16A16_SFLOAT;
        case F::RGBA32F: return VK_FORMAT_R32G32B32A32_SFLOAT;
        case F::R11G11B10F: return VK_FORMAT_B10G11R11_UFLOAT_PACK32;
        case F::RGB10A2: return VK_FORMAT_A2B10G10R10_UNORM_PACK32;
        case F::R8: return VK_FORMAT_R8_UNORM;
        case F::RG8: return VK_FORMAT_R8G8_UNORM;
        case F::RG16F: return VK_FORMAT_R16G16_SFLOAT;
        case F::R16F: return VK_FORMAT_R16_SFLOAT;
        case F::R32F: return VK_FORMAT_R32_SFLOAT;
        case F::RG32F: return VK_FORMAT_R32G32_SFLOAT;
        case F::R32UI: return VK_FORMAT_R32_UINT;
        case F::BC5: return VK_FORMAT_BC5_UNORM_BLOCK;
        case F::D32F: return VK_FORMAT_D32_SFLOAT;
    }
    return VK_FORMAT_UNDEFINED;
}

VkImageAspectFlags aspect_of(rhi::Format f) { return rhi::is_depth(f) ? VK_IMAGE_ASPECT_DEPTH_BIT : VK_IMAGE_ASPECT_COLOR_BIT; }

VkCompareOp to_vk(rhi::CompareOp op) {
    using C = rhi::CompareOp;
    switch (op) {
        case C::Never: return VK_COMPARE_OP_NEVER;
        case C::Less: return VK_COMPARE_OP_LESS;
        case C::Equal: return VK_COMPARE_OP_EQUAL;
        case C::LessOrEqual: return VK_COMPARE_OP_LESS_OR_EQUAL;
        case C::Greater: return VK_COMPARE_OP_GREATER;
        case C::NotEqual: return VK_COMPARE_OP_NOT_EQUAL;
        case C::GreaterOrEqual: return VK_COMPARE_OP_GREATER_OR_EQUAL;
        case C::Always: return VK_COMPARE_OP_ALWAYS;
    }
    return VK_COMPARE_OP_ALWAYS;
}

VkFormat to_vk(rhi::VertexFormat f) {
    using V = rhi::VertexFormat;
    switch (f) {
        case V::Float: return VK_FORMAT_R32_SFLOAT;
        case V::Float2: return VK_FORMAT_R32G32_SFLOAT;
        case V::Float3: return VK_FORMAT_R32G32B32_SFLOAT;
        case V::Float4: return VK_FORMAT_R32G32B32A32_SFLOAT;
        case V::UByte4Norm: return VK_FORMAT_R8G8B8A8_UNORM;
        case V::UShort2Norm: return VK_FORMAT_R16G16_UNORM;
        case V::Uint: return VK_FORMAT_R32_UINT;
    }
    return VK_FORMAT_UNDEFINED;
}

VkShaderStageFlags to_vk_stages(uint32_t s) {
    VkShaderStageFlags out = 0;
    if (s & rhi::kStageVertex) out |= VK_SHADER_STAGE_VERTEX_BIT;
    if (s & rhi::kStageFragment) out |= VK_SHADER_STAGE_FRAGMENT_BIT;
    if (s & rhi::kStageCompute) out |= VK_SHADER_STAGE_COMPUTE_BIT;
    return out;
}

}  // namespace hm::vk
