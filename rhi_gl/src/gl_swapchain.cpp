#include "gl_swapchain.h"

#include "gl_device_impl.h"
#include "gl_resources.h"

namespace hm::gl {

GlSwapchain::GlSwapchain(GlDevice& device, uint32_t width, uint32_t height) : device_(device) { do_resize(width, height); }

void GlSwapchain::do_resize(uint32_t width, uint32_t height) {
    texture_.reset();
    width_ = width;
    height_ = height;
    if (width == 0 || height == 0) return;
    texture_ = device_.create_texture({.type = rhi::TextureType::Tex2D,
                                       .format = rhi::Format::RGBA8_SRGB,
                                       .width = width,
                                       .height = height,
                                       .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                       .name = "swapchain"});
}

const rhi::Texture* GlSwapchain::do_acquire() { return texture_.get(); }

void GlSwapchain::do_present() {
    if (!texture_) return;
    const GlApi& gl = device_.gl();
    const auto& tex = static_cast<const GlTexture&>(*texture_);
    const FramebufferAttachment color{&tex, 0, 0};
    const GLuint fbo = device_.framebuffer(std::span(&color, 1), nullptr);
    uint32_t dst_w = width_, dst_h = height_;
    if (device_.desc().window && device_.desc().window->framebuffer_size) device_.desc().window->framebuffer_size(dst_w, dst_h);
    // The texture holds sRGB-encoded bytes already; with FRAMEBUFFER_SRGB off the blit copies
    // them untouched whether or not the window's framebuffer is sRGB-capable. The scissor
    // would clip the blit.
    device_.barrier_if_needed(GL_FRAMEBUFFER_BARRIER_BIT);  // a compute pass may have written it
    gl.Disable(GL_FRAMEBUFFER_SRGB);
    gl.Disable(GL_SCISSOR_TEST);
    // Texture rows are stored top row first (Vulkan's order, parity rule 1); the window's
    // framebuffer has its bottom row first, so the blit flips.
    gl.BlitNamedFramebuffer(fbo, 0, 0, 0, static_cast<GLint>(width_), static_cast<GLint>(height_), 0, static_cast<GLint>(dst_h),
                            static_cast<GLint>(dst_w), 0, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    gl.Enable(GL_SCISSOR_TEST);
    gl.Enable(GL_FRAMEBUFFER_SRGB);
    // Leave the window's framebuffer bound for the swap: some window systems (OSMesa among
    // them) only flush the default framebuffer to the window while it is bound.
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    device_.check_errors("Swapchain::present (glBlitNamedFramebuffer)");
    if (device_.desc().window && device_.desc().window->gl && device_.desc().window->gl->swap_buffers)
        device_.desc().window->gl->swap_buffers();
}

}  // namespace hm::gl
