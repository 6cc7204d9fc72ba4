#include "gl_context.h"

#include <dlfcn.h>

#define EGL_NO_X11  // headless: keep Xlib types out of eglplatform.h
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstring>
#include <optional>
#include <vector>

namespace hm::gl {

std::string provider_alternatives(rhi::GlContext failed) {
    std::string alt;
    for (rhi::GlContext c : {rhi::GlContext::Osmesa, rhi::GlContext::Egl, rhi::GlContext::External}) {
        if (c == failed) continue;
        if (!alt.empty()) alt += ", ";
        alt += c == rhi::GlContext::Osmesa ? "OSMesa" : c == rhi::GlContext::Egl ? "EGL (surfaceless/device)" : "External (a window)";
    }
    return "Try another GL context provider (" + alt + ") or --backend vulkan.";
}

namespace {

[[noreturn]] void fail(rhi::GlContext provider, const std::string& reason) {
    const char* name = provider == rhi::GlContext::Osmesa ? "osmesa" : provider == rhi::GlContext::Egl ? "egl" : "external";
    throw rhi::Error(rhi::ErrorCode::Driver,
                     std::string("GL context provider '") + name + "' failed: " + reason + ". " + provider_alternatives(provider));
}

bool is_software_renderer(const char* renderer) {
    return renderer &&
           (std::strstr(renderer, "llvmpipe") || std::strstr(renderer, "softpipe") || std::strstr(renderer, "Software Rasterizer"));
}

// ---- OSMesa ---------------------------------------------------------------------------------
// Declared here rather than through <GL/osmesa.h>: that header drags in <GL/gl.h>, which
// clashes with glcorearb.h, and the library is opened with dlopen anyway (Mesa 25.1+ and the
// GPU machine have no OSMesa, and the binary must still start there).
constexpr int kOsmesaFormat = 0x22;
constexpr int kOsmesaRgba = 0x1908;  // GL_RGBA
constexpr int kOsmesaDepthBits = 0x30;
constexpr int kOsmesaStencilBits = 0x31;
constexpr int kOsmesaProfile = 0x33;
constexpr int kOsmesaCoreProfile = 0x34;
constexpr int kOsmesaContextMajor = 0x36;
constexpr int kOsmesaContextMinor = 0x37;

using OSMesaContext = void*;
using PfnOsmesaCreateContextAttribs = OSMesaContext (*)(const int* attribs, OSMesaContext share);
using PfnOsmesaMakeCurrent = unsigned char (*)(OSMesaContext, void* buffer, GLenum type, GLsizei w, GLsizei h);
using PfnOsmesaDestroyContext = void (*)(OSMesaContext);
using PfnOsmesaGetProcAddress = void* (*)(const char* name);

class OsmesaContextProvider final : public Context {
public:
    OsmesaContextProvider() {
        const auto p = rhi::GlContext::Osmesa;
        for (const char* lib : {"libOSMesa.so.8", "libOSMesa.so"}) {
            lib_ = dlopen(lib, RTLD_NOW | RTLD_LOCAL);
            if (lib_) break;
        }
        if (!lib_)
            fail(p, std::string("cannot load libOSMesa.so.8 or libOSMesa.so (") + dlerror() +
                        "); on Debian install libosmesa6, note Mesa 25.1+ no longer ships OSMesa");
        auto create = reinterpret_cast<PfnOsmesaCreateContextAttribs>(dlsym(lib_, "OSMesaCreateContextAttribs"));
        make_current_ = reinterpret_cast<PfnOsmesaMakeCurrent>(dlsym(lib_, "OSMesaMakeCurrent"));
        destroy_ = reinterpret_cast<PfnOsmesaDestroyContext>(dlsym(lib_, "OSMesaDestroyContext"));
        get_proc_ = reinterpret_cast<PfnOsmesaGetProcAddress>(dlsym(lib_, "OSMesaGetProcAddress"));
        if (!create || !make_current_ || !destroy_ || !get_proc_) {
            dlclose(lib_);
            fail(p, "libOSMesa lacks OSMesaCreateContextAttribs/OSMesaMakeCurrent/OSMesaGetProcAddress (too old)");
        }
        // No depth in the default framebuffer: everything renders into FBOs (OSMesa would give
        // 24-bit depth anyway, PLATFORM.md).
        const int attribs[] = {kOsmesaFormat,
                               kOsmesaRgba,
                               kOsmesaDepthBits,
                               0,
                               kOsmesaStencilBits,
                               0,
                               kOsmesaProfile,
                               kOsmesaCoreProfile,
                               kOsmesaContextMajor,
                               4,
                               kOsmesaContextMinor,
                               5,
                               0};
        ctx_ = create(attribs, nullptr);
        if (!ctx_) {
            dlclose(lib_);
            fail(p, "OSMesaCreateContextAttribs could not create a GL 4.5 core context");
        }
        // The context needs some buffer to be current; 1x1 is enough since nothing draws to it.
        if (!make_current_(ctx_, pixel_, GL_UNSIGNED_BYTE, 1, 1)) {
            destroy_(ctx_);
            dlclose(lib_);
            fail(p, "OSMesaMakeCurrent failed");
        }
    }
    ~OsmesaContextProvider() override {
        make_current_(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
        destroy_(ctx_);
        // libOSMesa stays loaded: Mesa registers atexit handlers and TLS destructors that
        // would crash if the library were unmapped before process exit.
    }
    const char* kind() const override { return "osmesa"; }
    void* get_proc_address(const char* name) const override { return get_proc_(name); }

private:
    void* lib_ = nullptr;
    OSMesaContext ctx_ = nullptr;
    PfnOsmesaMakeCurrent make_current_ = nullptr;
    PfnOsmesaDestroyContext destroy_ = nullptr;
    PfnOsmesaGetProcAddress get_proc_ = nullptr;
    alignas(4) unsigned char pixel_[4] = {};
};

// ---- EGL ------------------------------------------------------------------------------------
bool has_extension(const char* list, const char* ext) {
    if (!list) return false;
    const size_t n = std::strlen(ext);
    for (const char* p = list; (p = std::strstr(p, ext)); p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

struct EglCandidate {
    EGLDisplay display = EGL_NO_DISPLAY;
    std::string origin;  // for messages: "EGL device 0 (/dev/dri/renderD128)", "surfaceless"
};

class EglContextProvider final : public Context {
public:
    explicit EglContextProvider(const std::string& adapter) {
        const auto p = rhi::GlContext::Egl;
        const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
        if (!client_ext) fail(p, "libEGL has no client extensions (EGL 1.5 / EGL_EXT_client_extensions needed)");

        auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
        if (!get_platform_display) fail(p, "eglGetPlatformDisplayEXT is missing (EGL_EXT_platform_base)");

        // The device platform is the only GL on the headless GPU machine; surfaceless is Mesa's
        // headless path and the fallback.
        std::vector<EglCandidate> candidates;
        auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
        auto query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
        if (has_extension(client_ext, "EGL_EXT_platform_device") && query_devices) {
            EGLint count = 0;
            EGLDeviceEXT devices[16];
            if (query_devices(16, devices, &count)) {
                for (EGLint i = 0; i < count; ++i) {
                    std::string origin = "EGL device " + std::to_string(i);
                    if (query_device_string) {
                        const char* dev_ext = query_device_string(devices[i], EGL_EXTENSIONS);
                        const char* file = has_extension(dev_ext, "EGL_EXT_device_drm")
                                               ? query_device_string(devices[i], EGL_DRM_DEVICE_FILE_EXT)
                                               : nullptr;
                        if (file) origin += std::string(" (") + file + ")";
                    }
                    EGLDisplay d = get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
                    if (d != EGL_NO_DISPLAY) candidates.push_back({d, origin});
                }
            }
        }
        if (has_extension(client_ext, "EGL_MESA_platform_surfaceless")) {
            EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
            if (d != EGL_NO_DISPLAY) candidates.push_back({d, "surfaceless"});
        }
        if (candidates.empty()) fail(p, "neither the EGL device platform nor EGL_PLATFORM_SURFACELESS_MESA gave a display");

        // Try each candidate; keep the first hardware one that matches `adapter`, else the
        // first software one. Creating a context is the only reliable way to learn GL_RENDERER.
        std::string tried;
        struct Made {
            EGLDisplay display;
            EGLContext context;
            std::string renderer;
            std::string origin;
        };
        std::optional<Made> software;
        for (const EglCandidate& c : candidates) {
            std::string why;
            EGLContext ctx = try_create(c.display, why);
            if (ctx == EGL_NO_CONTEXT) {
                tried += "\n  " + c.origin + ": " + why;
                eglTerminate(c.display);
                continue;
            }
            auto get_string = reinterpret_cast<PFNGLGETSTRINGPROC>(eglGetProcAddress("glGetString"));
            const char* r = get_string ? reinterpret_cast<const char*>(get_string(GL_RENDERER)) : nullptr;
            std::string renderer = r ? r : "?";
            tried += "\n  " + c.origin + ": " + renderer;
            const bool match = adapter.empty() || renderer.find(adapter) != std::string::npos;
            // The same display can come back twice (a device and surfaceless on one Mesa); keep
            // it only once.
            const bool duplicate = software && software->display == c.display;
            if (match && !is_software_renderer(renderer.c_str())) {
                // Releasing the software candidate unbinds whatever is current on this thread
                // (EGL releases per thread, not per display), so make the choice current again.
                if (software && !duplicate) release(software->display, software->context);
                display_ = c.display;
                context_ = ctx;
                if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
                    release(display_, context_);
                    fail(p, "eglMakeCurrent failed on " + c.origin);
                }
                return;
            }
            if (match && !software) {
                software = Made{c.display, ctx, renderer, c.origin};
                continue;
            }
            if (duplicate) {
                eglMakeCurrent(c.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
                eglDestroyContext(c.display, ctx);
            } else {
                release(c.display, ctx);
            }
        }
        if (!software) {
            fail(p, adapter.empty() ? "no EGL display gave a GL 4.5 core context:" + tried
                                    : "no EGL device has a GL_RENDERER containing '" + adapter + "'; found:" + tried);
        }
        display_ = software->display;
        context_ = software->context;
        if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
            release(display_, context_);
            fail(p, "eglMakeCurrent failed on " + software->origin);
        }
    }
    ~EglContextProvider() override { release(display_, context_); }
    const char* kind() const override { return "egl"; }
    void* get_proc_address(const char* name) const override { return reinterpret_cast<void*>(eglGetProcAddress(name)); }

private:
    static void release(EGLDisplay d, EGLContext c) {
        eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (c != EGL_NO_CONTEXT) eglDestroyContext(d, c);
        eglTerminate(d);
    }

    // Initialises `d`, creates a 4.5 core context and makes it current without a surface.
    static EGLContext try_create(EGLDisplay d, std::string& why) {
        EGLint major = 0, minor = 0;
        if (!eglInitialize(d, &major, &minor)) {
            why = "eglInitialize failed";
            return EGL_NO_CONTEXT;
        }
        const char* ext = eglQueryString(d, EGL_EXTENSIONS);
        if (!has_extension(ext, "EGL_KHR_surfaceless_context")) {
            why = "no EGL_KHR_surfaceless_context";
            return EGL_NO_CONTEXT;
        }
        if (!eglBindAPI(EGL_OPENGL_API)) {
            why = "eglBindAPI(EGL_OPENGL_API) failed";
            return EGL_NO_CONTEXT;
        }
        EGLConfig config = EGL_NO_CONFIG_KHR;
        if (!has_extension(ext, "EGL_KHR_no_config_context")) {
            const EGLint attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
            EGLint n = 0;
            if (!eglChooseConfig(d, attribs, &config, 1, &n) || n == 0) {
                why = "no EGL config with EGL_OPENGL_BIT";
                return EGL_NO_CONTEXT;
            }
        }
        const EGLint ctx_attribs[] = {
            EGL_CONTEXT_MAJOR_VERSION,           4,       EGL_CONTEXT_MINOR_VERSION, 5, EGL_CONTEXT_OPENGL_PROFILE_MASK,
            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        EGLContext ctx = eglCreateContext(d, config, EGL_NO_CONTEXT, ctx_attribs);
        if (ctx == EGL_NO_CONTEXT) {
            why = "eglCreateContext(4.5 core) failed, error 0x" + hex(eglGetError());
            return EGL_NO_CONTEXT;
        }
        if (!eglMakeCurrent(d, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
            why = "eglMakeCurrent(EGL_NO_SURFACE) failed, error 0x" + hex(eglGetError());
            eglDestroyContext(d, ctx);
            return EGL_NO_CONTEXT;
        }
        return ctx;
    }
    static std::string hex(EGLint v) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "%04x", static_cast<unsigned>(v));
        return buf;
    }

    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
};

// ---- External (a window owns the context) ------------------------------------------------------
class ExternalContextProvider final : public Context {
public:
    explicit ExternalContextProvider(std::function<void*(const char*)> get_proc) : get_proc_(std::move(get_proc)) {}
    const char* kind() const override { return "external"; }
    void* get_proc_address(const char* name) const override { return get_proc_(name); }

private:
    std::function<void*(const char*)> get_proc_;
};

}  // namespace

std::unique_ptr<Context> create_context(const rhi::DeviceDesc& desc) {
    switch (desc.gl_context) {
        case rhi::GlContext::Osmesa: return std::make_unique<OsmesaContextProvider>();
        case rhi::GlContext::Egl: return std::make_unique<EglContextProvider>(desc.adapter);
        case rhi::GlContext::External:
            if (!desc.window || !desc.window->gl || !desc.window->gl->get_proc_address)
                fail(rhi::GlContext::External,
                     "DeviceDesc::window with WindowSystem::gl (get_proc_address) is required "
                     "(the window's context must be current on this thread)");
            return std::make_unique<ExternalContextProvider>(desc.window->gl->get_proc_address);
    }
    throw rhi::Error(rhi::ErrorCode::Driver, "GL backend: unknown GlContext value");
}

}  // namespace hm::gl
