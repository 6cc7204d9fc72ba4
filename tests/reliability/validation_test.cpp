// The validation the whole suite relies on is really on: a deliberate synchronization hazard
// reaches take_messages() on Vulkan (Khronos layer with synchronization validation), and a
// deliberate GL error reaches it through KHR_debug on GL, and one of Dawn's through its error
// callback. Each goes around the RHI (which never produces them) in the backend's own hooks,
// rhi_<name>/tests/test_hooks.cpp (tests/support/backend_hooks.h). Messages are classified on purpose:
// a performance note reaches the test's output without failing it, a validation warning fails.
#include <catch2/catch.hpp>

#include <algorithm>

#include "backend_hooks.h"
#include "harness.h"
#include "skip.h"
#include "hm/rhi_null/null_device.h"
#include "rhi_error.h"

using namespace hm;

namespace {

// The hooks of the backend under test; fails naming where a backend registers them.
const test::BackendHooks& hooks_under_test() {
    const auto& cfg = test::backend_under_test();
    const test::BackendHooks* hooks = test::backend_hooks(cfg.backend);
    if (!hooks || !hooks->provoke_error_below_rhi)
        FAIL("no below-the-RHI validation is known for backend " << cfg.name << "; register its deliberate error in rhi_"
                                                                 << rhi::to_string(cfg.backend) << "/tests/test_hooks.cpp");
    return *hooks;
}

}  // namespace

TEST_CASE("a deliberate misuse below the RHI is reported by the validation the tests rely on", "[reliability][validation]") {
    const auto& cfg = test::backend_under_test();
    const test::BackendHooks& hooks = hooks_under_test();
    auto d = test::make_device(cfg);
    hooks.provoke_error_below_rhi(*d);
    test::require_no_messages(*d, "after the deliberate error");
}

namespace {

// Sends one message through the backend's own debug path, as its driver would: the
// VK_EXT_debug_utils callback, the KHR_debug callback, the null backend's stand-in (each
// backend's rhi_<name>/tests/test_hooks.cpp).
void fabricate(rhi::Device& d, rhi::MessageType type, const char* text) { hooks_under_test().fabricate_message(d, type, text); }

}  // namespace

TEST_CASE("performance notes are reported without failing a test, validation warnings fail it", "[reliability][validation][contract]") {
    // Dawn reports errors only (uncaptured errors, device loss): it has no warning or performance
    // note to classify, and the backend no debug path to send one through.
    if (!hooks_under_test().fabricate_message) return test::skip(hooks_under_test().no_fabricate_reason);
    auto d = test::make_device(test::backend_under_test());
    test::require_no_messages(*d, "a fresh device");

    fabricate(*d, rhi::MessageType::Performance, "fabricated: buffer object will use host memory");
    std::vector<rhi::Message> msgs = d->take_messages();
    REQUIRE(msgs.size() == 1);
    CHECK(msgs[0].type == rhi::MessageType::Performance);
    CHECK(msgs[0].severity == rhi::MessageSeverity::Warning);
    test::SortedMessages sorted = test::sort_messages(msgs);
    CHECK(sorted.failures.empty());
    CHECK(sorted.notes.size() == 1);
    // A test that asks for performance messages gets them as failures.
    CHECK(test::sort_messages(msgs, true).failures.size() == 1);
    // And through require_no_messages itself: reported, not failed.
    fabricate(*d, rhi::MessageType::Performance, "fabricated: second performance note");
    test::require_no_messages(*d, "after a performance note");

    for (const rhi::MessageType type : {rhi::MessageType::Validation, rhi::MessageType::Other}) {
        INFO(rhi::to_string(type));
        fabricate(*d, type, "fabricated: a warning that must fail");
        msgs = d->take_messages();
        REQUIRE(msgs.size() == 1);
        CHECK(msgs[0].type == type);
        sorted = test::sort_messages(msgs);
        CHECK(sorted.failures.size() == 1);
        CHECK(sorted.notes.empty());
    }
    test::require_no_messages(*d, "at the end");
}

namespace {
rhi::SubmissionId submit_timer(rhi::Device& d, const std::string& timer) {
    auto cmd = d.begin_commands();
    cmd->begin_timer(timer);
    cmd->end_timer();
    return d.submit(*cmd);
}
}  // namespace

// A GPU that never finishes, on the null device (null::hold_submissions): every wait has a bound.
TEST_CASE("a wait past its bound is an error naming the submission (null device held)", "[reliability][validation][contract]") {
    auto d = null::create_device({});
    const rhi::SubmissionId done = submit_timer(*d, "done");
    d->wait(done);
    null::hold_submissions(*d, true);
    const rhi::SubmissionId held = submit_timer(*d, "held");
    CHECK_FALSE(d->is_complete(held));
    REQUIRE_THROWS_MATCHES(d->wait(held, std::chrono::milliseconds(10)), rhi::Error,
                           test::IsRhiError(rhi::ErrorCode::Timeout, "rhi::wait(" + std::to_string(held) + "): submission " +
                                                                         std::to_string(held) + " did not complete within 10 ms"));
    REQUIRE_THROWS_MATCHES(d->timer_results(held), rhi::Error, test::IsRhiError(rhi::ErrorCode::Misuse, "has not completed yet"));
    null::hold_submissions(*d, false);
    d->wait(held);
    CHECK(d->timer_results(held).at(0).name == "held");
}
