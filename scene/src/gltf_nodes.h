// The file's nodes and scenes as the loader reads them (gltf.cpp, gltf_animation.cpp), and a
// reader of the document's top-level "nodes" and "scenes" arrays that replaces tinygltf's for
// them. tinygltf's Node has 456 bytes, a std::vector per number array and an extension map per
// node, its node list grows by copying, and its JSON tree holds each node again: the 10^6-node
// file of issue 31 spent most of its 12-19 s load there. read_nodes keeps one small record per
// node and shares the names, numbers and children of all of them; tinygltf then parses the rest
// of the document, with empty "nodes" and "scenes" arrays.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <tiny_gltf.h>

namespace hm::scene::gltf_detail {

// Walks JSON text from `i`, skipping strings (and their escapes), and calls f(c, i) for every
// other byte until f returns false or the text ends; returns where it stopped. The loader's quick
// scans (nesting depth before parsing, an array's element count) share it.
template <class F>
size_t scan_json_outside_strings(std::string_view text, size_t i, F&& f) {
    for (bool in_string = false; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (!f(c, i)) {
            break;
        }
    }
    return i;
}

// A node's number arrays, in the order GltfNodes::numbers holds them.
enum class NodeArray : uint8_t { Matrix, Translation, Rotation, Scale, Weights };
constexpr size_t kNodeArrays = 5;

// One node as tinygltf's ParseNode reads it: an index it ignores (a float, a string) is -1, a
// matrix hides translation, rotation and scale, and an extension whose value is not an object
// is dropped. Plain data: its name, arrays and extensions live in GltfNodes.
struct GltfNode {
    int camera = -1, skin = -1, mesh = -1;
    int extensions = -1;  // into GltfNodes::extensions; -1: none
    uint32_t name_size = 0, children_count = 0;
    uint32_t counts[kNodeArrays] = {};  // of each NodeArray
    size_t name_at = 0;                 // into GltfNodes::names
    size_t children_at = 0;             // into GltfNodes::children
    size_t numbers_at = 0;              // into GltfNodes::numbers: the arrays, one after another
};

// A scene as tinygltf's ParseScene reads it (the loader uses no scene extension).
struct GltfScene {
    std::string name;
    std::vector<int> nodes;
};

// The file's nodes and scenes.
struct GltfNodes {
    std::vector<GltfNode> nodes;
    std::string names;                               // every node's name, node by node
    std::vector<int> children;                       // every node's children, node by node
    std::vector<double> numbers;                     // every node's number arrays, node by node
    std::vector<tinygltf::ExtensionMap> extensions;  // of the nodes that have any
    std::vector<GltfScene> scenes;

    size_t size() const { return nodes.size(); }
    const GltfNode& operator[](size_t i) const { return nodes[i]; }
    std::string_view name_of(const GltfNode& n) const { return std::string_view(names).substr(n.name_at, n.name_size); }
    std::span<const int> children_of(const GltfNode& n) const { return {children.data() + n.children_at, n.children_count}; }
    std::span<const double> array(const GltfNode& n, NodeArray a) const;
    const tinygltf::ExtensionMap& extensions_of(const GltfNode& n) const;
};

bool operator==(const GltfNodes& a, const GltfNodes& b);  // the same nodes and scenes (tests, the fuzzer)

// The nodes and scenes of `json` (a whole glTF document), and where the values of its top-level
// "nodes" and "scenes" members lie: [begin, end) spans an array's brackets, in document order.
struct ReadNodes {
    GltfNodes nodes;
    struct Range {
        size_t begin = 0, end = 0;
    };
    std::vector<Range> arrays;
};
// std::nullopt unless the whole document is strict JSON that tinygltf's JSON parser accepts
// the same way (whitespace, escapes, UTF-8, finite numbers), and its nodes and scenes use only
// what this reader takes: keys and kept strings without escapes, indices as integers of at
// most 9 digits, number arrays, no repeated member. Then the caller lets tinygltf read the
// whole document as before, so a file this reader declines loads (or fails) exactly as it did.
std::optional<ReadNodes> read_nodes(std::string_view json);

// tinygltf's nodes and scenes in the same form (for a document read_nodes declined); empties
// the model's.
GltfNodes nodes_from_tinygltf(tinygltf::Model& model);

}  // namespace hm::scene::gltf_detail
