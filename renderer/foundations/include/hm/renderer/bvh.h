// Bounding volume hierarchy for the path-traced reference (CPU build, GPU traversal in
// shaders/common/pt_scene.glsl). Binned surface-area heuristic over triangle bounds, children
// of a node stored side by side so a node is 32 bytes: (min, first) and (max, count), with
// count > 0 for a leaf holding triangles [first, first + count) of `order`, else an interior
// node whose children are `first` and `first + 1`.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace hm::renderer {

struct BvhNode {
    glm::vec3 min;
    uint32_t first;  // leaf: first primitive in Bvh::order; interior: left child (right = first + 1)
    glm::vec3 max;
    uint32_t count;  // primitives in a leaf, 0 for an interior node
};
static_assert(sizeof(BvhNode) == 32);

struct Bvh {
    std::vector<BvhNode> nodes;   // nodes[0] is the root
    std::vector<uint32_t> order;  // primitive indices in leaf order
    uint32_t depth = 0;           // levels, root = 1
    uint32_t leaves = 0;
    double sah_cost = 0.0;  // expected cost (traversal 1, intersection 1) relative to the root's area
};

// The deepest tree build_bvh makes (the traversal's stack holds one entry per level).
inline constexpr uint32_t kBvhMaxDepth = 48;
inline constexpr uint32_t kBvhMaxLeafSize = 4;

// Builds over primitives given by their bounds. Degenerate input (zero-area boxes, all
// centroids equal, NaN-free but huge coordinates) still gives a valid tree: splits fall back
// to the median, and below kBvhMaxDepth levels every node is a leaf.
Bvh build_bvh(std::span<const glm::vec3> prim_min, std::span<const glm::vec3> prim_max);

// Checks the structure (every primitive in exactly one leaf, every child inside its parent's
// box, depth within kBvhMaxDepth); returns an empty string or what is wrong. Used by tests.
std::string check_bvh(const Bvh& bvh, std::span<const glm::vec3> prim_min, std::span<const glm::vec3> prim_max);

}  // namespace hm::renderer
