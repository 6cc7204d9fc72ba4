// The one command-line parser of every program (hm_render, hm_viewer and its scripts, hm_bench,
// hm_sweep): strict numbers and sizes, and CommandLine, a table of options (name, value kind,
// help text, target) that parses argv and writes --help from the same rows, so help, value
// errors ("--size: expected WxH, got 'x'") and unknown options read the same in every program.
// A number must be consumed whole by std::from_chars, so " 64", "+64", "64px", "" and "0x40"
// are errors, as are values outside the option's range and non-finite reals. Each error names
// the option and repeats the value.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace hm::frontend {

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

// "a, b or c": the choices of an error message.
std::string either(const std::vector<std::string>& words);

// The options of one program, declared once: parse() reads argv with them and help() lists
// them. Each row keeps a reference to its target, so the targets must outlive the table. A
// row's names are space-separated ("--output -o"); --help shows the first. Rows and free text
// (note()) appear in --help in the order they were added.
class CommandLine {
public:
    // What an option does with its value (empty for a flag); `name` is the name as typed.
    using Setter = std::function<void(const std::string& name, const std::string& value)>;

    CommandLine(std::string program, std::string summary);

    // A flag: sets `target` to `value` when given.
    CommandLine& flag(const std::string& names, const std::string& help, bool& target, bool value = true);
    // Any text.
    CommandLine& text(const std::string& names, const std::string& value_name, const std::string& help, std::string& target);
    // An integer in lo..hi.
    template <class T>
    CommandLine& integer(const std::string& names, const std::string& value_name, const std::string& help, T& target, T lo, T hi) {
        return custom(names, value_name, help,
                      [&target, lo, hi](const std::string& n, const std::string& v) { target = parse_integer<T>(v, n, lo, hi); });
    }
    // A finite real in [lo, hi] (or (lo, hi] when `lo_open`).
    template <class T>
    CommandLine& real(const std::string& names, const std::string& value_name, const std::string& help, T& target, double lo, double hi,
                      bool lo_open = false) {
        return custom(names, value_name, help, [&target, lo, hi, lo_open](const std::string& n, const std::string& v) {
            target = T(parse_real(v, n, lo, hi, lo_open));
        });
    }
    // "WxH", each side in 1..16384.
    CommandLine& size(const std::string& names, const std::string& help, uint32_t& width, uint32_t& height);
    // One word of `choices`; anything else is "NAME: expected a, b or c, got 'x'".
    template <class T>
    CommandLine& choice(const std::string& names, const std::string& value_name, const std::string& help, T& target,
                        std::vector<std::pair<std::string, T>> choices) {
        return custom(names, value_name, help, [&target, choices = std::move(choices)](const std::string& n, const std::string& v) {
            target = pick(choices, n, v);
        });
    }
    // A value the program checks itself (throwing UsageError).
    CommandLine& custom(const std::string& names, const std::string& value_name, const std::string& help, Setter set);
    // Free text in --help at this point (a heading, a paragraph); printed as it is.
    CommandLine& note(std::string text);

    // Reads argv[1..argc): every word must be an option of the table, and an option with a
    // value takes the next word. Throws UsageError ("unknown option '--x'", "--size needs a
    // value", or the value's own error).
    void parse(int argc, char* const* argv) const;
    // parse() for main(): returns the exit status where the program stops here, 2 after a
    // usage error (printed by usage_error) and 0 after printing help() when `help` became set.
    std::optional<int> parse_for_main(int argc, char* const* argv, const bool& help) const;
    // "usage: PROGRAM [options]", the summary, then the rows and notes.
    std::string help() const;
    const std::string& program() const { return program_; }

    // `value` looked up in `choices`, else the uniform choice error naming `name`.
    template <class T>
    static T pick(const std::vector<std::pair<std::string, T>>& choices, const std::string& name, const std::string& value) {
        std::vector<std::string> words;
        for (const auto& [word, v] : choices) {
            if (word == value) return v;
            words.push_back(word);
        }
        throw UsageError(name + ": expected " + either(words) + ", got '" + value + "'");
    }

private:
    struct Row {
        std::vector<std::string> names;  // empty for a note
        std::string value_name, help;    // a note's text is its help
        Setter set;
    };
    CommandLine& add(Row row);
    const Row* find(const std::string& name) const;

    std::string program_, summary_;
    std::vector<Row> rows_;
};

// Prints a usage error the way every program does ("PROGRAM: message", then where the help
// is) and returns the exit status of bad arguments, 2.
int usage_error(const std::string& program, const UsageError& e);

}  // namespace hm::frontend
