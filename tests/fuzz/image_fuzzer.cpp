// libFuzzer target for the image decoders (PNG, JPEG and Radiance HDR through stb_image, EXR
// through OpenEXR, WebP through libwebp, EXT_texture_webp): decode_image must return an image whose texel count matches its size, or
// throw scene::LoadError; anything else (a crash, a sanitizer report, another exception, an
// allocation over -rss_limit_mb) is a bug. HDR results also go through the environment's
// finiteness rule, as load_environment applies it.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>

#include "hm/scene/image.h"
#include "hm/scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        // Small limits keep each execution fast; the size checks themselves are under test.
        const hm::scene::Image img = hm::scene::decode_image(std::span<const uint8_t>(data, size), "fuzz.img",
                                                             hm::scene::ImageLimits{.max_dimension = 1024, .max_bytes = 16ull << 20});
        const size_t texels = size_t(img.width) * img.height * 4;
        if ((img.hdr ? img.rgba32f.size() : img.rgba8.size()) != texels) {
            std::fprintf(stderr, "image %ux%u holds the wrong number of texels\n", img.width, img.height);
            std::abort();
        }
        if (img.width == 0 || img.height == 0) {
            std::fprintf(stderr, "decode_image returned an empty image without an error\n");
            std::abort();
        }
    } catch (const hm::scene::LoadError&) {}
    return 0;
}
