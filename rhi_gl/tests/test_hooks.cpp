// The GL backend's hooks for the shared reliability tests (tests/support/backend_hooks.h): a
// deliberate GL error that reaches take_messages() through KHR_debug, and a message sent through
// the KHR_debug callback.
#include <catch2/catch.hpp>

#include "backend_hooks.h"
#include "gl_device_impl.h"
#include "harness.h"

using namespace hm;

namespace {

void provoke_error_below_rhi(rhi::Device& d) {
    auto& gd = dynamic_cast<gl::GlDevice&>(d);
    test::require_no_messages(d, "before the GL error");
    gd.gl().Enable(0x7FFF);  // not a capability: GL_INVALID_ENUM
    const auto msgs = d.take_messages();
    INFO(test::joined_messages(msgs));
    REQUIRE(!msgs.empty());
    CHECK((test::any_message_contains(msgs, "INVALID_ENUM") || test::any_message_contains(msgs, "invalid enum") ||
           test::any_message_contains(msgs, "GL_INVALID")));
}

void fabricate_message(rhi::Device& d, rhi::MessageType type, const char* text) {
    const GLenum gl_type = type == rhi::MessageType::Performance  ? GL_DEBUG_TYPE_PERFORMANCE
                           : type == rhi::MessageType::Validation ? GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR
                                                                  : GL_DEBUG_TYPE_OTHER;
    // The NVIDIA driver's note about a storage buffer it moved to host memory came this way.
    gl::GlDevice::debug_callback(GL_DEBUG_SOURCE_API, gl_type, 131186, GL_DEBUG_SEVERITY_MEDIUM, -1, text, &dynamic_cast<gl::GlDevice&>(d));
}

const test::BackendHooks kHooks{.provoke_error_below_rhi = provoke_error_below_rhi, .fabricate_message = fabricate_message};
const bool registered = test::register_backend_hooks(rhi::Backend::GL, kHooks);

}  // namespace
