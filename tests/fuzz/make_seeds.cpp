// Writes the fuzzers' seed corpora: the glTF seeds (seeds.cpp) into argv[1] and, when given,
// image seeds for hm_image_fuzzer into argv[2]: a PNG, a JPEG, a run-length Radiance HDR (all
// through stb_image_write), an uncompressed float EXR (written here, field by field) and a
// lossless and a lossy WebP (libwebp's encoder; EXT_texture_webp).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <stb/stb_image_write.h>
#include <webp/encode.h>

#include "seeds.h"

namespace {

void save(const std::filesystem::path& p, const std::vector<uint8_t>& bytes) {
    std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

void append(void* ctx, void* data, int size) {
    auto* v = static_cast<std::vector<uint8_t>*>(ctx);
    v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
}

template <class T>
void put(std::vector<uint8_t>& out, T v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    out.insert(out.end(), p, p + sizeof v);
}

void attribute(std::vector<uint8_t>& out, const char* name, const char* type, const std::vector<uint8_t>& data) {
    out.insert(out.end(), name, name + std::strlen(name) + 1);
    out.insert(out.end(), type, type + std::strlen(type) + 1);
    put(out, int32_t(data.size()));
    out.insert(out.end(), data.begin(), data.end());
}

// A w x h RGB float EXR, no compression, scanline order.
std::vector<uint8_t> exr(int w, int h) {
    std::vector<uint8_t> out, d;
    put(out, int32_t(20000630));
    put(out, int32_t(2));
    for (const char* c : {"B", "G", "R"}) {
        d.insert(d.end(), c, c + 2);
        put(d, int32_t(2));  // FLOAT
        put(d, uint32_t(0));
        put(d, int32_t(1));
        put(d, int32_t(1));
    }
    d.push_back(0);
    attribute(out, "channels", "chlist", d);
    attribute(out, "compression", "compression", {0});
    d.clear();
    for (int v : {0, 0, w - 1, h - 1}) put(d, int32_t(v));
    attribute(out, "dataWindow", "box2i", d);
    attribute(out, "displayWindow", "box2i", d);
    attribute(out, "lineOrder", "lineOrder", {0});
    d.clear();
    put(d, 1.0f);
    attribute(out, "pixelAspectRatio", "float", d);
    d.clear();
    put(d, 0.0f);
    put(d, 0.0f);
    attribute(out, "screenWindowCenter", "v2f", d);
    d.clear();
    put(d, 1.0f);
    attribute(out, "screenWindowWidth", "float", d);
    out.push_back(0);
    const size_t row = size_t(w) * 3 * 4 + 8;
    uint64_t offset = out.size() + 8 * size_t(h);
    for (int y = 0; y < h; ++y, offset += row) put(out, offset);
    for (int y = 0; y < h; ++y) {
        put(out, int32_t(y));
        put(out, int32_t(w * 3 * 4));
        for (int c = 0; c < 3; ++c)
            for (int x = 0; x < w; ++x) put(out, float(0.25f * (c + 1) + 0.01f * float(x + y)));
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2 && argc != 3) {
        std::fprintf(stderr, "usage: %s <gltf-seed-dir> [<image-seed-dir>]\n", argv[0]);
        return 2;
    }
    std::filesystem::create_directories(argv[1]);
    const auto seeds = hm::fuzz::make_seeds();
    for (const auto& s : seeds) save(std::filesystem::path(argv[1]) / s.name, s.bytes);
    std::printf("%zu seeds written to %s\n", seeds.size(), argv[1]);
    if (argc == 3) {
        const std::filesystem::path dir = argv[2];
        std::filesystem::create_directories(dir);
        constexpr int kW = 16, kH = 8;
        std::vector<uint8_t> rgba(size_t(kW) * kH * 4);
        std::vector<float> rgbf(size_t(kW) * kH * 3);
        for (size_t i = 0; i < rgba.size(); ++i) rgba[i] = uint8_t(i * 37);
        for (size_t i = 0; i < rgbf.size(); ++i) rgbf[i] = 0.1f + std::fmod(float(i) * 0.37f, 4.0f);
        std::vector<uint8_t> png, jpg, hdr;
        stbi_write_png_to_func(append, &png, kW, kH, 4, rgba.data(), kW * 4);
        stbi_write_jpg_to_func(append, &jpg, kW, kH, 4, rgba.data(), 80);
        stbi_write_hdr_to_func(append, &hdr, kW, kH, 3, rgbf.data());
        save(dir / "seed.png", png);
        save(dir / "seed.jpg", jpg);
        save(dir / "seed.hdr", hdr);
        save(dir / "seed.exr", exr(kW, kH));
        auto save_webp = [&](const std::filesystem::path& p, size_t size, uint8_t* bytes) {
            if (size == 0) {
                std::fprintf(stderr, "libwebp could not encode %s\n", p.string().c_str());
                std::exit(1);
            }
            save(p, std::vector<uint8_t>(bytes, bytes + size));
            WebPFree(bytes);
        };
        // The size first, then the pointer it set (both in one call's arguments would read the
        // pointer before the encoder wrote it).
        uint8_t* webp = nullptr;
        const size_t lossless = WebPEncodeLosslessRGBA(rgba.data(), kW, kH, kW * 4, &webp);
        save_webp(dir / "seed-lossless.webp", lossless, webp);
        const size_t lossy = WebPEncodeRGBA(rgba.data(), kW, kH, kW * 4, 75.0f, &webp);
        save_webp(dir / "seed-lossy.webp", lossy, webp);
        std::printf("6 image seeds written to %s\n", argv[2]);
    }
    return 0;
}
