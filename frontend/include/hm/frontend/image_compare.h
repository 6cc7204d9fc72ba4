// Image statistics of the parity rule, the one implementation the parity tests (tests/support)
// and hm_parity share: an image of any readback format, a pixel-by-pixel comparison (pixels that
// differ at all, pixels past a tolerance, the largest channel difference), the rule that
// decides (Filament's: at most 0.1 % of the pixels off by more than 5/255), and a heat map.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hm/rhi/types.h"

namespace hm::frontend {

struct Image {
    uint32_t width = 0, height = 0;
    rhi::Format format = rhi::Format::RGBA8;
    std::vector<std::byte> bytes;
    // Channel value as float (unorm -> [0,1], half/float as is).
    float channel(uint32_t x, uint32_t y, uint32_t c) const;
    uint32_t channels() const;
};

struct Comparison {
    uint64_t differing_pixels = 0;  // past the tolerance (any difference when it is 0)
    uint64_t changed_pixels = 0;    // with any bit difference
    uint64_t pixels = 0;
    float max_channel_difference = 0.0f;
    // Half-float images (RGBA16F, RG16F, R16F): the largest distance of a channel, in
    // representable half-float values (one step = one ULP of the value's own binade; a NaN
    // against a number counts as UINT32_MAX). 0 for the other formats.
    uint32_t max_half_steps = 0;
    double fraction() const { return pixels ? double(differing_pixels) / double(pixels) : 0.0; }
    std::string summary() const;
};

// Bit-exact unless tolerance > 0 (largest allowed per-channel difference, as float value;
// `relative`: divided by max(1, |a|)). Throws std::invalid_argument when the images' sizes or
// formats differ.
Comparison compare(const Image& a, const Image& b, float tolerance = 0.0f, bool relative = false);

// How closely an independent implementation must match: a pixel counts as off when a channel
// differs by more than `channel` (unorm: absolute; float formats: relative to max(1, |reference|));
// at most `max_fraction` of the pixels may be off.
struct ImageRule {
    float channel = 5.0f / 255.0f;
    double max_fraction = 0.001;
    const char* why = "Filament's image-regression rule";
};

// The parity rule of two compilers of one GPU (issue 34; docs/testing.md, "GL against Vulkan on
// one GPU"): NVIDIA's GL (SPIRV-Cross's GLSL through its GLSL compiler) and Vulkan (its SPIR-V
// compiler) round a few values of the same shader differently, which an RGBA16F target shows
// as one half-float step in a few pixels. The rule admits exactly that: a half-float image whose
// changed pixels differ by at most `steps` representable values in any channel, on at most
// `max_fraction` of the pixels. Not a tolerance in value: two steps fail at any magnitude.
struct HalfStepRule {
    uint32_t steps = 1;
    double max_fraction = 0.001;
    const char* why = "two compilers of one GPU: one half-float step (NVIDIA H200/H100, GL against Vulkan: demo-hdr 1 px, ibl-demo 2 px)";
};
// True when `cmp` (a bit-exact compare() of half-float images) is within the rule; false for
// other formats.
bool within_half_steps(const Comparison& cmp, rhi::Format format, const HalfStepRule& rule = {});

// RGBA8 heat map of where a and b differ: black = identical, blue -> red with the size of the
// largest channel difference (log scale; any bit difference shows, even below one unorm step).
Image heat_map(const Image& a, const Image& b);

// Agreement with another renderer (hm_compare, issue 33), on two RGBA8 images of one size.
// The score is the one of model-viewer's render-fidelity tools: per pixel the YIQ colour delta
// of pixelmatch (yiq_delta, 0 to kYiqDeltaMax, from 0-255 RGB), then
// rmsDistanceRatio = sqrt(sum(delta^2) / n) / kYiqDeltaMax and dB = 10 log10(rmsDistanceRatio)
// (0 dB: as far apart as possible; lower is closer; -infinity: identical).
inline constexpr double kYiqDeltaMax = 35215.0;
double yiq_delta(const uint8_t a[3], const uint8_t b[3]);

struct Fidelity {
    uint64_t pixels = 0, model_pixels = 0;
    double db_all = 0.0, db_model = 0.0;           // -INFINITY when the pixels are identical; NAN with no model pixel
    double rmse_model = 0.0;                       // RMS of the RGB channel differences over model pixels, in 1/255 steps
    double past5_model = 0.0, past20_model = 0.0;  // share of model pixels with a channel off by more than 5 (20) / 255
};
// `model`: one flag a pixel (row-major), true where either renderer drew the model; the "_model"
// figures are over those pixels, db_all over every pixel. Throws std::invalid_argument on
// images that are not RGBA8 of one size, or a mask of another size.
Fidelity fidelity(const Image& a, const Image& b, const std::vector<bool>& model);

}  // namespace hm::frontend
