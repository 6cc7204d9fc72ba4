#include "hm/renderer/bvh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

namespace hm::renderer {
namespace {

struct Box {
    glm::vec3 lo{std::numeric_limits<float>::max()};
    glm::vec3 hi{-std::numeric_limits<float>::max()};
    void grow(const glm::vec3& p) { lo = glm::min(lo, p), hi = glm::max(hi, p); }
    void grow(const Box& b) { lo = glm::min(lo, b.lo), hi = glm::max(hi, b.hi); }
    bool empty() const { return lo.x > hi.x; }
    double area() const {
        if (empty()) return 0.0;
        const glm::dvec3 e = glm::dvec3(hi) - glm::dvec3(lo);
        return 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x);
    }
};

constexpr int kBins = 16;

}  // namespace

Bvh build_bvh(std::span<const glm::vec3> pmin, std::span<const glm::vec3> pmax) {
    Bvh bvh;
    const uint32_t n = uint32_t(pmin.size());
    bvh.order.resize(n);
    for (uint32_t i = 0; i < n; ++i) bvh.order[i] = i;
    std::vector<glm::vec3> centroid(n);
    for (uint32_t i = 0; i < n; ++i) centroid[i] = (pmin[i] + pmax[i]) * 0.5f;
    bvh.nodes.reserve(std::max(1u, 2 * n));
    bvh.nodes.push_back({});
    struct Task {
        uint32_t node, begin, end, depth;
    };
    std::vector<Task> tasks{{0, 0, n, 1}};
    double root_area = 0.0;
    while (!tasks.empty()) {
        const Task t = tasks.back();
        tasks.pop_back();
        Box bounds, cbounds;
        for (uint32_t i = t.begin; i < t.end; ++i) {
            const uint32_t p = bvh.order[i];
            bounds.grow(pmin[p]), bounds.grow(pmax[p]);
            cbounds.grow(centroid[p]);
        }
        if (bounds.empty()) bounds.lo = bounds.hi = glm::vec3(0.0f);  // no primitives (empty scene)
        if (t.node == 0) root_area = std::max(bounds.area(), 1e-30);
        bvh.depth = std::max(bvh.depth, t.depth);
        const uint32_t count = t.end - t.begin;
        auto make_leaf = [&] {
            bvh.nodes[t.node] = {bounds.lo, t.begin, bounds.hi, count};
            ++bvh.leaves;
            bvh.sah_cost += bounds.area() / root_area * count;
        };
        if (count <= 1 || t.depth >= kBvhMaxDepth) {
            make_leaf();
            continue;
        }
        // Binned SAH on all three axes.
        int best_axis = -1, best_split = 0;
        double best_cost = std::numeric_limits<double>::max();
        for (int axis = 0; axis < 3; ++axis) {
            const float lo = cbounds.lo[axis], hi = cbounds.hi[axis];
            if (!(hi > lo)) continue;
            const float scale = float(kBins) / (hi - lo);
            std::array<Box, kBins> bin_box;
            std::array<uint32_t, kBins> bin_count{};
            for (uint32_t i = t.begin; i < t.end; ++i) {
                const uint32_t p = bvh.order[i];
                const int b = std::min(kBins - 1, int((centroid[p][axis] - lo) * scale));
                bin_box[b].grow(pmin[p]), bin_box[b].grow(pmax[p]);
                ++bin_count[b];
            }
            std::array<double, kBins> right_area{};
            std::array<uint32_t, kBins> right_count{};
            Box acc;
            uint32_t c = 0;
            for (int b = kBins - 1; b > 0; --b) {
                acc.grow(bin_box[b]);
                c += bin_count[b];
                right_area[b] = acc.area(), right_count[b] = c;
            }
            acc = Box{};
            c = 0;
            for (int b = 0; b < kBins - 1; ++b) {
                acc.grow(bin_box[b]);
                c += bin_count[b];
                if (c == 0 || right_count[b + 1] == 0) continue;
                const double cost = acc.area() * c + right_area[b + 1] * right_count[b + 1];
                if (cost < best_cost) best_cost = cost, best_axis = axis, best_split = b + 1;
            }
        }
        const double parent_area = std::max(bounds.area(), 1e-30);
        const double split_cost = 1.0 + best_cost / parent_area;
        uint32_t mid;
        if (best_axis >= 0 && (split_cost < double(count) || count > kBvhMaxLeafSize)) {
            const float lo = cbounds.lo[best_axis];
            const float scale = float(kBins) / (cbounds.hi[best_axis] - lo);
            auto* it = std::partition(bvh.order.data() + t.begin, bvh.order.data() + t.end, [&](uint32_t p) {
                return std::min(kBins - 1, int((centroid[p][best_axis] - lo) * scale)) < best_split;
            });
            mid = uint32_t(it - bvh.order.data());
        } else if (count > kBvhMaxLeafSize) {
            // All centroids in one point (or SAH found nothing): split the list in half.
            mid = t.begin + count / 2;
        } else {
            make_leaf();
            continue;
        }
        if (mid == t.begin || mid == t.end) mid = t.begin + count / 2;
        const uint32_t left = uint32_t(bvh.nodes.size());
        bvh.nodes.push_back({});
        bvh.nodes.push_back({});
        bvh.nodes[t.node] = {bounds.lo, left, bounds.hi, 0};
        bvh.sah_cost += bounds.area() / root_area;
        tasks.push_back({left + 1, mid, t.end, t.depth + 1});
        tasks.push_back({left, t.begin, mid, t.depth + 1});
    }
    if (n == 0) bvh.nodes[0] = {glm::vec3(0.0f), 0, glm::vec3(0.0f), 0}, bvh.leaves = 0, bvh.depth = 1;
    return bvh;
}

std::string check_bvh(const Bvh& bvh, std::span<const glm::vec3> pmin, std::span<const glm::vec3> pmax) {
    const size_t n = pmin.size();
    if (bvh.order.size() != n) return "order has " + std::to_string(bvh.order.size()) + " entries for " + std::to_string(n) + " primitives";
    if (bvh.depth > kBvhMaxDepth) return "depth " + std::to_string(bvh.depth) + " exceeds " + std::to_string(kBvhMaxDepth);
    std::vector<uint32_t> seen(n, 0);
    struct Item {
        uint32_t node, depth;
    };
    std::vector<Item> stack{{0, 1}};
    auto inside = [](glm::vec3 lo, glm::vec3 hi, glm::vec3 a, glm::vec3 b) {
        return glm::all(glm::lessThanEqual(lo, a)) && glm::all(glm::lessThanEqual(b, hi));
    };
    while (!stack.empty()) {
        const Item it = stack.back();
        stack.pop_back();
        if (it.node >= bvh.nodes.size()) return "node index " + std::to_string(it.node) + " out of range";
        if (it.depth > kBvhMaxDepth) return "a path deeper than " + std::to_string(kBvhMaxDepth);
        const BvhNode& nd = bvh.nodes[it.node];
        if (nd.count > 0) {
            if (size_t(nd.first) + nd.count > n) return "leaf " + std::to_string(it.node) + " reads past the primitive list";
            for (uint32_t i = nd.first; i < nd.first + nd.count; ++i) {
                const uint32_t p = bvh.order[i];
                if (p >= n) return "order entry out of range";
                ++seen[p];
                if (!inside(nd.min, nd.max, pmin[p], pmax[p])) return "primitive " + std::to_string(p) + " outside its leaf's box";
            }
            continue;
        }
        if (n == 0) break;
        for (uint32_t c = nd.first; c < nd.first + 2; ++c) {
            if (c >= bvh.nodes.size() || c <= it.node) return "node " + std::to_string(it.node) + " has a bad child index";
            if (!inside(nd.min, nd.max, bvh.nodes[c].min, bvh.nodes[c].max))
                return "child " + std::to_string(c) + " outside its parent's box";
            stack.push_back({c, it.depth + 1});
        }
    }
    for (size_t p = 0; p < n; ++p)
        if (seen[p] != 1) return "primitive " + std::to_string(p) + " is in " + std::to_string(seen[p]) + " leaves";
    return {};
}

}  // namespace hm::renderer
