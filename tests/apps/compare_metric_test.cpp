// hm_compare's fidelity metric (hm/frontend/image_compare.h, issue 33) against values computed by hand
// from model-viewer's description: pixelmatch's YIQ delta, rmsDistanceRatio =
// sqrt(sum(delta^2) / n) / 35215, dB = 10 log10 of it. The expected numbers below were worked out
// from those formulas by hand with a calculator (a few lines of Python), not by the code under test.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "hm/frontend/image_compare.h"

using namespace hm;

namespace {

frontend::Image rgba8(uint32_t w, uint32_t h, std::initializer_list<uint8_t> rgb) {
    frontend::Image img{w, h, rhi::Format::RGBA8, {}};
    auto it = rgb.begin();
    for (uint32_t k = 0; k < w * h; ++k) {
        for (int c = 0; c < 3; ++c) img.bytes.push_back(std::byte(*it++));
        img.bytes.push_back(std::byte(255));
    }
    return img;
}

}  // namespace

TEST_CASE("hm_compare metric: the YIQ delta of black against white, red and a small step") {
    const uint8_t black[3] = {0, 0, 0}, white[3] = {255, 255, 255}, red[3] = {255, 0, 0}, blue[3] = {0, 0, 255};
    // White: Y = 255 (the Y weights sum to 1), I = Q = 0: 0.5053 x 255^2 = 32857.13.
    CHECK(frontend::yiq_delta(black, white) == Approx(32857.13).epsilon(1e-6));
    // Red: Y = 76.2183, I = 151.9744, Q = 53.9249: 0.5053 Y^2 + 0.299 I^2 + 0.1957 Q^2 = 10410.25.
    CHECK(frontend::yiq_delta(black, red) == Approx(10410.25).epsilon(1e-5));
    // Red against blue: dY = 47.0, dI = 234.0, dQ = -16.3: 17620.63.
    CHECK(frontend::yiq_delta(blue, red) == Approx(17620.63).epsilon(1e-5));
    CHECK(frontend::yiq_delta(red, red) == 0.0);
}

TEST_CASE("hm_compare metric: dB over all and over model pixels, RMSE and the shares past 5 and 20 steps") {
    // Pixel 0 the same, pixel 1 black against white; only pixel 1 is the model.
    const frontend::Image a = rgba8(2, 1, {0, 0, 0, 0, 0, 0}), b = rgba8(2, 1, {0, 0, 0, 255, 255, 255});
    const frontend::Fidelity f = frontend::fidelity(a, b, {false, true});
    // All: sqrt(32857.13^2 / 2) / 35215 = 0.65976 -> -1.806 dB; model: 32857.13 / 35215 -> -0.301 dB.
    CHECK(f.db_all == Approx(-1.8061).margin(1e-3));
    CHECK(f.db_model == Approx(-0.3010).margin(1e-3));
    CHECK(f.pixels == 2);
    CHECK(f.model_pixels == 1);
    CHECK(f.rmse_model == Approx(255.0));
    CHECK(f.past5_model == 1.0);
    CHECK(f.past20_model == 1.0);

    // Red against black and a step of 6 in red, both model pixels: deltas 10410.25 and 5.7635;
    // sqrt((10410.25^2 + 5.7635^2) / 2) / 35215 -> -6.798 dB; RMSE sqrt((255^2 + 6^2) / 6) = 104.13;
    // one pixel past 20 steps, both past 5.
    const frontend::Image c = rgba8(2, 1, {255, 0, 0, 16, 10, 10}), d = rgba8(2, 1, {0, 0, 0, 10, 10, 10});
    const frontend::Fidelity g = frontend::fidelity(c, d, {true, true});
    CHECK(g.db_model == Approx(-6.798).margin(1e-3));
    CHECK(g.db_all == Approx(g.db_model));
    CHECK(g.rmse_model == Approx(104.132).margin(1e-3));
    CHECK(g.past5_model == 1.0);
    CHECK(g.past20_model == 0.5);
}

TEST_CASE("hm_compare metric: identical images score minus infinity, no model pixel is not a number, bad shapes are refused") {
    const frontend::Image a = rgba8(2, 1, {1, 2, 3, 4, 5, 6});
    const frontend::Fidelity same = frontend::fidelity(a, a, {true, true});
    CHECK(std::isinf(same.db_model));
    CHECK(same.db_model < 0.0);
    CHECK(same.rmse_model == 0.0);
    CHECK(std::isnan(frontend::fidelity(a, a, {false, false}).db_model));
    CHECK_THROWS_AS(frontend::fidelity(a, a, {true}), std::invalid_argument);
    CHECK_THROWS_AS(frontend::fidelity(a, rgba8(1, 1, {0, 0, 0}), {true, true}), std::invalid_argument);
}

namespace {

// A 4 x 4 RGBA16F image of one half-float bit pattern in every channel; `odd` at texel 5's red.
frontend::Image half_image(uint16_t bits, uint16_t odd) {
    frontend::Image img{4, 4, rhi::Format::RGBA16F, {}};
    img.bytes.resize(4 * 4 * 8);
    for (size_t i = 0; i < 4 * 4 * 4; ++i) std::memcpy(img.bytes.data() + 2 * i, &bits, 2);
    std::memcpy(img.bytes.data() + 5 * 8, &odd, 2);
    return img;
}

}  // namespace

TEST_CASE("the two-compilers rule admits one half-float step at any magnitude, never two") {
    // Bit patterns written out by hand from the IEEE 754 binary16 layout (1 sign, 5 exponent,
    // 10 fraction bits): 0x3400 = 0.25, 0x3401 = 0.25 + 2^-12 (demo-hdr's 0.000244 on NVIDIA),
    // 0x3C00 = 1, 0x3C01 = 1 + 2^-10 (ibl-demo's 0.000977), 0x3BFF = 1 - 2^-11 (one step below 1,
    // the binade under it), 0x3C02 = 1 + 2^-9, 0x7E00 = a NaN, 0x8000 = -0.
    struct Case {
        uint16_t ref, got;
        uint32_t steps;
        bool admitted;
    };
    const Case cases[] = {{0x3400, 0x3401, 1, true},          {0x3C00, 0x3C01, 1, true},  {0x3C00, 0x3BFF, 1, true},
                          {0x3C00, 0x3C02, 2, false},         {0x3400, 0x3402, 2, false}, {0x0000, 0x8000, 0, true},
                          {0x3C00, 0x7E00, UINT32_MAX, false}};
    frontend::HalfStepRule one_in_16;  // the images change 1 pixel of 16
    one_in_16.max_fraction = 1.0 / 16.0;
    for (const Case& c : cases) {
        INFO(std::hex << c.ref << " against " << c.got);
        const frontend::Comparison cmp = frontend::compare(half_image(0x3C00, c.ref), half_image(0x3C00, c.got));
        CHECK(cmp.changed_pixels == 1);
        CHECK(cmp.max_half_steps == c.steps);
        CHECK(frontend::within_half_steps(cmp, rhi::Format::RGBA16F, one_in_16) == c.admitted);
    }
    // A value tolerance would pass 2 steps at 0.25 (0.000488) while failing 1 step at 1 (0.000977):
    // the rule counts steps, so it is the other way round.
    CHECK(frontend::compare(half_image(0x3400, 0x3400), half_image(0x3400, 0x3402)).max_channel_difference <
          frontend::compare(half_image(0x3C00, 0x3C00), half_image(0x3C00, 0x3C01)).max_channel_difference);
    // The default rule's share, 0.1 % of the pixels: 1 of 16 is refused even at one step.
    CHECK_FALSE(
        frontend::within_half_steps(frontend::compare(half_image(0x3C00, 0x3C00), half_image(0x3C00, 0x3C01)), rhi::Format::RGBA16F));
    // Not a half-float image: never admitted.
    CHECK_FALSE(frontend::within_half_steps(frontend::Comparison{.changed_pixels = 1, .pixels = 16}, rhi::Format::RGBA8, one_in_16));
}
