// Window presentation: VkSwapchainKHR with acquire/present semaphores and recreation.
#include <algorithm>

#include "vk_internal.h"

namespace hm::vk {
namespace {

constexpr uint32_t kFramesInFlight = 2;

struct FormatChoice {
    VkSurfaceFormatKHR vk;
    rhi::Format rhi;
};

FormatChoice choose_format(VkPhysicalDevice pd, VkSurfaceKHR surface) {
    uint32_t n = 0;
    vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface, &n, nullptr);
    std::vector<VkSurfaceFormatKHR> formats(n);
    vkGetPhysicalDeviceSurfaceFormatsKHR(pd, surface, &n, formats.data());
    // In preference order; sRGB first so shaders write linear values.
    const std::pair<VkFormat, rhi::Format> wanted[] = {
        {VK_FORMAT_B8G8R8A8_SRGB, rhi::Format::BGRA8_SRGB},
        {VK_FORMAT_R8G8B8A8_SRGB, rhi::Format::RGBA8_SRGB},
        {VK_FORMAT_B8G8R8A8_UNORM, rhi::Format::BGRA8},
        {VK_FORMAT_R8G8B8A8_UNORM, rhi::Format::RGBA8},
    };
    for (const auto& [vkf, rf] : wanted) {
        for (const auto& f : formats) {
            if (f.format == vkf && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return {f, rf};
        }
    }
    fail("Vulkan: the window surface offers none of B8G8R8A8/R8G8B8A8 (sRGB or unorm)");
}

VkPresentModeKHR choose_present_mode(VkPhysicalDevice pd, VkSurfaceKHR surface, bool vsync) {
    if (vsync) return VK_PRESENT_MODE_FIFO_KHR;  // always supported
    uint32_t n = 0;
    vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface, &n, nullptr);
    std::vector<VkPresentModeKHR> modes(n);
    vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface, &n, modes.data());
    for (VkPresentModeKHR want : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR}) {
        if (std::find(modes.begin(), modes.end(), want) != modes.end()) return want;
    }
    return VK_PRESENT_MODE_FIFO_KHR;
}

class VulkanSwapchain final : public rhi::Swapchain {
public:
    VulkanSwapchain(VulkanDevice& device, uint32_t width, uint32_t height, bool vsync)
        : device_(device), vsync_(vsync), requested_w_(width), requested_h_(height) {
        VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        for (auto& f : frames_) check(vkCreateSemaphore(device.device(), &si, nullptr, &f.acquired), "vkCreateSemaphore", "swapchain");
        recreate();
        device_.object_created();
    }

    ~VulkanSwapchain() override {
        destroy_chain();
        for (auto& f : frames_) vkDestroySemaphore(device_.device(), f.acquired, nullptr);
        device_.object_destroyed();
    }

    rhi::Format format() const override { return format_; }
    uint32_t width() const override { return extent_.width; }
    uint32_t height() const override { return extent_.height; }

    const rhi::Texture* do_acquire() override {
        if (acquired_) return images_[image_index_].get();
        for (int attempt = 0; attempt < 2; ++attempt) {
            if (!swapchain_ || stale_) recreate();
            if (!swapchain_) return nullptr;  // minimised
            Frame& f = frames_[frame_];
            // The frame's previous submission must be done before its semaphore is reused.
            device_.wait_serial(f.serial);
            VkResult r = vkAcquireNextImageKHR(device_.device(), swapchain_, UINT64_MAX, f.acquired, VK_NULL_HANDLE, &image_index_);
            if (r == VK_ERROR_OUT_OF_DATE_KHR) {
                stale_ = true;
                continue;
            }
            check(r, "vkAcquireNextImageKHR", "swapchain");
            if (r == VK_SUBOPTIMAL_KHR) stale_ = true;  // still usable this frame; recreate after present
            device_.set_pending_acquire(f.acquired);
            acquired_ = true;
            return images_[image_index_].get();
        }
        return nullptr;
    }

    void do_present() override {
        acquired_ = false;
        const VulkanTexture& image = *images_[image_index_];
        auto rec = device_.begin_recording();
        std::vector<VkImageMemoryBarrier2> barriers;
        add_transition(barriers, image, 0, 1, 0, 1, rhi::TextureAccess::Present);
        emit_barriers(rec->cmd, barriers);
        // Waits on the acquire semaphore itself if the frame submitted nothing since acquire().
        Frame& f = frames_[frame_];
        f.serial = device_.submit_recording(std::move(rec), device_.take_pending_acquire(), render_finished_[image_index_], false);
        VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
        pi.waitSemaphoreCount = 1;
        pi.pWaitSemaphores = &render_finished_[image_index_];
        pi.swapchainCount = 1;
        pi.pSwapchains = &swapchain_;
        pi.pImageIndices = &image_index_;
        VkResult r = vkQueuePresentKHR(device_.queue(), &pi);
        frame_ = (frame_ + 1) % kFramesInFlight;
        if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) {
            stale_ = true;
            return;
        }
        check(r, "vkQueuePresentKHR", "swapchain");
    }

    void do_resize(uint32_t width, uint32_t height) override {
        requested_w_ = width;
        requested_h_ = height;
        stale_ = true;
        if (!acquired_) recreate();
    }

private:
    struct Frame {
        VkSemaphore acquired = VK_NULL_HANDLE;
        uint64_t serial = 0;
    };

    void destroy_chain() {
        device_.wait_idle();
        images_.clear();
        device_.wait_idle();  // runs the deferred view destruction before the images go away
        for (VkSemaphore s : render_finished_) vkDestroySemaphore(device_.device(), s, nullptr);
        render_finished_.clear();
        if (swapchain_) vkDestroySwapchainKHR(device_.device(), swapchain_, nullptr);
        swapchain_ = VK_NULL_HANDLE;
    }

    void recreate() {
        stale_ = false;
        VkPhysicalDevice pd = device_.physical();
        VkSurfaceKHR surface = device_.surface();
        VkSurfaceCapabilitiesKHR caps;
        check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(pd, surface, &caps), "vkGetPhysicalDeviceSurfaceCapabilitiesKHR", "swapchain");
        VkExtent2D extent = caps.currentExtent;
        if (extent.width == UINT32_MAX) {  // the surface lets the swapchain pick
            extent.width = std::clamp(requested_w_, caps.minImageExtent.width, caps.maxImageExtent.width);
            extent.height = std::clamp(requested_h_, caps.minImageExtent.height, caps.maxImageExtent.height);
        }
        destroy_chain();
        extent_ = {0, 0};
        if (extent.width == 0 || extent.height == 0 || requested_w_ == 0 || requested_h_ == 0) return;

        const FormatChoice fmt = choose_format(pd, surface);
        format_ = fmt.rhi;
        VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
        ci.surface = surface;
        ci.minImageCount = caps.minImageCount + 1;
        if (caps.maxImageCount) ci.minImageCount = std::min(ci.minImageCount, caps.maxImageCount);
        ci.imageFormat = fmt.vk.format;
        ci.imageColorSpace = fmt.vk.colorSpace;
        ci.imageExtent = extent;
        ci.imageArrayLayers = 1;
        ci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                        (caps.supportedUsageFlags & (VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT));
        ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
        ci.preTransform = caps.currentTransform;
        ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
        for (auto a : {VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR, VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR, VK_COMPOSITE_ALPHA_PRE_MULTIPLIED_BIT_KHR,
                       VK_COMPOSITE_ALPHA_POST_MULTIPLIED_BIT_KHR}) {
            if (caps.supportedCompositeAlpha & a) {
                ci.compositeAlpha = a;
                break;
            }
        }
        ci.presentMode = choose_present_mode(pd, surface, vsync_);
        ci.clipped = VK_TRUE;
        check(vkCreateSwapchainKHR(device_.device(), &ci, nullptr, &swapchain_), "vkCreateSwapchainKHR", "swapchain");
        extent_ = extent;

        uint32_t n = 0;
        vkGetSwapchainImagesKHR(device_.device(), swapchain_, &n, nullptr);
        std::vector<VkImage> images(n);
        vkGetSwapchainImagesKHR(device_.device(), swapchain_, &n, images.data());
        VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
        for (uint32_t i = 0; i < n; ++i) {
            rhi::TextureDesc d;
            d.format = format_;
            d.width = extent.width;
            d.height = extent.height;
            d.usage = rhi::kTextureRenderTarget;
            d.name = "swapchain image " + std::to_string(i);
            images_.push_back(std::make_unique<VulkanTexture>(device_, d, images[i]));
            VkSemaphore s = VK_NULL_HANDLE;
            check(vkCreateSemaphore(device_.device(), &si, nullptr, &s), "vkCreateSemaphore", "swapchain");
            render_finished_.push_back(s);
        }
    }

    VulkanDevice& device_;
    bool vsync_;
    uint32_t requested_w_, requested_h_;
    VkSwapchainKHR swapchain_ = VK_NULL_HANDLE;
    VkExtent2D extent_{0, 0};
    rhi::Format format_ = rhi::Format::BGRA8_SRGB;
    std::vector<std::unique_ptr<VulkanTexture>> images_;
    std::vector<VkSemaphore> render_finished_;  // per image: reused only when that image returns
    std::array<Frame, kFramesInFlight> frames_{};
    uint32_t frame_ = 0;
    uint32_t image_index_ = 0;
    bool acquired_ = false;
    bool stale_ = false;
};

}  // namespace

std::unique_ptr<rhi::Swapchain> make_swapchain(VulkanDevice& device, uint32_t width, uint32_t height, bool vsync) {
    return std::make_unique<VulkanSwapchain>(device, width, height, vsync);
}

}  // namespace hm::vk
