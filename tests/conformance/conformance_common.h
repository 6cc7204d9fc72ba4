// What the conformance cases share: the push-constant block of color.vert / color.frag, the
// vertex of the colour pipeline, and MISUSE (a call the validation layer must refuse with a
// message containing `text`).
#pragma once

#include <catch2/catch.hpp>

#define MISUSE(expr, text) REQUIRE_THROWS_WITH((expr), Catch::Matchers::Contains(text))

namespace hm::test {

struct Push {
    float offset_depth[4] = {0, 0, 0.5f, 0};
    float tint[4] = {1, 1, 1, 1};
};

struct ColorVertex {
    float x, y;
    float r, g, b;
};

}  // namespace hm::test
