// A minimal JSON tree that keeps every literal as written (numbers are not converted, strings keep
// their quotes and escapes), so a document can be edited and written back without changing what
// was not touched. Used by the Draco index-accessor patch (gltf_json_patch.cpp) and by the
// fuzzer's structure-aware mutator (tests/fuzz/gltf_mutator.cpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace hm::scene::gltf_detail {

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

// The whole of `text` as one value, nested at most 256 levels; false when it is not that.
bool parse_json(std::string_view text, Json& out);
// Appends `j` without whitespace.
void write_json(const Json& j, std::string& out);

}  // namespace hm::scene::gltf_detail
