#include "hm/frontend/cli_parse.h"

#include <sstream>
#include <tuple>

namespace hm::frontend {
namespace {

// --help's layout: the option and its value from column 2, the help text from column 24 (on
// the next line when the option is longer), every further line of help indented the same.
constexpr size_t kHelpColumn = 24;

std::vector<std::string> split_names(const std::string& names) {
    std::vector<std::string> out;
    std::istringstream in(names);
    for (std::string n; in >> n;) out.push_back(n);
    return out;
}

}  // namespace

std::string either(const std::vector<std::string>& words) {
    std::string out;
    for (size_t i = 0; i < words.size(); ++i) {
        if (i > 0) out += i + 1 == words.size() ? " or " : ", ";
        out += words[i];
    }
    return out;
}

CommandLine::CommandLine(std::string program, std::string summary) : program_(std::move(program)), summary_(std::move(summary)) {}

CommandLine& CommandLine::flag(const std::string& names, const std::string& help, bool& target, bool value) {
    return add({split_names(names), "", help, [&target, value](const std::string&, const std::string&) { target = value; }});
}

CommandLine& CommandLine::text(const std::string& names, const std::string& value_name, const std::string& help, std::string& target) {
    return custom(names, value_name, help, [&target](const std::string&, const std::string& v) { target = v; });
}

CommandLine& CommandLine::size(const std::string& names, const std::string& help, uint32_t& width, uint32_t& height) {
    return custom(names, "WxH", help,
                  [&width, &height](const std::string& n, const std::string& v) { std::tie(width, height) = parse_size(v, n); });
}

CommandLine& CommandLine::custom(const std::string& names, const std::string& value_name, const std::string& help, Setter set) {
    return add({split_names(names), value_name, help, std::move(set)});
}

CommandLine& CommandLine::add(Row row) {
    // A second row of one name would never be reached: a programming error, not a usage error.
    for (const auto& n : row.names)
        if (find(n)) throw std::logic_error(program_ + ": option " + n + " is declared twice");
    rows_.push_back(std::move(row));
    return *this;
}

CommandLine& CommandLine::note(std::string text) {
    rows_.push_back({{}, "", std::move(text), {}});
    return *this;
}

const CommandLine::Row* CommandLine::find(const std::string& name) const {
    for (const auto& r : rows_)
        for (const auto& n : r.names)
            if (n == name) return &r;
    return nullptr;
}

void CommandLine::parse(int argc, char* const* argv) const {
    for (int i = 1; i < argc; ++i) {
        const std::string name = argv[i];
        const Row* row = find(name);
        if (!row) throw UsageError("unknown option '" + name + "'");
        if (row->value_name.empty()) {
            row->set(name, "");
            continue;
        }
        if (i + 1 >= argc) throw UsageError(name + " needs a value");
        // An empty value ('--camera ""') is never a choice: it would silently mean the default.
        if (!*argv[i + 1]) throw UsageError(name + " needs a value, and it is empty");
        row->set(name, argv[++i]);
    }
}

std::optional<int> CommandLine::parse_for_main(int argc, char* const* argv, const bool& help) const {
    try {
        parse(argc, argv);
    } catch (const UsageError& e) {
        return usage_error(program_, e);
    }
    if (!help) return std::nullopt;
    std::fputs(this->help().c_str(), stdout);
    return 0;
}

std::string CommandLine::help() const {
    std::string out = "usage: " + program_ + " [options]\n\n" + summary_ + "\n\n";
    for (const auto& r : rows_) {
        if (r.names.empty()) {
            out += r.help;
            continue;
        }
        std::string left = "  " + r.names.front() + (r.value_name.empty() ? "" : " " + r.value_name);
        if (left.size() + 2 <= kHelpColumn)
            left.resize(kHelpColumn, ' ');
        else
            left += "\n" + std::string(kHelpColumn, ' ');
        out += left;
        for (const char c : r.help) {
            out += c;
            if (c == '\n') out += std::string(kHelpColumn, ' ');
        }
        out += '\n';
    }
    return out;
}

int usage_error(const std::string& program, const UsageError& e) {
    std::fprintf(stderr, "%s: %s\n(see %s --help)\n", program.c_str(), e.what(), program.c_str());
    return 2;
}

}  // namespace hm::frontend
