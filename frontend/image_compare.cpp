#include "image_compare.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace hm::apps {

uint32_t Image::channels() const {
    switch (format) {
        case rhi::Format::R8:
        case rhi::Format::R16F:
        case rhi::Format::R32F:
        case rhi::Format::D32F:
        case rhi::Format::R32UI: return 1;
        case rhi::Format::RG8:
        case rhi::Format::RG16F:
        case rhi::Format::RG32F: return 2;
        default: return 4;
    }
}

float Image::channel(uint32_t x, uint32_t y, uint32_t c) const {
    const size_t texel = size_t(y) * width + x;
    const std::byte* p = bytes.data() + texel * rhi::texel_size(format);
    switch (format) {
        case rhi::Format::RGBA8:
        case rhi::Format::RGBA8_SRGB:
        case rhi::Format::BGRA8:
        case rhi::Format::BGRA8_SRGB:
        case rhi::Format::R8:
        case rhi::Format::RG8: return float(std::to_integer<uint8_t>(p[c])) / 255.0f;
        case rhi::Format::RGBA16F:
        case rhi::Format::RG16F:
        case rhi::Format::R16F: {
            uint16_t h;
            std::memcpy(&h, p + 2 * c, 2);
            return rhi::half_to_float(h);
        }
        case rhi::Format::RGBA32F:
        case rhi::Format::RG32F:
        case rhi::Format::R32F:
        case rhi::Format::D32F: {
            float f;
            std::memcpy(&f, p + 4 * c, 4);
            return f;
        }
        case rhi::Format::R32UI: {
            uint32_t u;
            std::memcpy(&u, p, 4);
            return float(u);
        }
        case rhi::Format::RGB10A2: {
            uint32_t u;
            std::memcpy(&u, p, 4);
            return c < 3 ? float((u >> (10 * c)) & 0x3ff) / 1023.0f : float(u >> 30) / 3.0f;
        }
        default: throw std::runtime_error(std::string("Image::channel: unsupported format ") + rhi::to_string(format));
    }
}

std::string Comparison::summary() const {
    std::ostringstream s;
    s << differing_pixels << " differing pixels of " << pixels << ", largest channel difference " << max_channel_difference;
    return s.str();
}

namespace {

void require_same_shape(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height || a.format != b.format || a.bytes.size() != b.bytes.size())
        throw std::invalid_argument("compare: images differ in size or format (" + std::to_string(a.width) + "x" +
                                    std::to_string(a.height) + " " + rhi::to_string(a.format) + " vs " + std::to_string(b.width) + "x" +
                                    std::to_string(b.height) + " " + rhi::to_string(b.format) + ")");
}

}  // namespace

Comparison compare(const Image& a, const Image& b, float tolerance, bool relative) {
    require_same_shape(a, b);
    Comparison cmp;
    cmp.pixels = uint64_t(a.width) * a.height;
    const uint32_t texel = rhi::texel_size(a.format);
    for (uint32_t y = 0; y < a.height; ++y)
        for (uint32_t x = 0; x < a.width; ++x) {
            const size_t off = (size_t(y) * a.width + x) * texel;
            if (std::memcmp(a.bytes.data() + off, b.bytes.data() + off, texel) == 0) continue;
            ++cmp.changed_pixels;
            float worst = 0.0f;
            for (uint32_t c = 0; c < a.channels(); ++c) {
                const float va = a.channel(x, y, c), vb = b.channel(x, y, c);
                float d = (std::isnan(va) != std::isnan(vb)) ? INFINITY : std::fabs(va - vb);
                if (relative && std::isfinite(va)) d /= std::max(1.0f, std::fabs(va));
                if (!std::isnan(d)) worst = std::max(worst, d);
            }
            cmp.max_channel_difference = std::max(cmp.max_channel_difference, worst);
            if (tolerance == 0.0f || worst > tolerance) ++cmp.differing_pixels;
        }
    return cmp;
}

Image heat_map(const Image& a, const Image& b) {
    require_same_shape(a, b);
    Image diff{a.width, a.height, rhi::Format::RGBA8, {}};
    diff.bytes.resize(size_t(diff.width) * diff.height * 4);
    const uint32_t texel = rhi::texel_size(a.format);
    for (uint32_t y = 0; y < diff.height; ++y)
        for (uint32_t x = 0; x < diff.width; ++x) {
            const size_t off = (size_t(y) * diff.width + x) * texel;
            float worst = 0.0f;
            if (std::memcmp(a.bytes.data() + off, b.bytes.data() + off, texel) != 0) {
                worst = 1e-3f;  // any bit difference shows, even below one unorm step
                for (uint32_t c = 0; c < a.channels(); ++c) worst = std::max(worst, std::fabs(a.channel(x, y, c) - b.channel(x, y, c)));
            }
            const float t = worst == 0.0f ? 0.0f : std::clamp(0.25f + std::log10(worst * 1e3f + 1.0f) / 3.0f, 0.0f, 1.0f);
            std::byte* p = diff.bytes.data() + (size_t(y) * diff.width + x) * 4;
            p[0] = std::byte(uint8_t(255 * t));
            p[1] = std::byte(0);
            p[2] = std::byte(uint8_t(worst == 0.0f ? 0 : 255 * (1 - t)));
            p[3] = std::byte(255);
        }
    return diff;
}

}  // namespace hm::apps
