// Image decoding (stb_image for PNG/JPEG/HDR..., OpenEXR for .exr, libwebp for WebP),
// environments, CPU mips.
#include "hm/scene/image.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include <stb_image.h>
#include <webp/decode.h>
#include <OpenEXR/ImfArray.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfRgbaFile.h>

#include "file_io.h"

namespace hm::scene {
namespace {

constexpr uint8_t kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};

[[noreturn]] void fail(const std::string& source, const std::string& what) { throw LoadError(source + ": " + what); }

void check_size(const std::string& source, int64_t w, int64_t h, bool hdr, const ImageLimits& limits) {
    if (w <= 0 || h <= 0) {
        fail(source, "image has an empty size " + std::to_string(w) + "x" + std::to_string(h));
    }
    if (w > limits.max_dimension || h > limits.max_dimension) {
        fail(source, "image is " + std::to_string(w) + "x" + std::to_string(h) + ", too large: the limit is " +
                         std::to_string(limits.max_dimension) + " pixels per side");
    }
    const uint64_t bytes = uint64_t(w) * uint64_t(h) * 4u * (hdr ? sizeof(float) : 1u);
    if (bytes > limits.max_bytes) {
        fail(source, "image is " + std::to_string(w) + "x" + std::to_string(h) + " (" + std::to_string(bytes >> 20) +
                         " MiB decoded), too large: the limit is " + std::to_string(limits.max_bytes >> 20) + " MiB");
    }
}

// OpenEXR reads from memory through this stream; reading past the end throws, which the
// decoder turns into a LoadError naming the file.
class MemoryStream final : public Imf::IStream {
public:
    explicit MemoryStream(std::span<const uint8_t> bytes) : Imf::IStream("memory"), bytes_(bytes) {}
    bool read(char c[], int n) override {
        // seekg() may have moved past the end (a hostile offset table): compare without
        // forming pos_ + n, which could wrap, or a pointer past the data.
        if (n < 0 || pos_ > bytes_.size() || uint64_t(n) > bytes_.size() - pos_) throw std::runtime_error("unexpected end of file");
        std::memcpy(c, bytes_.data() + pos_, size_t(n));
        pos_ += uint64_t(n);
        return pos_ < bytes_.size();
    }
    uint64_t tellg() override { return pos_; }
    void seekg(uint64_t pos) override { pos_ = pos; }

private:
    std::span<const uint8_t> bytes_;
    uint64_t pos_ = 0;
};

// OpenEXR (the reference library) rather than tinyexr: real HDRIs use DWAA/DWAB compression,
// which Debian's tinyexr cannot decode ("Unknown compression type").
// stb_image decodes a truncated Radiance file without complaint (its reader returns zeros past
// the end), so an .hdr is walked first, scanline by scanline, without decoding: the header up
// to its blank line, the resolution line, then per scanline either the run-length form (2, 2,
// width; four channels of runs) or width flat RGBE texels. Fails naming the scanline where the
// data ends or stops making sense.
void check_radiance_complete(std::span<const uint8_t> b, const std::string& source) {
    size_t pos = 0;
    auto line = [&]() {
        const size_t start = pos;
        while (pos < b.size() && b[pos] != '\n') ++pos;
        if (pos >= b.size()) fail(source, "truncated Radiance HDR: the header ends without a resolution line");
        return std::string(reinterpret_cast<const char*>(b.data()) + start, pos++ - start);
    };
    while (!line().empty()) {}
    const std::string res = line();
    char ya = 0, yd = 0, xa = 0, xd = 0;
    int h = 0, w = 0;
    if (std::sscanf(res.c_str(), "%c%c %d %c%c %d", &ya, &yd, &h, &xa, &xd, &w) != 6 || w <= 0 || h <= 0)
        fail(source, "invalid Radiance HDR: resolution line '" + res + "'");
    for (int y = 0; y < h; ++y) {
        auto truncated = [&]() {
            fail(source, "truncated Radiance HDR: the data ends in scanline " + std::to_string(y) + " of " + std::to_string(h) + " (" +
                             std::to_string(b.size()) + " bytes)");
        };
        const bool rle = w >= 8 && w < 32768 && pos + 4 <= b.size() && b[pos] == 2 && b[pos + 1] == 2 && !(b[pos + 2] & 0x80);
        if (!rle) {
            // As stb_image decodes it: the first scanline that is not run-length encoded (or a
            // width outside 8..32767) switches to flat RGBE texels for the whole image, read
            // from here, starting over at texel 0.
            if (b.size() - pos < size_t(w) * size_t(h) * 4) {
                fail(source, "truncated Radiance HDR: flat texels from scanline " + std::to_string(y) + " need " +
                                 std::to_string(size_t(w) * size_t(h) * 4) + " bytes, the file has " + std::to_string(b.size() - pos) +
                                 " left");
            }
            return;
        }
        if ((int(b[pos + 2]) << 8 | b[pos + 3]) != w)
            fail(source, "invalid Radiance HDR: scanline " + std::to_string(y) + " has the wrong width");
        pos += 4;
        for (int c = 0; c < 4; ++c) {
            for (int x = 0; x < w;) {
                if (pos >= b.size()) truncated();
                int n = b[pos++];
                const bool run = n > 128;
                if (run) n -= 128;
                if (n == 0 || x + n > w) fail(source, "invalid Radiance HDR: a run crosses the end of scanline " + std::to_string(y));
                const size_t bytes = run ? 1 : size_t(n);
                if (b.size() - pos < bytes) truncated();
                pos += bytes;
                x += n;
            }
        }
    }
}

Image decode_exr(std::span<const uint8_t> bytes, const std::string& source, const ImageLimits& limits) {
    try {
        MemoryStream stream(bytes);
        Imf::RgbaInputFile file(stream);
        const Imath::Box2i dw = file.dataWindow();
        const int64_t w = int64_t(dw.max.x) - dw.min.x + 1;
        const int64_t h = int64_t(dw.max.y) - dw.min.y + 1;
        // The size check happens on the header, before any pixel memory is allocated.
        check_size(source, w, h, true, limits);
        Imf::Array2D<Imf::Rgba> pixels(h, w);
        file.setFrameBuffer(&pixels[0][0] - dw.min.x - int64_t(dw.min.y) * w, 1, size_t(w));
        file.readPixels(dw.min.y, dw.max.y);
        const Imf::RgbaChannels ch = file.channels();
        Image image;
        image.width = uint32_t(w);
        image.height = uint32_t(h);
        image.channels = (ch & Imf::WRITE_A) ? 4 : ((ch & Imf::WRITE_RGB) == Imf::WRITE_RGB ? 3 : 1);
        image.hdr = true;
        image.source = source;
        image.rgba32f.resize(size_t(w) * size_t(h) * 4);
        for (int64_t y = 0; y < h; ++y)
            for (int64_t x = 0; x < w; ++x) {
                const Imf::Rgba& p = pixels[y][x];
                float* out = &image.rgba32f[(size_t(y) * size_t(w) + size_t(x)) * 4];
                out[0] = p.r;
                out[1] = p.g;
                out[2] = p.b;
                out[3] = (ch & Imf::WRITE_A) ? float(p.a) : 1.0f;
            }
        return image;
    } catch (const LoadError&) {
        throw;
    } catch (const std::exception& e) {
        fail(source, std::string("cannot decode OpenEXR image: ") + e.what());
    }
    return {};
}

float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

float linear_to_srgb(float c) { return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f; }

const std::array<float, 256>& srgb_decode_table() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) t[size_t(i)] = srgb_to_linear(float(i) / 255.0f);
        return t;
    }();
    return table;
}

uint8_t to_unorm8(float v) { return uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

// One level down. Each destination texel owns the source texels [2x, 2x+1]; at an odd edge the
// last destination texel also owns the leftover column/row, so every source texel is counted
// exactly once and no texel is sampled outside the image.
Image downsample(const Image& src, bool srgb) {
    Image dst;
    dst.width = std::max(1u, src.width / 2);
    dst.height = std::max(1u, src.height / 2);
    dst.channels = src.channels;
    dst.hdr = src.hdr;
    dst.color_space = src.color_space;
    dst.source = src.source;
    const size_t texels = size_t(dst.width) * dst.height;
    if (src.hdr) {
        dst.rgba32f.resize(texels * 4);
    } else {
        dst.rgba8.resize(texels * 4);
    }
    const auto& decode = srgb_decode_table();
    for (uint32_t y = 0; y < dst.height; ++y) {
        const uint32_t y0 = std::min(2 * y, src.height - 1);
        const uint32_t y1 = (y == dst.height - 1) ? src.height - 1 : std::min(2 * y + 1, src.height - 1);
        for (uint32_t x = 0; x < dst.width; ++x) {
            const uint32_t x0 = std::min(2 * x, src.width - 1);
            const uint32_t x1 = (x == dst.width - 1) ? src.width - 1 : std::min(2 * x + 1, src.width - 1);
            double sum[4] = {0, 0, 0, 0};
            uint32_t count = 0;
            for (uint32_t sy = y0; sy <= y1; ++sy) {
                for (uint32_t sx = x0; sx <= x1; ++sx) {
                    const size_t i = (size_t(sy) * src.width + sx) * 4;
                    for (int c = 0; c < 4; ++c) {
                        if (src.hdr) {
                            sum[c] += src.rgba32f[i + size_t(c)];
                        } else if (srgb && c < 3) {
                            sum[c] += decode[src.rgba8[i + size_t(c)]];
                        } else {
                            sum[c] += src.rgba8[i + size_t(c)] / 255.0;
                        }
                    }
                    ++count;
                }
            }
            const size_t o = (size_t(y) * dst.width + x) * 4;
            for (int c = 0; c < 4; ++c) {
                const float avg = float(sum[c] / count);
                if (dst.hdr) {
                    dst.rgba32f[o + size_t(c)] = avg;
                } else {
                    dst.rgba8[o + size_t(c)] = to_unorm8(srgb && c < 3 ? linear_to_srgb(avg) : avg);
                }
            }
        }
    }
    return dst;
}

}  // namespace

bool is_webp(std::span<const uint8_t> b) {
    return b.size() >= 12 && std::memcmp(b.data(), "RIFF", 4) == 0 && std::memcmp(b.data() + 8, "WEBP", 4) == 0;
}

const char* webp_status(VP8StatusCode s) {
    switch (s) {
        case VP8_STATUS_OK: return "ok";
        case VP8_STATUS_OUT_OF_MEMORY: return "out of memory";
        case VP8_STATUS_INVALID_PARAM: return "invalid parameter";
        case VP8_STATUS_BITSTREAM_ERROR: return "bitstream error (corrupt data)";
        case VP8_STATUS_UNSUPPORTED_FEATURE: return "unsupported feature";
        case VP8_STATUS_SUSPENDED: return "suspended";
        case VP8_STATUS_USER_ABORT: return "aborted";
        case VP8_STATUS_NOT_ENOUGH_DATA: return "not enough data (truncated)";
    }
    return "unknown error";
}

// EXT_texture_webp. The header is read first (WebPGetFeatures) so the size limits apply
// before anything is allocated, then libwebp decodes into the one buffer the Image keeps.
Image decode_webp(std::span<const uint8_t> bytes, const std::string& source, const ImageLimits& limits) {
    WebPBitstreamFeatures f;
    const VP8StatusCode status = WebPGetFeatures(bytes.data(), bytes.size(), &f);
    if (status != VP8_STATUS_OK) fail(source, std::string("cannot decode WebP image: ") + webp_status(status));
    if (f.has_animation) fail(source, "cannot decode WebP image: it is animated (a texture must be a still image)");
    check_size(source, f.width, f.height, false, limits);
    Image image;
    image.channels = f.has_alpha ? 4 : 3;
    image.source = source;
    image.width = uint32_t(f.width);
    image.height = uint32_t(f.height);
    image.rgba8.resize(size_t(f.width) * size_t(f.height) * 4);
    if (!WebPDecodeRGBAInto(bytes.data(), bytes.size(), image.rgba8.data(), image.rgba8.size(), f.width * 4)) {
        fail(source, "cannot decode WebP image: the data is corrupt or truncated (the header reads " + std::to_string(f.width) + "x" +
                         std::to_string(f.height) + ")");
    }
    return image;
}

Image decode_image(std::span<const uint8_t> bytes, const std::string& source, const ImageLimits& limits) {
    if (bytes.empty()) fail(source, "cannot decode image: no data");
    if (is_webp(bytes)) return decode_webp(bytes, source, limits);
    if (bytes.size() >= 4 && std::memcmp(bytes.data(), kExrMagic, 4) == 0) {
        return decode_exr(bytes, source, limits);
    }
    if (bytes.size() > size_t(std::numeric_limits<int>::max())) {
        fail(source, "cannot decode image: file larger than 2 GiB");
    }
    const int len = int(bytes.size());
    // stb_image refuses very large PNGs itself but then reports only "unknown image type", so
    // PNG dimensions are read from IHDR here to give the real reason.
    constexpr uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() >= 24 && std::memcmp(bytes.data(), kPngSignature, 8) == 0) {
        auto be32 = [&](size_t o) {
            return (uint32_t(bytes[o]) << 24) | (uint32_t(bytes[o + 1]) << 16) | (uint32_t(bytes[o + 2]) << 8) | bytes[o + 3];
        };
        check_size(source, be32(16), be32(20), false, limits);
    }
    int w = 0, h = 0, comp = 0;
    // stbi_info reads only the header, so a file claiming 100000 x 100000 is refused here
    // instead of attempting a 40 GB allocation.
    if (!stbi_info_from_memory(bytes.data(), len, &w, &h, &comp)) {
        fail(source, std::string("cannot decode image: ") + stbi_failure_reason());
    }
    const bool hdr = stbi_is_hdr_from_memory(bytes.data(), len) != 0;
    check_size(source, w, h, hdr, limits);
    if (hdr) check_radiance_complete(bytes, source);

    Image image;
    image.hdr = hdr;
    image.channels = uint32_t(std::clamp(comp, 1, 4));
    image.source = source;
    int dw = 0, dh = 0, dc = 0;
    if (hdr) {
        float* data = stbi_loadf_from_memory(bytes.data(), len, &dw, &dh, &dc, 4);
        if (!data) fail(source, std::string("cannot decode image: ") + stbi_failure_reason());
        std::unique_ptr<float, decltype(&stbi_image_free)> owned(data, &stbi_image_free);
        image.rgba32f.assign(data, data + size_t(dw) * size_t(dh) * 4);
    } else {
        // 16-bit PNGs are reduced to 8 bits: every texture format the renderer uploads is 8-bit.
        stbi_uc* data = stbi_load_from_memory(bytes.data(), len, &dw, &dh, &dc, 4);
        if (!data) fail(source, std::string("cannot decode image: ") + stbi_failure_reason());
        std::unique_ptr<stbi_uc, decltype(&stbi_image_free)> owned(data, &stbi_image_free);
        image.rgba8.assign(data, data + size_t(dw) * size_t(dh) * 4);
    }
    if (dw != w || dh != h) fail(source, "cannot decode image: header and data disagree on the size");
    image.width = uint32_t(dw);
    image.height = uint32_t(dh);
    return image;
}

Image load_image_file(const std::filesystem::path& path, const ImageLimits& limits) {
    const std::vector<uint8_t> bytes = detail::read_file(path);
    return decode_image(bytes, path.string(), limits);
}

Environment load_environment(const std::filesystem::path& path) {
    Environment env;
    env.path = path.string();
    env.equirect = load_image_file(path, ImageLimits{.max_dimension = kMaxImageDimension, .max_bytes = kMaxEnvironmentBytes});
    if (!env.equirect.hdr) {
        throw LoadError(path.string() +
                        ": environment must be an HDR image (.hdr or .exr); an 8-bit image "
                        "would clip the bright parts of the sky");
    }
    // Non-finite radiance is refused, not repaired: one NaN texel spreads through the
    // irradiance and prefilter bakes (36 of 8,192 cut the diffuse image light to a third), and
    // any repair would invent light the file does not have.
    const std::vector<float>& t = env.equirect.rgba32f;
    size_t bad = 0, first = 0;
    for (size_t i = 0; i < t.size(); ++i)
        if ((i % 4) != 3 && !std::isfinite(t[i]) && bad++ == 0) first = i / 4;
    if (bad > 0) {
        throw LoadError(path.string() + ": " + std::to_string(bad) + " colour values of " + std::to_string(t.size() / 4 * 3) +
                        " are NaN or infinite (the first at texel " + std::to_string(first % env.equirect.width) + ", " +
                        std::to_string(first / env.equirect.width) + "); an environment must hold finite radiance");
    }
    return env;
}

uint32_t mip_count(uint32_t width, uint32_t height) {
    uint32_t levels = 1;
    for (uint32_t size = std::max(width, height); size > 1; size /= 2) ++levels;
    return levels;
}

std::vector<Image> generate_mips(const Image& image, bool srgb) {
    std::vector<Image> chain;
    if (image.width == 0 || image.height == 0) return chain;
    chain.reserve(mip_count(image.width, image.height));
    chain.push_back(image);
    // sRGB only changes 8-bit data: float images are linear by definition.
    const bool decode_srgb = srgb && !image.hdr;
    while (chain.back().width > 1 || chain.back().height > 1) {
        Image next = downsample(chain.back(), decode_srgb);
        chain.push_back(std::move(next));
    }
    return chain;
}

}  // namespace hm::scene
