// A capability the device under test lacks (issue 36): the case says so with its reason and
// returns; support/main.cpp then ends the process with exit code 77, which ctest counts as
// skipped (SKIP_RETURN_CODE), apart from passes, and prints the reason. A case that is skipped
// on every device is caught by scripts/check_test_ran.py.
#pragma once

#include <string>

namespace hm::test {

// Records that the running case cannot run on this device, naming what is missing. A case
// skipped on every device it is registered on fails the run (scripts/check_test_ran.py)...
void skip(const std::string& reason);
// ...unless what it needs is an optional capability that no CPU device of the matrix has and a
// GPU does (8x MSAA): it is then listed apart as "runs on no device here".
void skip_optional(const std::string& reason);

}  // namespace hm::test
