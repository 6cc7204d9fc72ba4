#include "window.h"

#include <stdexcept>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

namespace hm::viewer {
namespace {

std::string g_glfw_error;

void on_glfw_error(int code, const char* text) {
    g_glfw_error = text ? text : "unknown GLFW error";
    (void)code;
}

const char* other(rhi::Backend b) { return b == rhi::Backend::Vulkan ? "--backend gl" : "--backend vulkan"; }

}  // namespace

Window::Window(rhi::Backend backend, uint32_t width, uint32_t height, const std::string& title) : backend_(backend) {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit())
        throw std::runtime_error("cannot open a window: GLFW could not start (" + g_glfw_error +
                                 "). Is there a display (DISPLAY / WAYLAND_DISPLAY)? Neither --backend vulkan nor --backend gl "
                                 "can open a window without one: run it through xvfb-run -a, or render headless with hm_render.");
    if (backend == rhi::Backend::Vulkan) {
        if (!glfwVulkanSupported()) {
            glfwTerminate();
            throw std::runtime_error("Vulkan cannot present to this window system (no Vulkan loader/ICD with surface support: " +
                                     g_glfw_error + "). Try " + other(backend) + ".");
        }
        glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    } else {
        glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        glfwWindowHint(GLFW_DEPTH_BITS, 0);  // the backend renders into its own FBOs
        glfwWindowHint(GLFW_STENCIL_BITS, 0);
    }
    window_ = glfwCreateWindow(int(width), int(height), title.c_str(), nullptr, nullptr);
    if (!window_) {
        const std::string why = g_glfw_error;
        glfwTerminate();
        throw std::runtime_error(std::string("cannot create a ") + (backend == rhi::Backend::Vulkan ? "Vulkan" : "OpenGL 4.5 core") +
                                 " window: " + why + ". Try " + other(backend) + ".");
    }
    if (backend == rhi::Backend::GL) {
        glfwMakeContextCurrent(window_);
        glfwSwapInterval(1);
    }
}

Window::~Window() {
    if (window_) glfwDestroyWindow(window_);
    glfwTerminate();
}

rhi::WindowSystem Window::window_system() const {
    rhi::WindowSystem ws;
    GLFWwindow* w = window_;
    if (backend_ == rhi::Backend::Vulkan) {
        uint32_t n = 0;
        const char** ext = glfwGetRequiredInstanceExtensions(&n);
        rhi::VulkanWindow& vk = ws.vulkan.emplace();
        for (uint32_t i = 0; i < n; ++i) vk.instance_extensions.emplace_back(ext[i]);
        vk.create_surface = [w](void* instance) -> uint64_t {
            VkSurfaceKHR surface = VK_NULL_HANDLE;
            if (glfwCreateWindowSurface(static_cast<VkInstance>(instance), w, nullptr, &surface) != VK_SUCCESS) return 0;
            return reinterpret_cast<uint64_t>(surface);
        };
    } else if (backend_ == rhi::Backend::GL) {
        rhi::GlWindow& gl = ws.gl.emplace();
        gl.get_proc_address = [](const char* name) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); };
        gl.swap_buffers = [w] { glfwSwapBuffers(w); };
    }
    ws.framebuffer_size = [w](uint32_t& fw, uint32_t& fh) {
        int x = 0, y = 0;
        glfwGetFramebufferSize(w, &x, &y);
        fw = uint32_t(std::max(x, 0));
        fh = uint32_t(std::max(y, 0));
    };
    return ws;
}

void Window::framebuffer_size(uint32_t& w, uint32_t& h) const {
    int x = 0, y = 0;
    glfwGetFramebufferSize(window_, &x, &y);
    w = uint32_t(std::max(x, 0));
    h = uint32_t(std::max(y, 0));
}

void Window::set_vsync(bool on) {
    if (backend_ == rhi::Backend::GL) glfwSwapInterval(on ? 1 : 0);
}

}  // namespace hm::viewer
