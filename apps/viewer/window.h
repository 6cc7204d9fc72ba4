// The viewer's GLFW window and what it gives the RHI (rhi::WindowSystem). The only file of the
// viewer that sees GLFW's Vulkan / GL glue; the rest of the app sees rhi/ and renderer/ only.
#pragma once

#include <cstdint>
#include <string>

#include "hm/rhi/types.h"

struct GLFWwindow;

namespace hm::viewer {

class Window {
public:
    // Opens a window for `backend` (no client API for Vulkan; a GL 4.5 core context, current on
    // this thread, for GL). Throws std::runtime_error with a message naming the other backend
    // when the window system or the API is not available.
    Window(rhi::Backend backend, uint32_t width, uint32_t height, const std::string& title);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    GLFWwindow* handle() const { return window_; }
    rhi::WindowSystem window_system() const;
    void framebuffer_size(uint32_t& w, uint32_t& h) const;
    void set_vsync(bool on);

private:
    rhi::Backend backend_;
    GLFWwindow* window_ = nullptr;
};

}  // namespace hm::viewer
