#include "reference.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

namespace hm::test {
namespace {

// The command docs/testing.md describes, named in every message that asks for it.
constexpr const char* kRegenerate = "scripts/update_references.sh (docs/testing.md: a reviewer looks at every changed image)";

bool update_requested() {
    const char* env = std::getenv("HM_UPDATE_REFERENCES");
    return env && std::string(env) == "1";
}

std::string manifest_path() { return reference_dir() + "/tolerances.txt"; }

// Parsed once per process: "<name> <channel steps> <max fraction> <why...>", '#' comments.
const std::map<std::string, ReferenceTolerance>& manifest() {
    static const std::map<std::string, ReferenceTolerance> table = [] {
        std::map<std::string, ReferenceTolerance> t;
        std::ifstream in(manifest_path());
        if (!in) throw std::runtime_error(manifest_path() + ": cannot be read (the stored-reference tolerances, docs/testing.md)");
        std::string line;
        for (int number = 1; std::getline(in, line); ++number) {
            if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
            std::istringstream s(line);
            std::string name;
            if (!(s >> name)) continue;
            ReferenceTolerance tol;
            const bool ok = bool(s >> tol.channel >> tol.max_fraction);
            std::getline(s >> std::ws, tol.why);
            if (!ok || tol.channel < 0 || tol.channel > 255 || !(tol.max_fraction >= 0.0 && tol.max_fraction <= 1.0) || tol.why.empty())
                throw std::runtime_error(manifest_path() + ":" + std::to_string(number) +
                                         ": expected '<name> <channel steps 0..255> <max fraction 0..1> <why>'");
            if (!t.emplace(name, tol).second)
                throw std::runtime_error(manifest_path() + ":" + std::to_string(number) + ": '" + name + "' is listed twice");
        }
        return t;
    }();
    return table;
}

Image rgba8_image(uint32_t width, uint32_t height, const uint8_t* rgba) {
    Image img{width, height, rhi::Format::RGBA8, {}};
    img.bytes.resize(size_t(width) * height * 4);
    std::memcpy(img.bytes.data(), rgba, img.bytes.size());
    return img;
}

void write_reference(const std::string& name, const Image& image) {
    const std::string& backend = backend_under_test().name;
    if (backend != kReferenceBackend)
        FAIL("HM_UPDATE_REFERENCES=1: references are written from " << kReferenceBackend << " (lavapipe) only, this is " << backend
                                                                    << "; run " << kRegenerate);
    const std::string path = reference_dir() + "/" + name + ".png";
    const auto rgba = encode_rgba8(image);
    std::filesystem::create_directories(reference_dir());
    if (stbi_write_png(path.c_str(), int(image.width), int(image.height), 4, rgba.data(), int(image.width * 4)) == 0)
        FAIL(path << ": cannot be written");
    std::printf("[reference] wrote %s (%ux%u)\n", path.c_str(), image.width, image.height);
    // One line per image for scripts/update_references.sh, which refuses a name that two test
    // cases write (each case runs in its own process, so the check here cannot see it).
    std::filesystem::create_directories(test_output_dir());
    std::ofstream(test_output_dir() + "/references-written.txt", std::ios::app)
        << name << '\t' << Catch::getResultCapture().getCurrentTestName() << '\n';
    if (!reference_tolerance(name))
        FAIL_CHECK(name << ": written, but " << manifest_path() << " has no tolerance for it: add a line '" << name
                        << " <channel steps> <max fraction> <why>'");
}

}  // namespace

std::vector<uint8_t> encode_rgba8(const Image& image) {
    std::vector<uint8_t> rgba(size_t(image.width) * image.height * 4, 0);
    const uint32_t channels = std::min(4u, image.channels());
    const bool hdr = is_float_format(image.format) && image.format != rhi::Format::D32F;
    for (uint32_t y = 0; y < image.height; ++y)
        for (uint32_t x = 0; x < image.width; ++x) {
            uint8_t* p = rgba.data() + (size_t(y) * image.width + x) * 4;
            p[3] = 255;
            for (uint32_t c = 0; c < channels; ++c) {
                float v = image.channel(x, y, c);
                if (!std::isfinite(v))
                    v = 1.0f;
                else if (hdr)
                    v = std::max(v, 0.0f) / (1.0f + std::max(v, 0.0f));
                p[c] = uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
            }
            if (channels == 1) p[1] = p[2] = p[0];
        }
    return rgba;
}

std::string reference_dir() {
#ifdef HM_REFERENCE_DIR
    return HM_REFERENCE_DIR;
#else
    return "tests/reference";
#endif
}

std::optional<ReferenceTolerance> reference_tolerance(const std::string& name) {
    const auto& t = manifest();
    const auto it = t.find(name);
    if (it == t.end()) return std::nullopt;
    return it->second;
}

void check_stored_reference(const std::string& name, const Image& image) {
    static std::set<std::string> seen;
    if (!seen.insert(name).second)
        FAIL("stored reference '" << name << "' is compared twice in this process: give each image its own name");
    if (update_requested()) return write_reference(name, image);

    const std::string path = reference_dir() + "/" + name + ".png";
    const auto tol = reference_tolerance(name);
    if (!tol) {
        FAIL_CHECK(name << ": " << manifest_path() << " has no tolerance for it: add a line '" << name
                        << " <channel steps> <max fraction> <why>'");
        return;
    }
    int w = 0, h = 0, n = 0;
    std::unique_ptr<uint8_t, void (*)(void*)> stored(stbi_load(path.c_str(), &w, &h, &n, 4), stbi_image_free);
    if (!stored) {
        FAIL_CHECK(name << ": no stored reference " << path << " (" << stbi_failure_reason() << "): run " << kRegenerate);
        return;
    }
    if (uint32_t(w) != image.width || uint32_t(h) != image.height) {
        FAIL_CHECK(path << " is " << w << "x" << h << ", the image is " << image.width << "x" << image.height << ": run " << kRegenerate);
        return;
    }

    const auto result = encode_rgba8(image);
    uint64_t off = 0;
    int largest = 0;
    // Pixels past a few fixed steps as well, the figures a tolerance is chosen from.
    constexpr int kSteps[] = {0, 1, 2, 5, 10, 32};
    uint64_t past[std::size(kSteps)] = {};
    for (size_t px = 0; px < result.size() / 4; ++px) {
        int worst = 0;
        for (size_t c = 0; c < 4; ++c) worst = std::max(worst, std::abs(int(result[px * 4 + c]) - int(stored.get()[px * 4 + c])));
        largest = std::max(largest, worst);
        if (worst > tol->channel) ++off;
        for (size_t i = 0; i < std::size(kSteps); ++i) past[i] += worst > kSteps[i];
    }
    const uint64_t pixels = uint64_t(image.width) * image.height;
    const double fraction = pixels ? double(off) / double(pixels) : 0.0;
    const std::string& backend = backend_under_test().name;
    std::ostringstream steps;
    for (size_t i = 0; i < std::size(kSteps); ++i) steps << (i ? ", " : "") << kSteps[i] << ": " << past[i];
    std::printf("[reference] %s %s: %llu of %llu pixels past %d/255 (%.3f %%, allowed %.3f %%), largest %d/255; past n/255: %s\n",
                name.c_str(), backend.c_str(), (unsigned long long)off, (unsigned long long)pixels, tol->channel, fraction * 100.0,
                tol->max_fraction * 100.0, largest, steps.str().c_str());
    if (largest > 0)
        write_failure_images(name + "-" + backend + "-stored", rgba8_image(image.width, image.height, stored.get()),
                             rgba8_image(image.width, image.height, result.data()));
    INFO(name << " on " << backend << " vs " << path << ": " << off << " of " << pixels << " pixels past " << tol->channel
              << "/255, allowed " << tol->max_fraction * 100.0 << " % (" << tol->why << "). If the change is intended, run "
              << kRegenerate);
    CHECK(fraction <= tol->max_fraction);
}

}  // namespace hm::test
