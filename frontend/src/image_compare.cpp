#include "hm/frontend/image_compare.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace hm::frontend {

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
    if (max_half_steps) s << " (" << max_half_steps << " half-float step" << (max_half_steps == 1 ? ")" : "s)");
    return s.str();
}

namespace {

bool is_half(rhi::Format f) { return f == rhi::Format::RGBA16F || f == rhi::Format::RG16F || f == rhi::Format::R16F; }

// Half-float bits on a line where neighbours differ by one (sign-magnitude to two's complement;
// +0 and -0 meet at 0).
int32_t half_order(uint16_t h) { return (h & 0x8000u) ? -int32_t(h & 0x7FFFu) : int32_t(h); }
bool half_nan(uint16_t h) { return (h & 0x7C00u) == 0x7C00u && (h & 0x03FFu) != 0; }

uint32_t half_steps(uint16_t a, uint16_t b) {
    if (half_nan(a) || half_nan(b)) return half_nan(a) && half_nan(b) ? 0u : UINT32_MAX;
    return uint32_t(std::abs(half_order(a) - half_order(b)));
}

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
            if (is_half(a.format))
                for (uint32_t c = 0; c < a.channels(); ++c) {
                    uint16_t ha, hb;
                    std::memcpy(&ha, a.bytes.data() + off + 2 * c, 2);
                    std::memcpy(&hb, b.bytes.data() + off + 2 * c, 2);
                    cmp.max_half_steps = std::max(cmp.max_half_steps, half_steps(ha, hb));
                }
            if (tolerance == 0.0f || worst > tolerance) ++cmp.differing_pixels;
        }
    return cmp;
}

bool within_half_steps(const Comparison& cmp, rhi::Format format, const HalfStepRule& rule) {
    const double changed = cmp.pixels ? double(cmp.changed_pixels) / double(cmp.pixels) : 0.0;
    return is_half(format) && cmp.max_half_steps <= rule.steps && changed <= rule.max_fraction;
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

double yiq_delta(const uint8_t a[3], const uint8_t b[3]) {
    // pixelmatch's colorDelta (Kotsarenko and Ramos 2010, "Measuring perceived color difference
    // using YIQ NTSC transmission color space"), without its alpha blend: the images are opaque.
    const double dr = double(a[0]) - b[0], dg = double(a[1]) - b[1], db = double(a[2]) - b[2];
    const double y = dr * 0.29889531 + dg * 0.58662247 + db * 0.11448223;
    const double i = dr * 0.59597799 - dg * 0.27417610 - db * 0.32180189;
    const double q = dr * 0.21147017 - dg * 0.52261711 + db * 0.31114694;
    return 0.5053 * y * y + 0.299 * i * i + 0.1957 * q * q;
}

Fidelity fidelity(const Image& a, const Image& b, const std::vector<bool>& model) {
    require_same_shape(a, b);
    if (a.format != rhi::Format::RGBA8) throw std::invalid_argument("fidelity: the images must be RGBA8");
    const size_t n = size_t(a.width) * a.height;
    if (model.size() != n)
        throw std::invalid_argument("fidelity: the model mask has " + std::to_string(model.size()) + " flags for " + std::to_string(n) +
                                    " pixels");
    Fidelity f;
    f.pixels = n;
    double sum_all = 0.0, sum_model = 0.0, sq_model = 0.0;
    uint64_t past5 = 0, past20 = 0;
    const auto* pa = reinterpret_cast<const uint8_t*>(a.bytes.data());
    const auto* pb = reinterpret_cast<const uint8_t*>(b.bytes.data());
    for (size_t k = 0; k < n; ++k) {
        const uint8_t *ca = pa + 4 * k, *cb = pb + 4 * k;
        const double d = yiq_delta(ca, cb);
        sum_all += d * d;
        if (!model[k]) continue;
        ++f.model_pixels;
        sum_model += d * d;
        int worst = 0;
        for (int c = 0; c < 3; ++c) {
            const int diff = std::abs(int(ca[c]) - int(cb[c]));
            worst = std::max(worst, diff);
            sq_model += double(diff) * diff;
        }
        past5 += worst > 5;
        past20 += worst > 20;
    }
    const auto db = [](double sum, uint64_t count) {
        if (count == 0) return double(NAN);
        const double ratio = std::sqrt(sum / double(count)) / kYiqDeltaMax;
        return ratio == 0.0 ? -double(INFINITY) : 10.0 * std::log10(ratio);
    };
    f.db_all = db(sum_all, n);
    f.db_model = db(sum_model, f.model_pixels);
    if (f.model_pixels) {
        f.rmse_model = std::sqrt(sq_model / (3.0 * double(f.model_pixels)));
        f.past5_model = double(past5) / double(f.model_pixels);
        f.past20_model = double(past20) / double(f.model_pixels);
    }
    return f;
}

}  // namespace hm::frontend
