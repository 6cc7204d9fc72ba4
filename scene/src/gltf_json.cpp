#include "gltf_json.h"

#include <cctype>
#include <cstring>
#include <utility>

namespace hm::scene::gltf_detail {
namespace {

constexpr int kMaxDepth = 256;  // deeper documents are left to tinygltf to reject

class Parser {
public:
    explicit Parser(std::string_view s) : s_(s) {}

    bool parse(Json& out) {
        if (!value(out, 0)) return false;
        skip();
        return pos_ == s_.size();
    }

private:
    void skip() {
        while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    }

    bool string(std::string& out) {
        const size_t start = pos_++;
        while (pos_ < s_.size() && s_[pos_] != '"') pos_ += s_[pos_] == '\\' ? 2 : 1;
        if (pos_ >= s_.size()) return false;
        ++pos_;
        out.assign(s_.substr(start, pos_ - start));
        return true;
    }

    bool value(Json& out, int depth) {
        if (depth > kMaxDepth) return false;
        skip();
        if (pos_ >= s_.size()) return false;
        const char c = s_[pos_];
        if (c == '"') {
            out.type = Json::Type::String;
            return string(out.raw);
        }
        if (c == '[') {
            out.type = Json::Type::Array;
            ++pos_;
            skip();
            if (pos_ < s_.size() && s_[pos_] == ']') return ++pos_, true;
            while (true) {
                out.items.emplace_back();
                if (!value(out.items.back(), depth + 1)) return false;
                skip();
                if (pos_ >= s_.size()) return false;
                if (s_[pos_] == ']') return ++pos_, true;
                if (s_[pos_++] != ',') return false;
            }
        }
        if (c == '{') {
            out.type = Json::Type::Object;
            ++pos_;
            skip();
            if (pos_ < s_.size() && s_[pos_] == '}') return ++pos_, true;
            while (true) {
                skip();
                std::string key;
                if (pos_ >= s_.size() || s_[pos_] != '"' || !string(key)) return false;
                skip();
                if (pos_ >= s_.size() || s_[pos_++] != ':') return false;
                out.members.push_back({std::move(key), Json{}});
                if (!value(out.members.back().second, depth + 1)) return false;
                skip();
                if (pos_ >= s_.size()) return false;
                if (s_[pos_] == '}') return ++pos_, true;
                if (s_[pos_++] != ',') return false;
            }
        }
        const size_t start = pos_;
        while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || std::strchr("+-.", s_[pos_]))) ++pos_;
        if (pos_ == start) return false;
        out.type = Json::Type::Scalar;
        out.raw.assign(s_.substr(start, pos_ - start));
        return true;
    }

    std::string_view s_;
    size_t pos_ = 0;
};

}  // namespace

void write_json(const Json& j, std::string& out) {
    switch (j.type) {
        case Json::Type::Scalar:
        case Json::Type::String: out += j.raw; break;
        case Json::Type::Array:
            out += '[';
            for (size_t i = 0; i < j.items.size(); ++i) {
                if (i) out += ',';
                write_json(j.items[i], out);
            }
            out += ']';
            break;
        case Json::Type::Object:
            out += '{';
            for (size_t i = 0; i < j.members.size(); ++i) {
                if (i) out += ',';
                out += j.members[i].first;
                out += ':';
                write_json(j.members[i].second, out);
            }
            out += '}';
            break;
    }
}

bool parse_json(std::string_view text, Json& out) { return Parser(text).parse(out); }

Json* Json::find(const char* key) {
    const std::string quoted = std::string("\"") + key + "\"";
    for (auto& [k, v] : members) {
        if (k == quoted) return &v;
    }
    return nullptr;
}

}  // namespace hm::scene::gltf_detail
