// libFuzzer target for the strict command-line number parser (hm/frontend/cli_parse.h) that hm_render,
// the viewer's scripts, hm_bench and hm_sweep share. Properties: a value is accepted only when
// it is consumed whole and lies in range (checked against an independent reading with strtoull /
// strtod on the same text), and anything else throws UsageError naming the option.
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hm/frontend/cli_parse.h"

namespace {

[[noreturn]] void bug(const char* what, const std::string& s) {
    std::fprintf(stderr, "%s: '%s'\n", what, s.c_str());
    std::abort();
}

bool plain_digits(const std::string& s) {
    if (s.empty()) return false;
    for (char c : s)
        if (c < '0' || c > '9') return false;
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string s(reinterpret_cast<const char*>(data), size);
    using hm::frontend::UsageError;
    try {
        const uint32_t v = hm::frontend::parse_integer<uint32_t>(s, "--n", 1, 16384);
        if (!plain_digits(s) || std::strtoull(s.c_str(), nullptr, 10) != v || v < 1 || v > 16384) bug("integer accepted wrongly", s);
    } catch (const UsageError& e) {
        if (plain_digits(s) && s.size() < 7) {
            const unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
            if (v >= 1 && v <= 16384) bug("integer in range refused", s);
        }
        if (std::string(e.what()).rfind("--n", 0) != 0) bug("error does not name the option", s);
    }
    try {
        const double v = hm::frontend::parse_real(s, "--x", 0.0, 1e9, true);
        if (!std::isfinite(v) || v <= 0.0 || v > 1e9) bug("real out of range accepted", s);
        char* end = nullptr;
        errno = 0;
        const double ref = std::strtod(s.c_str(), &end);
        if (end != s.c_str() + s.size() || ref != v) bug("real does not match strtod's reading of the whole text", s);
    } catch (const UsageError&) {}
    try {
        const auto [w, h] = hm::frontend::parse_size(s, "--size");
        if (w < 1 || h < 1 || w > 16384 || h > 16384) bug("size out of range accepted", s);
        if (s != std::to_string(w) + "x" + std::to_string(h) && s.find_first_not_of("0123456789x") != std::string::npos)
            bug("size with other characters accepted", s);
    } catch (const UsageError&) {}
    return 0;
}
