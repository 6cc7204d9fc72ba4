// Replays every input the fuzzer ever crashed on (tests/fuzz/regressions/) and the seed
// corpus. A regression input must now load or throw LoadError; a seed must load.
#include <catch2/catch.hpp>

#include <filesystem>
#include <cstdio>
#include <iterator>

#include "hm/scene/gltf.h"
#include "hm/scene/image.h"
#include "files.h"
#include "seeds.h"

namespace fs = std::filesystem;

// The inputs tests/fuzz/regressions/ is known to hold (issue 36: an empty or emptied folder must
// fail, not pass). A new regression input is added to the folder and to this list.
constexpr const char* kKnownRegressions[] = {
    "glb-draco-attribute-index-beyond-int.glb", "glb-tinygltf-throws-out-of-range.glb", "gltf-buffer-uri-names-a-directory.gltf",
    "exr-seek-past-the-end.exr",  // hm_image_fuzzer: an offset past the data wrapped pos + n (UBSan)
};

TEST_CASE("every fuzzer regression input loads or throws LoadError", "[fuzz]") {
    const fs::path dir = fs::path(HM_SOURCE_DIR) / "tests/fuzz/regressions";
    for (const char* known : kKnownRegressions) {
        INFO("known regression input " << (dir / known).string());
        CHECK(fs::is_regular_file(dir / known));
    }
    const hm::test::TempDir empty("fuzz-regressions");
    size_t files = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
        if (!entry.is_regular_file() || entry.path().filename() == "README.md") continue;
        ++files;
        const std::vector<uint8_t> bytes = hm::test::read_bytes(entry.path());
        if (entry.path().extension() == ".exr") {  // an image decoder's input (hm_image_fuzzer)
            INFO(entry.path().filename().string());
            try {
                const hm::scene::Image img =
                    hm::scene::decode_image(bytes, "fuzz.exr", hm::scene::ImageLimits{.max_dimension = 1024, .max_bytes = 16ull << 20});
                CHECK(img.width * img.height > 0);
            } catch (const hm::scene::LoadError& e) {
                CHECK_THAT(std::string(e.what()), Catch::Matchers::Contains("fuzz.exr"));
            }
            continue;
        }
        const bool glb = bytes.size() >= 4 && bytes[0] == 'g' && bytes[1] == 'l' && bytes[2] == 'T' && bytes[3] == 'F';
        INFO(entry.path().filename().string());
        try {
            (void)hm::scene::load_gltf_from_memory(bytes, empty / (glb ? "fuzz.glb" : "fuzz.gltf"));
            SUCCEED();
        } catch (const hm::scene::LoadError& e) {
            // Must name the stand-in file.
            CHECK_THAT(std::string(e.what()), Catch::Matchers::Contains("fuzz.gl"));
        }
    }
    std::printf("fuzz regressions: %zu inputs replayed\n", files);
    CHECK(files >= std::size(kKnownRegressions));
}

TEST_CASE("every fuzz seed is a valid asset", "[fuzz]") {
    const hm::test::TempDir dir("fuzz-seeds-check");
    const auto seeds = hm::fuzz::make_seeds();
    CHECK(seeds.size() >= 10);
    for (const auto& s : seeds) {
        INFO(s.name);
        const hm::scene::Scene scene = hm::scene::load_gltf_from_memory(s.bytes, dir / s.name);
        CHECK(!scene.meshes.empty());
        // The same bytes through the file path agree.
        hm::test::write_bytes(dir / s.name, s.bytes);
        CHECK(hm::scene::load_gltf(dir / s.name).meshes.size() == scene.meshes.size());
    }
}
