#include "window.h"

#include <stdexcept>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

// GLFW's X11 accessors (glfw3native.h would pull in the Xrandr headers for two declarations):
// exported by Debian's libglfw3, which is built for X11.
extern "C" void* glfwGetX11Display(void);
extern "C" unsigned long glfwGetX11Window(GLFWwindow* window);

namespace hm::viewer {
namespace {

std::string g_glfw_error;

void on_glfw_error(int code, const char* text) {
    g_glfw_error = text ? text : "unknown GLFW error";
    (void)code;
}

const char* other(rhi::Backend b) { return b == rhi::Backend::GL ? "--backend vulkan" : "--backend gl"; }

}  // namespace

Window::Window(rhi::Backend backend, uint32_t width, uint32_t height, const std::string& title) : backend_(backend) {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit())
        throw std::runtime_error("cannot open a window: GLFW could not start (" + g_glfw_error +
                                 "). Is there a display (DISPLAY / WAYLAND_DISPLAY)? No backend "
                                 "can open a window without one: run it through xvfb-run -a, or render headless with hm_render.");
    if (backend == rhi::Backend::Vulkan) {
        if (!glfwVulkanSupported()) {
            glfwTerminate();
            throw std::runtime_error("Vulkan cannot present to this window system (no Vulkan loader/ICD with surface support: " +
                                     g_glfw_error + "). Try " + other(backend) + ".");
        }
        glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    } else if (backend == rhi::Backend::GL) {
        glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        glfwWindowHint(GLFW_DEPTH_BITS, 0);  // the backend renders into its own FBOs
        glfwWindowHint(GLFW_STENCIL_BITS, 0);
    } else {
        // Every other backend (WebGPU) makes its own surface from the native window (X11 here,
        // rhi::NativeWindow); GLFW only opens it.
        if (!glfwGetX11Display()) {
            glfwTerminate();
            throw std::runtime_error(std::string("--backend ") + rhi::to_string(backend) +
                                     " presents to X11 windows only (GLFW has no X11 display here); "
                                     "run it under X11 or xvfb-run -a, render headless with hm_render --backend " +
                                     rhi::to_string(backend) + ", or try --backend vulkan.");
        }
        glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    }
    window_ = glfwCreateWindow(int(width), int(height), title.c_str(), nullptr, nullptr);
    if (!window_) {
        const std::string why = g_glfw_error;
        glfwTerminate();
        throw std::runtime_error(std::string("cannot create a ") +
                                 (backend == rhi::Backend::GL ? std::string("OpenGL 4.5 core") : rhi::to_string(backend)) +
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
    // The native handles, for whichever backend reads them (every backend but GL and Vulkan).
    if (void* display = glfwGetX11Display()) {
        rhi::NativeWindow& native = ws.native.emplace();
        native.x11_display = display;
        native.x11_window = glfwGetX11Window(w);
    }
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
