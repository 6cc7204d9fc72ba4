// Image files to hm::scene::Image, environments, and CPU mip generation. CPU mips (rather than
// GPU blits) so every backend samples bit-identical data.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "hm/scene/scene.h"

namespace hm::scene {

// Sizes beyond these are treated as corrupt or hostile files rather than allocated.
inline constexpr uint32_t kMaxImageDimension = 16384;
inline constexpr uint64_t kMaxImageBytes = 256ull << 20;         // decoded, glTF textures
inline constexpr uint64_t kMaxEnvironmentBytes = 1024ull << 20;  // decoded; 8k x 4k RGBA32F fits

struct ImageLimits {
    uint32_t max_dimension = kMaxImageDimension;
    uint64_t max_bytes = kMaxImageBytes;
};

// Decodes PNG / JPEG / BMP / TGA / WebP (8-bit), Radiance HDR (float) or OpenEXR (float) from memory.
// The header is inspected before decoding so an absurd size is refused without allocating.
// `source` names the image in messages ("scene.glb: embedded image 2: ..."). Throws LoadError.
Image decode_image(std::span<const uint8_t> bytes, const std::string& source, const ImageLimits& limits = {});

// Reads and decodes an image file (format from content, not extension). Throws LoadError.
Image load_image_file(const std::filesystem::path& path, const ImageLimits& limits = {});

// Loads an equirectangular HDR (.hdr or .exr) environment. LDR files are refused: an 8-bit
// environment would clip the sun and silently change the lighting. Throws LoadError.
Environment load_environment(const std::filesystem::path& path);

// The full mip chain of `image` (level 0 = a copy) down to 1x1. Each texel of level n+1 is the
// box average of the 2x2 (or 2x1 / 1x2 at an odd edge, the last row/column being folded into
// the previous texel's footprint) texels of level n. For srgb images the colour channels are
// averaged in linear space and re-encoded; alpha is always linear.
std::vector<Image> generate_mips(const Image& image, bool srgb);

uint32_t mip_count(uint32_t width, uint32_t height);

}  // namespace hm::scene
