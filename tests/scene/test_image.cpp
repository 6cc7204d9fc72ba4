// Image decoding, environments and CPU mip generation.
#include <catch2/catch.hpp>

#include <cmath>

#include <stb_image_write.h>
#include <tinyexr.h>

#include "gltf_builder.h"
#include "hm/scene/image.h"

using namespace hm::scene;
using namespace hm::scene::test;
using Catch::Matchers::Contains;

namespace {

Image solid_rgba8(uint32_t w, uint32_t h, std::initializer_list<uint8_t> texel) {
    Image img;
    img.width = w;
    img.height = h;
    img.rgba8.resize(size_t(w) * h * 4);
    for (size_t i = 0; i < img.rgba8.size(); ++i) img.rgba8[i] = *(texel.begin() + i % 4);
    return img;
}

std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const LoadError& e) {
        return e.what();
    }
    FAIL("no LoadError thrown");
    return {};
}

}  // namespace

TEST_CASE("PNG file round trip, rows in file order", "[image]") {
    TempDir dir;
    write_bytes(dir / "t.png", tiny_png());
    const Image img = load_image_file(dir / "t.png");
    CHECK(img.width == 2);
    CHECK(img.height == 2);
    CHECK(img.channels == 4);
    CHECK_FALSE(img.hdr);
    REQUIRE(img.rgba8.size() == 16);
    CHECK(img.rgba8[0] == 255);      // top-left red
    CHECK(img.rgba8[8 + 2] == 255);  // bottom-left blue
    CHECK(img.rgba8[12] == 255);     // bottom-right white
}

TEST_CASE("HDR and EXR files load as float", "[image]") {
    TempDir dir;
    const float rgb[2 * 1 * 3] = {0.5f, 2.0f, 8.0f, 100.0f, 0.0f, 0.25f};
    REQUIRE(stbi_write_hdr((dir / "sky.hdr").string().c_str(), 2, 1, 3, rgb));
    const Image hdr = load_image_file(dir / "sky.hdr");
    CHECK(hdr.hdr);
    CHECK(hdr.width == 2);
    REQUIRE(hdr.rgba32f.size() == 8);
    CHECK(hdr.rgba32f[1] == Approx(2.0f).epsilon(0.02));
    CHECK(hdr.rgba32f[4] == Approx(100.0f).epsilon(0.02));
    CHECK(hdr.rgba32f[3] == 1.0f);

    const float rgba[2 * 2 * 4] = {1, 2, 3, 1, 4, 5, 6, 1, 7, 8, 9, 1, 10, 11, 12, 0.5f};
    const char* err = nullptr;
    REQUIRE(SaveEXR(rgba, 2, 2, 4, 0, (dir / "env.exr").string().c_str(), &err) == TINYEXR_SUCCESS);
    const Environment env = load_environment(dir / "env.exr");
    CHECK(env.equirect.hdr);
    CHECK(env.equirect.width == 2);
    CHECK(env.equirect.height == 2);
    CHECK(env.equirect.rgba32f[4] == Approx(4.0f));
    CHECK(env.equirect.rgba32f[15] == Approx(0.5f));
    CHECK_THAT(env.path, Contains("env.exr"));
}

TEST_CASE("image errors name the file and the reason", "[image][errors]") {
    TempDir dir;
    CHECK_THAT(error_of([&] { load_image_file(dir / "absent.png"); }), Contains("absent.png") && Contains("not found"));
    write_text(dir / "junk.jpg", "JFIF? no.");
    CHECK_THAT(error_of([&] { load_image_file(dir / "junk.jpg"); }), Contains("junk.jpg") && Contains("cannot decode image"));
    write_bytes(dir / "big.png", png_header_claiming(100000, 100000));
    CHECK_THAT(error_of([&] { load_image_file(dir / "big.png"); }), Contains("big.png") && Contains("too large"));
    write_bytes(dir / "ldr.png", tiny_png());
    CHECK_THAT(error_of([&] { load_environment(dir / "ldr.png"); }), Contains("ldr.png") && Contains("HDR"));
}

TEST_CASE("mip chain sizes down to 1x1", "[image][mips]") {
    CHECK(mip_count(1, 1) == 1);
    CHECK(mip_count(256, 256) == 9);
    CHECK(mip_count(5, 3) == 3);
    const std::vector<Image> chain = generate_mips(solid_rgba8(5, 3, {10, 20, 30, 40}), false);
    REQUIRE(chain.size() == 3);
    CHECK((chain[0].width == 5 && chain[0].height == 3));
    CHECK((chain[1].width == 2 && chain[1].height == 1));
    CHECK((chain[2].width == 1 && chain[2].height == 1));
    for (const Image& level : chain) {
        REQUIRE(level.rgba8.size() == size_t(level.width) * level.height * 4);
        CHECK(level.rgba8[0] == 10);  // a constant image stays constant at every level
        CHECK(level.rgba8[3] == 40);
    }
    const std::vector<Image> tall = generate_mips(solid_rgba8(1, 8, {1, 2, 3, 4}), false);
    REQUIRE(tall.size() == 4);
    CHECK((tall[3].width == 1 && tall[3].height == 1));
}

TEST_CASE("mip values: linear and sRGB-correct averaging", "[image][mips]") {
    // A 2x2 checker of black and white.
    Image img = solid_rgba8(2, 2, {0, 0, 0, 255});
    for (int i : {0, 3}) {
        for (int c = 0; c < 4; ++c) img.rgba8[size_t(i) * 4 + size_t(c)] = 255;
    }
    const auto linear = generate_mips(img, false);
    REQUIRE(linear.size() == 2);
    CHECK(int(linear[1].rgba8[0]) == 128);  // (0 + 0 + 255 + 255) / 4, rounded
    CHECK(int(linear[1].rgba8[3]) == 255);
    const auto srgb = generate_mips(img, true);
    // Half of full intensity in linear light is sRGB 0.7354 -> 188; alpha stays linear.
    CHECK(int(srgb[1].rgba8[0]) == 188);
    CHECK(int(srgb[1].rgba8[3]) == 255);

    // Odd width: the last texel owns three source columns, so 0, 0 | 30, 60, 90 -> 0 | 60.
    Image row = solid_rgba8(5, 1, {0, 0, 0, 0});
    const uint8_t values[5] = {0, 0, 30, 60, 90};
    for (int x = 0; x < 5; ++x) row.rgba8[size_t(x) * 4] = values[x];
    const auto odd = generate_mips(row, false);
    CHECK(int(odd[1].rgba8[0]) == 0);
    CHECK(int(odd[1].rgba8[4]) == 60);

    Image hdr;
    hdr.width = 2;
    hdr.height = 1;
    hdr.hdr = true;
    hdr.rgba32f = {1, 2, 3, 1, 3, 6, 9, 0};
    const auto fchain = generate_mips(hdr, true);  // srgb is ignored for float data
    REQUIRE(fchain.size() == 2);
    CHECK(fchain[1].rgba32f[0] == Approx(2.0f));
    CHECK(fchain[1].rgba32f[2] == Approx(6.0f));
    CHECK(fchain[1].rgba32f[3] == Approx(0.5f));
}
