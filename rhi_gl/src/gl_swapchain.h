// The window's "swapchain" on GL: one offscreen RGBA8_SRGB texture the frame renders into like
// any other target (so the parity rules hold), blitted to the default framebuffer on present.
#pragma once

#include <memory>

#include "hm/rhi/device.h"

namespace hm::gl {

class GlDevice;

class GlSwapchain final : public rhi::Swapchain {
public:
    GlSwapchain(GlDevice& device, uint32_t width, uint32_t height);
    rhi::Format format() const override { return rhi::Format::RGBA8_SRGB; }
    uint32_t width() const override { return width_; }
    uint32_t height() const override { return height_; }
    const rhi::Texture* do_acquire() override;
    void do_present() override;
    void do_resize(uint32_t width, uint32_t height) override;

private:
    GlDevice& device_;
    std::unique_ptr<rhi::Texture> texture_;
    uint32_t width_ = 0;
    uint32_t height_ = 0;
};

}  // namespace hm::gl
