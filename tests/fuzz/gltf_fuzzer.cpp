// libFuzzer target for the scene loader: every input is handed to load_gltf_from_memory as a
// GLB (when it starts with the "glTF" magic) or as glTF JSON. The loader must return a scene
// or throw scene::LoadError; anything else (a crash, an ASan/UBSan report, another exception
// type, a hang, an allocation over -rss_limit_mb) is a bug. Every crash found becomes a file
// in tests/fuzz/regressions/, replayed by tests/reliability/fuzz_regressions_test.cpp.
//
// External URIs resolve against an empty private directory, so a fuzzed "uri" cannot make
// the loader read anything but data: URIs and the GLB BIN chunk.
//
// The loader reads the "nodes" and "scenes" arrays itself (scene/src/gltf_nodes.h) and
// promises to read what it takes exactly as tinygltf would: every JSON input it takes is also
// read by tinygltf, and a difference (or a document it took that tinygltf's JSON parser
// rejects) aborts.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <span>
#include <string>
#include <unistd.h>

#include <tiny_gltf.h>

#include "gltf_nodes.h"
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

bool no_images(tinygltf::Image*, int, std::string*, std::string*, int, int, const unsigned char*, int, void*) { return true; }
bool no_file(const std::string&, void*) { return false; }
std::string same_path(const std::string& p, void*) { return p; }
bool no_read(std::vector<unsigned char>*, std::string*, const std::string&, void*) { return false; }
bool no_write(std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; }

// read_nodes against tinygltf on one JSON document.
void check_node_reader(std::string_view json) {
    const auto read = hm::scene::gltf_detail::read_nodes(json);
    if (!read || json.size() > (1u << 20)) return;
    tinygltf::TinyGLTF parser;
    parser.SetImageLoader(&no_images, nullptr);
    parser.SetFsCallbacks(tinygltf::FsCallbacks{&no_file, &same_path, &no_read, &no_write, nullptr});
    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    try {
        ok = parser.LoadASCIIFromString(&model, &err, &warn, json.data(), unsigned(json.size()), "");
    } catch (const std::exception&) {
        return;  // tinygltf's own faults are the loader's business (it turns them into LoadError)
    }
    if (!ok && err.find("[json.exception.") != std::string::npos) {
        std::fprintf(stderr, "read_nodes took a document tinygltf's JSON parser rejects: %s\n", err.c_str());
        std::abort();
    }
    // tinygltf stops at the first section it cannot read: compare only complete reads.
    if (ok && !(hm::scene::gltf_detail::nodes_from_tinygltf(model) == read->nodes)) {
        std::fprintf(stderr, "read_nodes read the nodes or scenes otherwise than tinygltf\n");
        std::abort();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::span<const uint8_t> bytes(data, size);
    const bool glb = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
    if (!glb) check_node_reader(std::string_view(reinterpret_cast<const char*>(data), size));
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
