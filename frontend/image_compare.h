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

namespace hm::apps {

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

// RGBA8 heat map of where a and b differ: black = identical, blue -> red with the size of the
// largest channel difference (log scale; any bit difference shows, even below one unorm step).
Image heat_map(const Image& a, const Image& b);

}  // namespace hm::apps
