// A minimal JSON reader/writer used for one workaround: Debian's tinygltf 2.7.0 rejects a
// primitive whose index accessor has no bufferView ("accessor[N] invalid bufferView"), which
// is exactly how KHR_draco_mesh_compression files describe their (compressed) indices. Before
// tinygltf sees such a file, those accessors get the Draco bufferView; load_gltf never reads
// them (indices come from the Draco stream), so the value only satisfies tinygltf's check.
#include "gltf_json_patch.h"

#include <cctype>
#include <charconv>
#include <cstring>
#include <utility>
#include <vector>

namespace hm::scene::gltf_detail {
namespace {

constexpr int kMaxDepth = 256;  // deeper documents are left to tinygltf to reject

struct Json {
    enum class Type { Scalar, String, Array, Object } type = Type::Scalar;
    std::string raw;  // Scalar: literal text; String: text including quotes
    std::vector<Json> items;
    // A nested struct, not std::pair: pair<string, Json> needs Json complete here, which
    // libstdc++ only tolerates under GCC (clang rejects it; the fuzz build uses clang).
    struct Member;
    std::vector<Member> members;  // keys as raw quoted text

    Json* find(const char* key);
};

struct Json::Member {
    std::string first;
    Json second;
};

Json* Json::find(const char* key) {
    const std::string quoted = std::string("\"") + key + "\"";
    for (auto& [k, v] : members) {
        if (k == quoted) return &v;
    }
    return nullptr;
}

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

void write(const Json& j, std::string& out) {
    switch (j.type) {
        case Json::Type::Scalar:
        case Json::Type::String: out += j.raw; break;
        case Json::Type::Array:
            out += '[';
            for (size_t i = 0; i < j.items.size(); ++i) {
                if (i) out += ',';
                write(j.items[i], out);
            }
            out += ']';
            break;
        case Json::Type::Object:
            out += '{';
            for (size_t i = 0; i < j.members.size(); ++i) {
                if (i) out += ',';
                out += j.members[i].first;
                out += ':';
                write(j.members[i].second, out);
            }
            out += '}';
            break;
    }
}

bool to_index(const Json* j, size_t& out) {
    if (!j || j->type != Json::Type::Scalar || j->raw.empty()) return false;
    for (char c : j->raw) {
        if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    }
    // All digits, but possibly beyond 64 bits ("1e30" written out): not an index.
    const auto [end, ec] = std::from_chars(j->raw.data(), j->raw.data() + j->raw.size(), out);
    return ec == std::errc() && end == j->raw.data() + j->raw.size();
}

}  // namespace

std::optional<std::string> patch_draco_index_accessors(std::string_view json) {
    if (json.find("KHR_draco_mesh_compression") == std::string_view::npos) return std::nullopt;
    Json root;
    if (!Parser(json).parse(root) || root.type != Json::Type::Object) return std::nullopt;
    Json* meshes = root.find("meshes");
    Json* accessors = root.find("accessors");
    if (!meshes || !accessors || meshes->type != Json::Type::Array || accessors->type != Json::Type::Array) {
        return std::nullopt;
    }
    bool changed = false;
    for (Json& mesh : meshes->items) {
        Json* prims = mesh.type == Json::Type::Object ? mesh.find("primitives") : nullptr;
        if (!prims || prims->type != Json::Type::Array) continue;
        for (Json& prim : prims->items) {
            if (prim.type != Json::Type::Object) continue;
            Json* ext = prim.find("extensions");
            Json* draco = ext && ext->type == Json::Type::Object ? ext->find("KHR_draco_mesh_compression") : nullptr;
            Json* view = draco && draco->type == Json::Type::Object ? draco->find("bufferView") : nullptr;
            size_t view_index = 0, accessor_index = 0;
            if (!to_index(view, view_index) || !to_index(prim.find("indices"), accessor_index)) continue;
            if (accessor_index >= accessors->items.size()) continue;  // reported later, by name
            Json& acc = accessors->items[accessor_index];
            if (acc.type != Json::Type::Object || acc.find("bufferView")) continue;
            Json v;
            v.raw = std::to_string(view_index);
            acc.members.push_back({"\"bufferView\"", std::move(v)});
            changed = true;
        }
    }
    if (!changed) return std::nullopt;
    std::string out;
    out.reserve(json.size() + 64);
    write(root, out);
    return out;
}

}  // namespace hm::scene::gltf_detail
