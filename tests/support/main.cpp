// The one Catch2 main of every test executable (issue 36: every test can fail).
// - A run that matches no test case fails (exit 2), whatever flags it was given.
// - Every case that ran is appended to $HM_TEST_RAN_LOG as "<device>\t<case>\t<result>", where
//   result is "ran" or "skipped: <reason>"; scripts/check_test_ran.py compares the log with the
//   registered tests after a ctest run.
// - A single case that called test::skip() and failed nothing exits 77 (ctest: skipped).
// - So does a case that an rhi::Error of code Unsupported escaped (issue 28): the device lacks
//   the feature it names, which is the skip's reason. Anything else that escapes fails the case.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "skip.h"
#include "hm/rhi/types.h"  // rhi::Error and its codes, header-only

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>

namespace {
// LeakSanitizer reports at exit, after the Vulkan loader, libEGL and the GL backend have
// dlclose'd the drivers and the validation layer: their frames would print as "<unknown module>"
// and no suppression (tests/reliability/lsan.supp) could name the library a leak is in. Opening
// them once more with RTLD_NODELETE keeps them mapped to the end, so every frame is named.
// A library that is not installed is simply skipped.
[[maybe_unused]] const bool kDriversKeptMapped = [] {
    for (const char* lib : {"libVkLayer_khronos_validation.so", "libvulkan_lvp.so", "libOSMesa.so.8",
                            "/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so", "libEGL_mesa.so.0"})
        dlopen(lib, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    return true;
}();
}  // namespace
#endif

namespace {

constexpr int kSkippedExit = 77;  // SKIP_RETURN_CODE of every registered case (tests/CMakeLists.txt)

struct CaseRecord {
    std::string name;
    std::string skip_reason;   // empty: ran
    bool optional = false;     // test::skip_optional
    uint64_t failed = 0;       // failed assertions, the escaped exception included
    bool unsupported = false;  // an Unsupported rhi::Error escaped the case (counted in `failed`)
};

std::vector<CaseRecord>& cases_run() {
    static std::vector<CaseRecord> cases;
    return cases;
}

// The reason of the last Unsupported rhi::Error translated (CATCH_TRANSLATE_EXCEPTION below).
// Catch translates both an exception a THROWS assertion expected and one that escaped; only the
// latter ends as a ThrewException assertion, which is where the reason is taken.
std::string& unsupported_reason() {
    static std::string reason;
    return reason;
}

struct RanListener : Catch::TestEventListenerBase {
    using TestEventListenerBase::TestEventListenerBase;
    void testCaseStarting(const Catch::TestCaseInfo& info) override { cases_run().push_back({info.name, {}}); }
    bool assertionEnded(const Catch::AssertionStats& stats) override {
        const std::string reason = std::exchange(unsupported_reason(), {});
        if (stats.assertionResult.getResultType() == Catch::ResultWas::ThrewException && !reason.empty() && !cases_run().empty()) {
            CaseRecord& c = cases_run().back();
            c.unsupported = true;
            if (c.skip_reason.empty()) c.skip_reason = reason;
        }
        return true;
    }
    void testCaseEnded(const Catch::TestCaseStats& stats) override {
        if (!cases_run().empty()) cases_run().back().failed = stats.totals.assertions.failed;
    }
};

void append_ran_log() {
    const char* path = std::getenv("HM_TEST_RAN_LOG");
    if (!path || !*path) return;
    const char* device = std::getenv("HM_TEST_BACKEND");
    std::string text;
    for (const CaseRecord& c : cases_run())
        text += std::string(device && *device ? device : "-") + "\t" + c.name + "\t" +
                (c.skip_reason.empty() ? "ran" : (c.optional ? "skipped-optional: " : "skipped: ") + c.skip_reason) + "\n";
    // One O_APPEND write per process: concurrent ctest jobs do not interleave their lines.
    const int fd = ::open(path, O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd < 0) {
        std::fprintf(stderr, "cannot append to HM_TEST_RAN_LOG '%s'\n", path);
        return;
    }
    const ssize_t n = ::write(fd, text.data(), text.size());
    ::close(fd);
    if (n != ssize_t(text.size())) std::fprintf(stderr, "short write to HM_TEST_RAN_LOG '%s'\n", path);
}

}  // namespace

CATCH_REGISTER_LISTENER(RanListener)

CATCH_TRANSLATE_EXCEPTION(const hm::rhi::Error& e) {
    if (e.code() == hm::rhi::ErrorCode::Unsupported) unsupported_reason() = "Unsupported: " + e.feature() + " (" + e.what() + ")";
    return std::string("rhi::Error ") + hm::rhi::to_string(e.code()) + ": " + e.what();
}

namespace hm::test {

void skip(const std::string& reason) {
    if (cases_run().empty()) return;
    cases_run().back().skip_reason = reason;
    WARN("SKIPPED on this device: " << reason);
}

void skip_optional(const std::string& reason) {
    skip(reason);
    if (!cases_run().empty()) cases_run().back().optional = true;
}

}  // namespace hm::test

int main(int argc, char* argv[]) {
    Catch::Session session;
    if (const int rc = session.applyCommandLine(argc, argv); rc != 0) return rc;
    const Catch::ConfigData& config = session.configData();
    const bool listing =
        config.listTests || config.listTestNamesOnly || config.listTags || config.listReporters || config.showHelp || config.libIdentify;
    const int rc = session.run();
    if (listing) return rc;
    // An Unsupported error that escaped after another failure is no skip: the case failed.
    for (CaseRecord& c : cases_run())
        if (c.unsupported && c.failed > 1) {
            c.unsupported = false;
            c.skip_reason.clear();
        }
    append_ran_log();
    if (cases_run().empty()) {
        std::fprintf(stderr, "no test case matched the test spec: nothing ran, which is a failure\n");
        return rc != 0 ? rc : 2;
    }
    size_t skipped = 0;
    bool failed = false;  // a failure other than an escaped Unsupported error
    for (const CaseRecord& c : cases_run()) {
        if (c.failed > (c.unsupported ? 1u : 0u)) failed = true;
        if (!c.skip_reason.empty()) {
            ++skipped;
            std::printf("SKIPPED: %s: %s\n", c.name.c_str(), c.skip_reason.c_str());
        }
    }
    if (failed) return rc != 0 ? rc : 1;
    if (skipped > 0 && skipped == cases_run().size()) return kSkippedExit;
    return 0;
}
