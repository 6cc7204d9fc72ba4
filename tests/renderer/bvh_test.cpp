// The path tracer's BVH (renderer/foundations/src/bvh.cpp), checked on the CPU: every primitive in exactly
// one leaf, every box inside its parent's, depth within what the GPU stack holds, and better
// than no hierarchy by the surface-area heuristic, for real scenes and hostile inputs.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "hm/renderer/bvh.h"
#include "hm/scene/builtin_scenes.h"

using namespace hm;

namespace {

struct Boxes {
    std::vector<glm::vec3> lo, hi;
};

Boxes triangle_boxes(const scene::Scene& s) {
    Boxes b;
    for (const auto& inst : s.instances)
        for (const auto& p : s.meshes.at(inst.mesh).primitives)
            for (size_t t = 0; t + 2 < p.indices.size(); t += 3) {
                glm::vec3 v[3];
                for (int k = 0; k < 3; ++k) v[k] = glm::vec3(inst.world * glm::vec4(p.vertices[p.indices[t + k]].position, 1.0f));
                b.lo.push_back(glm::min(v[0], glm::min(v[1], v[2])));
                b.hi.push_back(glm::max(v[0], glm::max(v[1], v[2])));
            }
    return b;
}

}  // namespace

TEST_CASE("bvh: the demo and a stress scene build valid trees that beat no hierarchy", "[bvh]") {
    for (const auto& s : {scene::make_demo_scene(), scene::make_stress_scene(64, 500)}) {
        const Boxes b = triangle_boxes(s);
        const renderer::Bvh bvh = renderer::build_bvh(b.lo, b.hi);
        INFO(s.name << ": " << b.lo.size() << " triangles, " << bvh.nodes.size() << " nodes, depth " << bvh.depth << ", SAH cost "
                    << bvh.sah_cost);
        CHECK(renderer::check_bvh(bvh, b.lo, b.hi).empty());
        CHECK(bvh.depth <= renderer::kBvhMaxDepth);
        // One leaf with every triangle costs their count; a useful tree costs a small fraction.
        CHECK(bvh.sah_cost < 0.01 * double(b.lo.size()));
    }
}

TEST_CASE("bvh: hostile inputs still give a valid tree (empty, one, identical, zero-area, far apart)", "[bvh]") {
    auto check = [](const Boxes& b, const char* what) {
        const renderer::Bvh bvh = renderer::build_bvh(b.lo, b.hi);
        INFO(what << ": " << b.lo.size() << " primitives, depth " << bvh.depth);
        CHECK(renderer::check_bvh(bvh, b.lo, b.hi).empty());
        CHECK(bvh.depth <= renderer::kBvhMaxDepth);
        CHECK(!bvh.nodes.empty());
    };
    check({}, "empty");
    check({{glm::vec3(1.0f)}, {glm::vec3(2.0f)}}, "one");
    Boxes same, flat, far, chain;
    for (int i = 0; i < 5000; ++i) {
        same.lo.push_back(glm::vec3(0.5f)), same.hi.push_back(glm::vec3(0.5f));  // zero-size, one centroid
        flat.lo.push_back(glm::vec3(float(i), 0.0f, 0.0f)), flat.hi.push_back(glm::vec3(float(i) + 1.0f, 0.0f, 0.0f));
        const float x = i % 2 ? 1e30f : -1e30f;
        far.lo.push_back(glm::vec3(x, float(i), 0.0f)), far.hi.push_back(glm::vec3(x, float(i), 0.0f));
        // Geometric series: a degenerate SAH split every level (a path as deep as the count).
        const float e = std::ldexp(1.0f, -(i % 120));
        chain.lo.push_back(glm::vec3(e)), chain.hi.push_back(glm::vec3(e * 1.5f));
    }
    check(same, "identical points");
    check(flat, "zero-area boxes on a line");
    check(far, "coordinates of +-1e30");
    check(chain, "geometric series of sizes");
}
