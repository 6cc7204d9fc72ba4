// The harness's own honesty (issue 36). This case's name holds every character Catch2's test
// spec parser treats specially that a name read from source may hold (hm_catch_cases refuses
// quotes and backslashes). It is registered through hm_catch_spec like every other case, so it
// runs only if the escaping is complete (with '-w NoTests' an unmatched spec fails, and
// scripts/check_test_ran.py fails a registered case that did not run).
#include <catch2/catch.hpp>

#include <string>

#include "hm/rhi/types.h"

TEST_CASE("harness: a name with [0, 1], a ~tilde, [a tag] and ,commas, runs", "[harness]") {
    const std::string name = Catch::getResultCapture().getCurrentTestName();
    CHECK(name == "harness: a name with [0, 1], a ~tilde, [a tag] and ,commas, runs");
}

// Issue 28: probes that tests/support/unsupported_probe.sh runs one by one, checking each exit
// code: an Unsupported rhi::Error that escapes a case makes it a skip naming the feature (77),
// one a case expects is a pass (0), and any other escaping error is a failure. Hidden ([.]) and
// declared through PROBE_CASE, so that no registration runs them as cases of their own.
#define PROBE_CASE TEST_CASE
namespace {
void throw_unsupported() { throw hm::rhi::Error::unsupported("depth clamp", "probe: this device has no depth clamp"); }
}  // namespace

PROBE_CASE("harness probe: an Unsupported error escapes", "[.probe]") { throw_unsupported(); }
PROBE_CASE("harness probe: an Unsupported error is expected", "[.probe]") { REQUIRE_THROWS_AS(throw_unsupported(), hm::rhi::Error); }
PROBE_CASE("harness probe: a Misuse error escapes", "[.probe]") { throw hm::rhi::Error(hm::rhi::ErrorCode::Misuse, "probe: misuse"); }
PROBE_CASE("harness probe: an Unsupported error escapes after a failure", "[.probe]") {
    CHECK(1 == 2);
    throw_unsupported();
}
