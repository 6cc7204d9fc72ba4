// The one strict parser for numbers and sizes on every command line (hm_render, hm_viewer and
// its scripts, hm_bench, hm_sweep): a value must be consumed whole by std::from_chars, so
// " 64", "+64", "64px", "" and "0x40" are errors, as are values outside the option's range and
// non-finite reals. Each error names the option and repeats the value.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

namespace hm::apps {

struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// An integer in lo..hi.
template <class T>
T parse_integer(std::string_view s, std::string_view what, T lo, T hi) {
    T v{};
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v, 10);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() || v < lo || v > hi)
        throw UsageError(std::string(what) + ": expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" +
                         std::string(s) + "'");
    return v;
}

// A finite real in [lo, hi] (or (lo, hi] when `lo_open`).
inline double parse_real(std::string_view s, std::string_view what, double lo, double hi, bool lo_open = false) {
    double v = 0.0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    const bool in_range = lo_open ? v > lo : v >= lo;
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v) || !in_range || v > hi) {
        auto g = [](double d) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%g", d);
            return std::string(buf);
        };
        const std::string range = std::string(lo_open ? "(" : "[") + g(lo) + ", " + g(hi) + "]";
        throw UsageError(std::string(what) + ": expected a finite number in " + range + ", got '" + std::string(s) + "'");
    }
    return v;
}

// "WxH", each side in 1..max_side.
inline std::pair<uint32_t, uint32_t> parse_size(std::string_view s, std::string_view what, uint32_t max_side = 16384) {
    const size_t x = s.find('x');
    if (x == std::string_view::npos) throw UsageError(std::string(what) + ": expected WxH, got '" + std::string(s) + "'");
    return {parse_integer<uint32_t>(s.substr(0, x), std::string(what) + " width", 1, max_side),
            parse_integer<uint32_t>(s.substr(x + 1), std::string(what) + " height", 1, max_side)};
}

}  // namespace hm::apps
