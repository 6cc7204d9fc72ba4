// Shared helpers of the numerics tests (issue 7): run a numerics_*.comp shader over an input
// grid on one device, and small float utilities.
#pragma once

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "harness.h"

namespace hm::numerics {

inline float bits(uint32_t u) {
    float f;
    std::memcpy(&f, &u, 4);
    return f;
}
inline const float kNaN = std::numeric_limits<float>::quiet_NaN();
inline const float kInf = std::numeric_limits<float>::infinity();
inline const float kDenorm = bits(0x00000100u);  // 3.6e-43, a float denormal

// Runs `shader` (tests/shaders/numerics_*.comp: binding 0 inputs, 1 outputs, push constant
// uvec4 count) over `cases` cases and returns `outputs_per_case` vec4 per case, as an RGBA32F
// image of one row (so test::render_parity can compare the buffers bit for bit). With
// `shadow_map` a 4x4, 2-layer D32F map cleared to 0.5 with a GREATER_OR_EQUAL compare sampler
// is bound at binding 2.
test::Image run_numerics(rhi::Device& d, const std::string& shader, const std::vector<float>& inputs, uint32_t cases,
                         uint32_t outputs_per_case, bool shadow_map = false);

}  // namespace hm::numerics
