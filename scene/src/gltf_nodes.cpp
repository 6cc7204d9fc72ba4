#include "gltf_nodes.h"

#include "file_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <utility>

namespace hm::scene::gltf_detail {
namespace {

// Thrown inside the reader for anything it does not take; read_nodes answers std::nullopt.
struct Declined {};

constexpr int kMaxDepth = 256;  // load_bytes refuses deeper documents before this runs

// A strict JSON reader over the document (RFC 8259 as nlohmann::json, tinygltf's parser,
// accepts it; nothing it rejects passes here). It declines, rather than decodes, strings with
// escapes where their value is kept or compared.
class Reader {
public:
    explicit Reader(std::string_view s) : p_(s.data()), begin_(s.data()), end_(s.data() + s.size()) {}

    size_t offset() const { return size_t(p_ - begin_); }
    bool at_end() const { return p_ == end_; }

    void ws() {
        while (p_ != end_ && (*p_ == ' ' || *p_ == '\n' || *p_ == '\r' || *p_ == '\t')) ++p_;
    }
    char peek() {
        ws();
        if (p_ == end_) throw Declined{};
        return *p_;
    }
    void expect(char c) {
        if (peek() != c) throw Declined{};
        ++p_;
    }
    // After an element: true for ',' (another follows), false for `close`.
    bool next(char close) {
        const char c = peek();
        ++p_;
        if (c == ',') return true;
        if (c != close) throw Declined{};
        return false;
    }
    // '{' or '[' consumed; true when `close` follows at once (an empty object or array).
    bool empty(char close) {
        if (peek() != close) return false;
        ++p_;
        return true;
    }

    // A string's bytes between its quotes; `escaped` tells whether it has escapes (left as
    // written). UTF-8 is checked as the JSON parser checks it (Unicode's well-formed table).
    std::string_view string(bool& escaped) {
        expect('"');
        const char* start = p_;
        escaped = false;
        while (true) {
            if (p_ == end_) throw Declined{};
            const auto c = static_cast<unsigned char>(*p_);
            if (c == '"') break;
            if (c < 0x20) throw Declined{};
            if (c == '\\') {
                escaped = true;
                escape();
            } else if (c < 0x80) {
                ++p_;
            } else {
                utf8(c);
            }
        }
        const std::string_view out(start, size_t(p_ - start));
        ++p_;
        return out;
    }
    // A string whose value is used: escapes are declined.
    std::string_view plain_string() {
        bool escaped = false;
        const std::string_view s = string(escaped);
        if (escaped) throw Declined{};
        return s;
    }

    // A number's literal; `integer` when it has no fraction and no exponent.
    std::string_view number(bool& integer) {
        ws();
        const char* start = p_;
        if (p_ != end_ && *p_ == '-') ++p_;
        if (p_ == end_) throw Declined{};
        if (*p_ == '0') {
            ++p_;
        } else if (*p_ >= '1' && *p_ <= '9') {
            digits();
        } else {
            throw Declined{};
        }
        integer = true;
        if (p_ != end_ && *p_ == '.') {
            ++p_;
            if (!digits()) throw Declined{};
            integer = false;
        }
        if (p_ != end_ && (*p_ == 'e' || *p_ == 'E')) {
            ++p_;
            if (p_ != end_ && (*p_ == '+' || *p_ == '-')) ++p_;
            if (!digits()) throw Declined{};
            integer = false;
        }
        return {start, size_t(p_ - start)};
    }
    int integer() {
        bool is_integer = false;
        const std::string_view lit = number(is_integer);
        return to_int(lit, is_integer);
    }
    double real() {
        bool is_integer = false;
        const std::string_view lit = number(is_integer);
        return to_double(lit, is_integer);
    }
    // An integer literal of at most 9 digits as the parser's int (larger ones are declined:
    // tinygltf truncates them; a fraction or exponent makes it no integer to tinygltf).
    static int to_int(std::string_view lit, bool is_integer) {
        if (!is_integer || lit.size() > (lit[0] == '-' ? 10u : 9u)) throw Declined{};
        int v = 0;
        std::from_chars(lit.data(), lit.data() + lit.size(), v);
        return v;
    }
    // A number as the parser's double: an integer literal goes through int64 as nlohmann's
    // does (so -0 reads +0); a value beyond double's range is declined (the parser rejects
    // it), and so is one that underflows (left to the parser).
    static double to_double(std::string_view lit, bool is_integer) {
        if (is_integer && lit.size() <= 18) {
            int64_t v = 0;
            std::from_chars(lit.data(), lit.data() + lit.size(), v);
            return double(v);
        }
        double d = 0.0;
        const auto r = std::from_chars(lit.data(), lit.data() + lit.size(), d);
        if (r.ec != std::errc() || r.ptr != lit.data() + lit.size() || !std::isfinite(d)) throw Declined{};
        return d;
    }

    // Any value, checked and skipped.
    void skip(int depth) {
        if (depth > kMaxDepth) throw Declined{};
        const char c = peek();
        if (c == '{') {
            ++p_;
            if (empty('}')) return;
            do {
                bool escaped = false;
                string(escaped);
                expect(':');
                skip(depth + 1);
            } while (next('}'));
        } else if (c == '[') {
            ++p_;
            if (empty(']')) return;
            do skip(depth + 1);
            while (next(']'));
        } else if (c == '"') {
            bool escaped = false;
            string(escaped);
        } else if (c == 't' || c == 'f' || c == 'n') {
            literal();
        } else {
            bool is_integer = false;
            const std::string_view lit = number(is_integer);
            // Only a long or exponent literal can leave double's range.
            if (!is_integer || lit.size() > 18) (void)to_double(lit, is_integer);
        }
    }

    // true, false or null: 1, 0 or -1.
    int literal() {
        ws();
        const auto is = [&](std::string_view text) {
            if (size_t(end_ - p_) < text.size() || std::memcmp(p_, text.data(), text.size()) != 0) return false;
            p_ += text.size();
            return true;
        };
        if (is("true")) return 1;
        if (is("false")) return 0;
        if (is("null")) return -1;
        throw Declined{};
    }

private:
    bool digits() {
        const char* start = p_;
        while (p_ != end_ && *p_ >= '0' && *p_ <= '9') ++p_;
        return p_ != start;
    }

    int hex4() {
        if (end_ - p_ < 4) throw Declined{};
        int v = 0;
        for (int i = 0; i < 4; ++i, ++p_) {
            const char c = *p_;
            const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
            if (d < 0) throw Declined{};
            v = v * 16 + d;
        }
        return v;
    }
    // After a backslash: one escape (a surrogate pair as one).
    void escape() {
        ++p_;
        if (p_ == end_) throw Declined{};
        const char c = *p_++;
        if (std::strchr("\"\\/bfnrt", c) != nullptr && c != '\0') return;
        if (c != 'u') throw Declined{};
        const int u = hex4();
        if (u >= 0xDC00 && u <= 0xDFFF) throw Declined{};  // a low surrogate alone
        if (u >= 0xD800 && u <= 0xDBFF) {
            if (end_ - p_ < 2 || p_[0] != '\\' || p_[1] != 'u') throw Declined{};
            p_ += 2;
            const int low = hex4();
            if (low < 0xDC00 || low > 0xDFFF) throw Declined{};
        }
    }
    // One multi-byte UTF-8 sequence starting with `lead`.
    void utf8(unsigned char lead) {
        int more = 0;
        unsigned char lo = 0x80, hi = 0xBF;  // the second byte's range
        if (lead >= 0xC2 && lead <= 0xDF) {
            more = 1;
        } else if (lead >= 0xE0 && lead <= 0xEF) {
            more = 2;
            if (lead == 0xE0) lo = 0xA0;
            if (lead == 0xED) hi = 0x9F;
        } else if (lead >= 0xF0 && lead <= 0xF4) {
            more = 3;
            if (lead == 0xF0) lo = 0x90;
            if (lead == 0xF4) hi = 0x8F;
        } else {
            throw Declined{};
        }
        ++p_;
        for (int i = 0; i < more; ++i, ++p_) {
            if (p_ == end_) throw Declined{};
            const auto c = static_cast<unsigned char>(*p_);
            if (c < (i == 0 ? lo : 0x80) || c > (i == 0 ? hi : 0xBF)) throw Declined{};
        }
    }

    const char* p_;
    const char* begin_;
    const char* end_;
};

// A JSON value as tinygltf's ParseJsonAsValue makes it: integers are ints, other numbers
// doubles, and null members, null elements, empty objects and empty arrays are dropped.
tinygltf::Value value(Reader& r, int depth) {
    if (depth > kMaxDepth) throw Declined{};
    const char c = r.peek();
    if (c == '{') {
        r.expect('{');
        tinygltf::Value::Object object;
        if (!r.empty('}')) {
            do {
                std::string key(r.plain_string());
                r.expect(':');
                tinygltf::Value v = value(r, depth + 1);
                // A repeated key: the parser keeps the last value. Declined, unless the
                // earlier one was dropped (null or empty), where keeping the last is the same.
                if (object.count(key)) throw Declined{};
                if (v.Type() != tinygltf::NULL_TYPE) object.emplace(std::move(key), std::move(v));
            } while (r.next('}'));
        }
        return object.empty() ? tinygltf::Value() : tinygltf::Value(std::move(object));
    }
    if (c == '[') {
        r.expect('[');
        tinygltf::Value::Array array;
        if (!r.empty(']')) {
            do {
                tinygltf::Value v = value(r, depth + 1);
                if (v.Type() != tinygltf::NULL_TYPE) array.push_back(std::move(v));
            } while (r.next(']'));
        }
        return array.empty() ? tinygltf::Value() : tinygltf::Value(std::move(array));
    }
    if (c == '"') return tinygltf::Value(std::string(r.plain_string()));
    if (c == 't' || c == 'f' || c == 'n') {
        const int l = r.literal();
        return l < 0 ? tinygltf::Value() : tinygltf::Value(l == 1);
    }
    bool is_integer = false;
    const std::string_view lit = r.number(is_integer);
    return is_integer ? tinygltf::Value(Reader::to_int(lit, true)) : tinygltf::Value(Reader::to_double(lit, false));
}

// A node's "extensions" object as tinygltf's ParseExtensionsProperty reads it: members whose
// value is not an object are dropped, an empty object stays an empty object.
tinygltf::ExtensionMap extension_map(Reader& r) {
    tinygltf::ExtensionMap out;
    std::vector<std::string> skipped;  // names of the dropped members, for the repeat check
    r.expect('{');
    if (r.empty('}')) return out;
    do {
        std::string key(r.plain_string());
        if (key.empty() || out.count(key)) throw Declined{};
        for (const std::string& s : skipped)
            if (s == key) throw Declined{};
        r.expect(':');
        if (r.peek() != '{') {
            r.skip(1);
            skipped.push_back(std::move(key));
            continue;
        }
        tinygltf::Value v = value(r, 1);
        out.emplace(std::move(key), v.Type() == tinygltf::NULL_TYPE ? tinygltf::Value(tinygltf::Value::Object{}) : std::move(v));
    } while (r.next('}'));
    return out;
}

// The members of a node object that tinygltf's ParseNode reads.
enum class Member : uint8_t { Name, Skin, Camera, Mesh, Children, Matrix, Translation, Rotation, Scale, Weights, Extensions, Other };

Member member(std::string_view key) {
    static constexpr std::pair<std::string_view, Member> kKeys[] = {
        {"name", Member::Name},         {"skin", Member::Skin},       {"camera", Member::Camera},           {"mesh", Member::Mesh},
        {"children", Member::Children}, {"matrix", Member::Matrix},   {"translation", Member::Translation}, {"rotation", Member::Rotation},
        {"scale", Member::Scale},       {"weights", Member::Weights}, {"extensions", Member::Extensions}};
    for (const auto& [k, m] : kKeys)
        if (k == key) return m;
    return Member::Other;
}

class NodeReader {
public:
    explicit NodeReader(GltfNodes& out) : out_(out) {}

    void node(Reader& r) {
        GltfNode n;
        std::string_view name;
        bool seen[size_t(Member::Other)] = {};
        for (auto& a : arrays_) a.clear();
        children_.clear();
        r.expect('{');
        if (!r.empty('}')) {
            do {
                bool escaped = false;
                const std::string_view key = r.string(escaped);
                if (escaped) throw Declined{};  // might spell a member's name
                r.expect(':');
                const Member m = member(key);
                if (m == Member::Other) {
                    r.skip(1);  // extras and anything else: tinygltf keeps nothing the loader reads
                    continue;
                }
                if (seen[size_t(m)]) throw Declined{};
                seen[size_t(m)] = true;
                switch (m) {
                    case Member::Name: name = r.plain_string(); break;
                    case Member::Skin: n.skin = r.integer(); break;
                    case Member::Camera: n.camera = r.integer(); break;
                    case Member::Mesh: n.mesh = r.integer(); break;
                    case Member::Children:
                        r.expect('[');
                        if (!r.empty(']')) {
                            do children_.push_back(r.integer());
                            while (r.next(']'));
                        }
                        break;
                    case Member::Extensions:
                        if (r.peek() != '{') {
                            r.skip(1);  // not an object: tinygltf reads no extensions
                            break;
                        }
                        if (tinygltf::ExtensionMap map = extension_map(r); !map.empty()) {
                            n.extensions = int(out_.extensions.size());
                            out_.extensions.push_back(std::move(map));
                        }
                        break;
                    default: {
                        std::vector<double>& a = arrays_[size_t(m) - size_t(Member::Matrix)];
                        r.expect('[');
                        if (!r.empty(']')) {
                            do a.push_back(r.real());
                            while (r.next(']'));
                        }
                    }
                }
            } while (r.next('}'));
        }
        // tinygltf reads translation, rotation and scale only when there is no matrix array.
        if (seen[size_t(Member::Matrix)]) {
            for (NodeArray a : {NodeArray::Translation, NodeArray::Rotation, NodeArray::Scale}) arrays_[size_t(a)].clear();
        }
        if (children_.size() > UINT32_MAX || name.size() > UINT32_MAX) throw Declined{};
        n.children_at = out_.children.size();
        n.children_count = uint32_t(children_.size());
        detail::grow_huge(out_.children, children_.size());
        out_.children.insert(out_.children.end(), children_.begin(), children_.end());
        n.numbers_at = out_.numbers.size();
        for (size_t a = 0; a < kNodeArrays; ++a) {
            if (arrays_[a].size() > UINT32_MAX) throw Declined{};
            n.counts[a] = uint32_t(arrays_[a].size());
            detail::grow_huge(out_.numbers, arrays_[a].size());
            out_.numbers.insert(out_.numbers.end(), arrays_[a].begin(), arrays_[a].end());
        }
        n.name_at = out_.names.size();
        n.name_size = uint32_t(name.size());
        out_.names += name;
        detail::grow_huge(out_.nodes, 1);
        out_.nodes.push_back(n);
    }

private:
    GltfNodes& out_;
    std::vector<double> arrays_[kNodeArrays];  // reused from node to node
    std::vector<int> children_;
};

// How many elements the array starting at text[0] ('[') has, by a quick scan that only tracks
// strings and nesting: a reserve hint (the reader checks the array itself), so the node list
// is not grown by copying.
size_t count_elements(std::string_view text) {
    size_t i = 1;  // past '['
    while (i < text.size() && std::strchr(" \t\n\r", text[i]) && text[i] != '\0') ++i;
    if (i >= text.size() || text[i] == ']') return 0;
    size_t commas = 0;
    int depth = 1;
    scan_json_outside_strings(text, i, [&](char c, size_t) {
        if (c == '[' || c == '{')
            ++depth;
        else if (c == ']' || c == '}')
            --depth;
        else if (c == ',' && depth == 1)
            ++commas;
        return depth > 0;
    });
    return commas + 1;
}

// One element of "scenes" (tinygltf's ParseScene reads its name and nodes).
GltfScene scene(Reader& r) {
    GltfScene out;
    bool seen_name = false, seen_nodes = false;
    r.expect('{');
    if (r.empty('}')) return out;
    do {
        bool escaped = false;
        const std::string_view key = r.string(escaped);
        if (escaped) throw Declined{};
        r.expect(':');
        bool& seen = key == "name" ? seen_name : seen_nodes;
        if (key != "name" && key != "nodes") {
            r.skip(1);
            continue;
        }
        if (seen) throw Declined{};
        seen = true;
        if (key == "name") {
            out.name = r.plain_string();
            continue;
        }
        r.expect('[');
        if (!r.empty(']')) {
            do out.nodes.push_back(r.integer());
            while (r.next(']'));
        }
    } while (r.next('}'));
    return out;
}

}  // namespace

std::span<const double> GltfNodes::array(const GltfNode& n, NodeArray a) const {
    size_t at = n.numbers_at;
    for (size_t k = 0; k < size_t(a); ++k) at += n.counts[k];
    return {numbers.data() + at, n.counts[size_t(a)]};
}

const tinygltf::ExtensionMap& GltfNodes::extensions_of(const GltfNode& n) const {
    static const tinygltf::ExtensionMap kNone;
    return n.extensions < 0 ? kNone : extensions[size_t(n.extensions)];
}

bool operator==(const GltfNodes& a, const GltfNodes& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i) {
        const GltfNode &x = a[i], &y = b[i];
        if (a.name_of(x) != b.name_of(y) || x.camera != y.camera || x.skin != y.skin || x.mesh != y.mesh) return false;
        const auto cx = a.children_of(x), cy = b.children_of(y);
        if (!std::equal(cx.begin(), cx.end(), cy.begin(), cy.end())) return false;
        for (size_t k = 0; k < kNodeArrays; ++k) {
            const auto nx = a.array(x, NodeArray(k)), ny = b.array(y, NodeArray(k));
            // Bit for bit: -0 and +0 differ, as a NaN (none can be read) would equal itself.
            if (nx.size() != ny.size() || (!nx.empty() && std::memcmp(nx.data(), ny.data(), nx.size_bytes()) != 0)) return false;
        }
        if (!(a.extensions_of(x) == b.extensions_of(y))) return false;
    }
    if (a.scenes.size() != b.scenes.size()) return false;
    for (size_t i = 0; i < a.scenes.size(); ++i)
        if (a.scenes[i].name != b.scenes[i].name || a.scenes[i].nodes != b.scenes[i].nodes) return false;
    return true;
}

std::optional<ReadNodes> read_nodes(std::string_view json) {
    ReadNodes out;
    try {
        Reader r(json);
        NodeReader nodes(out.nodes);
        bool seen_nodes = false, seen_scenes = false;
        r.expect('{');
        if (!r.empty('}')) {
            do {
                bool escaped = false;
                const std::string_view key = r.string(escaped);
                if (escaped) throw Declined{};  // might spell "nodes" or "scenes"
                r.expect(':');
                if (key != "nodes" && key != "scenes") {
                    r.skip(1);
                    continue;
                }
                bool& seen = key == "nodes" ? seen_nodes : seen_scenes;
                if (seen) throw Declined{};
                seen = true;
                r.ws();
                const size_t begin = r.offset();
                if (key == "nodes") {
                    const size_t count = count_elements(json.substr(begin));
                    detail::reserve_huge(out.nodes.nodes, count);
                    detail::reserve_huge(out.nodes.numbers, 3 * count);  // a translation each, say; grown past that
                }
                r.expect('[');
                if (!r.empty(']')) {
                    do {
                        if (key == "nodes")
                            nodes.node(r);
                        else
                            out.nodes.scenes.push_back(scene(r));
                    } while (r.next(']'));
                }
                out.arrays.push_back({begin, r.offset()});
            } while (r.next('}'));
        }
        r.ws();
        if (!r.at_end()) throw Declined{};
    } catch (const Declined&) {
        return std::nullopt;
    }
    return out;
}

GltfNodes nodes_from_tinygltf(tinygltf::Model& model) {
    GltfNodes out;
    out.nodes.reserve(model.nodes.size());
    for (tinygltf::Node& src : model.nodes) {
        GltfNode n;
        n.camera = src.camera;
        n.skin = src.skin;
        n.mesh = src.mesh;
        n.name_at = out.names.size();
        n.name_size = uint32_t(src.name.size());
        out.names += src.name;
        n.children_at = out.children.size();
        n.children_count = uint32_t(src.children.size());
        out.children.insert(out.children.end(), src.children.begin(), src.children.end());
        n.numbers_at = out.numbers.size();
        const std::vector<double>* arrays[kNodeArrays] = {&src.matrix, &src.translation, &src.rotation, &src.scale, &src.weights};
        for (size_t a = 0; a < kNodeArrays; ++a) {
            n.counts[a] = uint32_t(arrays[a]->size());
            out.numbers.insert(out.numbers.end(), arrays[a]->begin(), arrays[a]->end());
        }
        if (!src.extensions.empty()) {
            n.extensions = int(out.extensions.size());
            out.extensions.push_back(std::move(src.extensions));
        }
        out.nodes.push_back(n);
    }
    std::vector<tinygltf::Node>().swap(model.nodes);
    for (tinygltf::Scene& src : model.scenes) out.scenes.push_back({std::move(src.name), std::move(src.nodes)});
    std::vector<tinygltf::Scene>().swap(model.scenes);
    return out;
}

}  // namespace hm::scene::gltf_detail
