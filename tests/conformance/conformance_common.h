// What the conformance cases share: the push-constant block of color.vert / color.frag, the
// vertex of the colour pipeline, MISUSE (a call the validation layer must refuse: an rhi::Error
// of code Misuse whose message contains `text`, the words a user reads) and UNSUPPORTED (a call
// the device cannot do: code Unsupported, naming `feature`).
#pragma once

#include <catch2/catch.hpp>

#include "rhi_error.h"

#define MISUSE(expr, text) REQUIRE_THROWS_MATCHES((expr), hm::rhi::Error, hm::test::IsRhiError(hm::rhi::ErrorCode::Misuse, text))
#define UNSUPPORTED(expr, feature) \
    REQUIRE_THROWS_MATCHES((expr), hm::rhi::Error, hm::test::IsRhiError(hm::rhi::ErrorCode::Unsupported, {}, feature))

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
