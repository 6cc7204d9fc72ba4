// The null backend's hooks for the shared reliability tests (tests/support/backend_hooks.h): it
// has no API below the RHI to provoke (the case does not run on it: it is no [contract] case), and
// its stand-in for a driver's debug callback (null::inject_message) fabricates messages.
#include <catch2/catch.hpp>

#include "backend_hooks.h"
#include "hm/rhi_null/null_device.h"

using namespace hm;

namespace {

void provoke_error_below_rhi(rhi::Device&) { FAIL("the null backend has no API below the RHI whose validation could be provoked"); }

void fabricate_message(rhi::Device& d, rhi::MessageType type, const char* text) {
    null::inject_message(d, {rhi::MessageSeverity::Warning, text, type});
}

const test::BackendHooks kHooks{.provoke_error_below_rhi = provoke_error_below_rhi, .fabricate_message = fabricate_message};
const bool registered = test::register_backend_hooks(rhi::Backend::Null, kHooks);

}  // namespace
