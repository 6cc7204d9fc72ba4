// The harness's own honesty (issue 36). This case's name holds every character Catch2's test
// spec parser treats specially that a name read from source may hold (hm_catch_cases refuses
// quotes and backslashes). It is registered through hm_catch_spec like every other case, so it
// runs only if the escaping is complete (with '-w NoTests' an unmatched spec fails, and
// scripts/check_test_ran.py fails a registered case that did not run).
#include <catch2/catch.hpp>

#include <string>

TEST_CASE("harness: a name with [0, 1], a ~tilde, [a tag] and ,commas, runs", "[harness]") {
    const std::string name = Catch::getResultCapture().getCurrentTestName();
    CHECK(name == "harness: a name with [0, 1], a ~tilde, [a tag] and ,commas, runs");
}
