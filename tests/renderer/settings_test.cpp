// Quality presets (issue 6): each preset sets every knob the passes have, whatever the settings
// held before, and no knob gets cheaper from low to reference.
#include <catch2/catch.hpp>

#include <vector>

#include "hm/renderer/settings.h"

using namespace hm::renderer;

namespace {

// Every knob a preset owns, as numbers in "more is more accurate" order.
std::vector<double> knobs(const RenderSettings& s) {
    return {double(s.shadow.resolution),
            double(s.shadow.cascades),
            double(s.shadow.pcf_radius),
            double(s.ao.directions),
            double(s.ao.steps),
            double(s.contact.steps),
            double(s.ibl.prefilter_samples),
            double(s.ibl.prefilter_size),
            double(s.ibl.lut_size),
            double(s.ibl.lut_samples),
            double(s.probes.enabled ? s.probes.resolution : 0u)};
}

RenderSettings scrambled() {
    RenderSettings s;
    s.shadow.resolution = 3;
    s.shadow.cascades = 9;
    s.shadow.pcf_radius = 7;
    s.ao.directions = 99;
    s.ao.steps = 99;
    s.contact.steps = 1;
    s.ibl = {.prefilter_samples = 5, .prefilter_size = 7, .lut_size = 3, .lut_samples = 2};
    s.probes = {.enabled = true, .resolution = 5, .samples = 3};
    return s;
}

}  // namespace

TEST_CASE("every quality preset sets every knob and none gets cheaper from low to reference", "[settings]") {
    const Quality order[] = {Quality::Low, Quality::Medium, Quality::High, Quality::Reference};
    std::vector<double> previous;
    for (Quality q : order) {
        INFO("preset " << to_string(q));
        RenderSettings a, b = scrambled();
        apply_quality(a, q);
        apply_quality(b, q);
        const auto ka = knobs(a), kb = knobs(b);
        CHECK(ka == kb);  // nothing left over from before: the preset owns every knob
        if (!previous.empty())
            for (size_t i = 0; i < ka.size(); ++i) {
                INFO("knob " << i);
                CHECK(ka[i] >= previous[i]);
            }
        previous = ka;
        Quality parsed{};
        REQUIRE(parse_quality(to_string(q), parsed));
        CHECK(parsed == q);
    }
    // The highest preset is strictly above the lowest on every knob.
    RenderSettings lo, hi;
    apply_quality(lo, Quality::Low);
    apply_quality(hi, Quality::Reference);
    const auto kl = knobs(lo), kh = knobs(hi);
    for (size_t i = 0; i < kl.size(); ++i) CHECK(kh[i] > kl[i]);
    Quality none{};
    CHECK_FALSE(parse_quality("ultra", none));
}
