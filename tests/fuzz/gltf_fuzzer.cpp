// libFuzzer target for the scene loader: every input is handed to load_gltf_from_memory as a
// GLB (when it starts with the "glTF" magic) or as glTF JSON. The loader must return a scene
// or throw scene::LoadError; anything else (a crash, an ASan/UBSan report, another exception
// type, a hang, an allocation over -rss_limit_mb) is a bug. Every crash found becomes a file
// in tests/fuzz/regressions/, replayed by tests/reliability/fuzz_regressions_test.cpp.
//
// External URIs resolve against an empty private directory, so a fuzzed "uri" cannot make
// the loader read anything but data: URIs and the GLB BIN chunk.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <string>
#include <unistd.h>

#include "hm/scene/gltf.h"
#include "hm/scene/scene.h"

namespace {

const std::filesystem::path& base_dir() {
    static const std::filesystem::path dir = [] {
        auto d = std::filesystem::temp_directory_path() / ("hm-fuzz-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::span<const uint8_t> bytes(data, size);
    const bool glb = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
    try {
        const hm::scene::Scene s = hm::scene::load_gltf_from_memory(bytes, base_dir() / (glb ? "fuzz.glb" : "fuzz.gltf"));
        // Touch what a renderer would read, so a scene with inconsistent sizes is noticed.
        for (const auto& m : s.meshes)
            for (const auto& p : m.primitives)
                for (uint32_t i : p.indices)
                    if (i >= p.vertices.size()) {
                        std::fprintf(stderr, "index %u out of range (%zu vertices)\n", i, p.vertices.size());
                        std::abort();
                    }
        for (const auto& img : s.images) {
            const size_t texels = size_t(img.width) * img.height * 4;
            if ((img.hdr ? img.rgba32f.size() : img.rgba8.size()) != texels) {
                std::fprintf(stderr, "image %ux%u holds the wrong number of texels\n", img.width, img.height);
                std::abort();
            }
        }
    } catch (const hm::scene::LoadError& e) {
        // The expected outcome for a broken input. HM_FUZZ_VERBOSE=1 prints it (seed checks).
        static const bool verbose = std::getenv("HM_FUZZ_VERBOSE") != nullptr;
        if (verbose) std::fprintf(stderr, "LoadError: %s\n", e.what());
    }
    return 0;
}
