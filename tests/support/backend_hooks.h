// What each backend's own test code gives the shared reliability tests: the calls that go around
// the RHI into one backend (its API's validation, its debug callback). A backend registers them in
// rhi_<name>/tests/test_hooks.cpp, which its rhi_<name>/tests.cmake adds to hm_reliability_tests,
// so that tests/reliability/validation_test.cpp names no backend.
#pragma once

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "hm/rhi/device.h"

namespace hm::test {

struct BackendHooks {
    // Provokes one error below the RHI (the API's or driver's own validation, which the RHI never
    // triggers) and checks, with Catch, that it reached take_messages(). Required.
    void (*provoke_error_below_rhi)(rhi::Device& d) = nullptr;
    // Sends one warning of `type` through the backend's own debug path, as its driver would.
    // Null where the backend has none; `no_fabricate_reason` then says why (the case skips).
    void (*fabricate_message)(rhi::Device& d, rhi::MessageType type, const char* text) = nullptr;
    const char* no_fabricate_reason = nullptr;
};

inline std::array<const BackendHooks*, 256>& backend_hooks_table() {
    static std::array<const BackendHooks*, 256> table{};
    return table;
}
// For a namespace-scope `const bool registered = test::register_backend_hooks(...)`.
inline bool register_backend_hooks(rhi::Backend backend, const BackendHooks& hooks) {
    backend_hooks_table()[size_t(backend)] = &hooks;
    return true;
}
// Null where the backend registered none.
inline const BackendHooks* backend_hooks(rhi::Backend backend) { return backend_hooks_table()[size_t(backend)]; }

inline bool any_message_contains(const std::vector<rhi::Message>& msgs, const std::string& text) {
    return std::any_of(msgs.begin(), msgs.end(), [&](const rhi::Message& m) { return m.text.find(text) != std::string::npos; });
}
inline std::string joined_messages(const std::vector<rhi::Message>& msgs) {
    std::string s;
    for (const auto& m : msgs) s += m.text.substr(0, 300) + "\n";
    return s;
}

}  // namespace hm::test
