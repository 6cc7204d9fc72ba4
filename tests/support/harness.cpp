#include "harness.h"
#include "reference.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

#include <stb/stb_image_write.h>

namespace hm::shaders {
const std::vector<uint32_t>* test_shader(std::string_view name);
}

namespace hm::test {

std::string test_output_dir() {
    const char* env = std::getenv("HM_TEST_OUTPUT");
    return env ? env : "test-output";
}

BackendConfig parse_backend(const std::string& name) {
    // The devices the backends declare (rhi_<name>/test_devices.cmake, through tests/CMakeLists.txt):
    // word, device, backend, GL context, adapter filter, the variable that overrides the adapter, family.
    struct Entry {
        const char* word;
        const char* device;
        rhi::Backend backend;
        rhi::GlContext gl_context;
        const char* adapter;
        const char* adapter_env;
        const char* family;
    };
    static const Entry kDevices[] = {
#define HM_TEST_DEVICE(word, device, backend, gl_context, adapter, adapter_env, family) \
    {word, device, rhi::Backend::backend, rhi::GlContext::gl_context, adapter, adapter_env, family},
#include "test_devices.inc"
#undef HM_TEST_DEVICE
    };
    std::string known;
    for (const Entry& e : kDevices) {
        if (name == e.word) {
            const char* over = *e.adapter_env ? std::getenv(e.adapter_env) : nullptr;
            return {e.device, e.backend, e.gl_context, over ? over : e.adapter, e.family};
        }
        known += (known.empty() ? "" : ", ") + std::string(e.word);
    }
    throw std::runtime_error("HM_TEST_BACKEND='" + name + "': expected one of " + known);
}

const BackendConfig& backend_under_test() {
    static const BackendConfig cfg = [] {
        const char* env = std::getenv("HM_TEST_BACKEND");
        return parse_backend(env ? env : "vulkan");
    }();
    return cfg;
}

const BackendConfig& parity_backend() {
    // HM_TEST_PARITY_BACKEND overrides (the GPU machine has no OSMesa: compare with gl-egl).
    static const BackendConfig cfg = [] {
        if (const char* env = std::getenv("HM_TEST_PARITY_BACKEND")) return parse_backend(env);
        if (backend_under_test().family == "swiftshader" || backend_under_test().family == "dawn") {
            // Both ICDs are loaded in SwiftShader's test processes: pick lavapipe by name.
            BackendConfig lvp = parse_backend("vulkan");
            lvp.adapter = "llvmpipe";
            return lvp;
        }
        return backend_under_test().backend == rhi::Backend::Vulkan ? parse_backend("gl-osmesa") : parse_backend("vulkan");
    }();
    return cfg;
}

bool live_parity() {
    const char* env = std::getenv("HM_TEST_PARITY_BACKEND");
    return !env || std::string(env) != "none";
}

bool parity_is_independent() { return backend_under_test().family != parity_backend().family; }

std::unique_ptr<rhi::Device> make_device(const BackendConfig& cfg, bool sync_validation, float max_anisotropy) {
    rhi::DeviceDesc desc;
    desc.backend = cfg.backend;
    desc.gl_context = cfg.gl_context;
    desc.adapter = cfg.adapter;
    desc.max_anisotropy = max_anisotropy;
    // Validation is always on in the suite. HM_TEST_VALIDATION changes that, and says so on
    // stderr: "0" turns it off (diagnosis only, e.g. to tell the layer's own memory from the
    // driver's in a soak); "gl-only" keeps GL's KHR_debug and drops the Khronos Vulkan layer,
    // which the sanitizer stage does (scripts/sanitize.sh: the layer's own exit-time leaks).
    static const std::string mode = [] {
        const char* env = std::getenv("HM_TEST_VALIDATION");
        const std::string m = env ? env : "1";
        if (m == "0")
            std::fprintf(stderr, "harness: HM_TEST_VALIDATION=0, validation layer / KHR_debug OFF (diagnosis only)\n");
        else if (m == "gl-only")
            std::fprintf(stderr, "harness: HM_TEST_VALIDATION=gl-only, Khronos Vulkan layer OFF, GL KHR_debug on\n");
        else if (m != "1")
            throw std::runtime_error("HM_TEST_VALIDATION='" + m + "': expected 1, 0 or gl-only");
        return m;
    }();
    desc.validation = mode == "1" || (mode == "gl-only" && cfg.backend == rhi::Backend::GL);
    desc.sync_validation = sync_validation;
    return rhi::create_device(desc);
}

SortedMessages sort_messages(std::vector<rhi::Message> messages, bool performance_fails) {
    SortedMessages out;
    for (rhi::Message& m : messages) {
        const bool fails = m.type == rhi::MessageType::Performance ? performance_fails : m.severity != rhi::MessageSeverity::Info;
        (fails ? out.failures : out.notes).push_back(std::move(m));
    }
    return out;
}

void require_no_messages(rhi::Device& device, const std::string& context, bool performance_fails) {
    const SortedMessages sorted = sort_messages(device.take_messages(), performance_fails);
    for (const auto& m : sorted.notes) std::printf("[note] %s (%s): %s\n", context.c_str(), rhi::to_string(m.type), m.text.c_str());
    for (const auto& m : sorted.failures) UNSCOPED_INFO(context << " (" << rhi::to_string(m.type) << "): " << m.text);
    REQUIRE(sorted.failures.empty());
}

bool all_finite(const Image& img, std::string* where) {
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x)
            for (uint32_t c = 0; c < img.channels(); ++c)
                if (!std::isfinite(img.channel(x, y, c))) {
                    if (where) {
                        std::ostringstream s;
                        s << "texel (" << x << ", " << y << ") channel " << c << " = " << img.channel(x, y, c);
                        *where = s.str();
                    }
                    return false;
                }
    return true;
}

Image read_image(rhi::Device& device, const rhi::Texture& texture, uint32_t mip, uint32_t layer) {
    Image img;
    img.width = texture.width(mip);
    img.height = texture.height(mip);
    img.format = texture.desc().format;
    img.bytes = device.read_texture(texture, mip, layer);
    REQUIRE(img.bytes.size() == size_t(img.width) * img.height * rhi::texel_size(img.format));
    return img;
}

void write_png(const std::string& path, const Image& image) {
    const std::vector<uint8_t> rgba = encode_rgba8(image);
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    stbi_write_png(path.c_str(), int(image.width), int(image.height), 4, rgba.data(), int(image.width * 4));
}

void write_failure_images(const std::string& test, const Image& reference, const Image& result) {
    const std::string dir = test_output_dir() + "/" + test;
    write_png(dir + "/reference.png", reference);
    write_png(dir + "/result.png", result);
    write_png(dir + "/diff.png", frontend::heat_map(reference, result));
}

bool is_float_format(rhi::Format f) {
    switch (f) {
        case rhi::Format::RGBA16F:
        case rhi::Format::RG16F:
        case rhi::Format::R16F:
        case rhi::Format::RGBA32F:
        case rhi::Format::RG32F:
        case rhi::Format::R32F:
        case rhi::Format::D32F: return true;
        default: return false;
    }
}

namespace {

// Asserts that two images of the same work agree: within `tolerance` inside one family, under
// `rule` across families; writes failure images.
// GL against Vulkan on one GPU whose drivers are not Mesa's (issue 34): two shader compilers, so
// the half-float rule of frontend::HalfStepRule applies (docs/testing.md). Mesa compiles both
// APIs through NIR and keeps the rule of 0.
bool two_compilers_of_one_gpu(const rhi::DeviceInfo& a, const rhi::DeviceInfo& b) {
    const auto mesa = [](const rhi::DeviceInfo& i) {
        for (const std::string* t : {&i.api_version, &i.device_name, &i.driver})
            for (const char* word : {"Mesa", "llvmpipe", "SwiftShader"})
                if (t->find(word) != std::string::npos) return true;
        return i.software;
    };
    const auto vendor = [](const std::string& name) { return name.substr(0, name.find(' ')); };
    return a.backend != b.backend && !mesa(a) && !mesa(b) && vendor(a.device_name) == vendor(b.device_name);
}

void require_parity(const std::string& test, const Image& reference, const Image& result, float tolerance, const ImageRule& rule,
                    bool two_compilers) {
    const auto& cfg = backend_under_test();
    const auto& ref_cfg = parity_backend();
    if (parity_is_independent()) {
        const Comparison cmp = compare(reference, result, rule.channel, is_float_format(result.format));
        const double fraction = cmp.pixels ? double(cmp.differing_pixels) / double(cmp.pixels) : 0.0;
        INFO(test << ": " << cfg.name << " vs " << ref_cfg.name << " (" << rule.why << ": > " << rule.channel << " on at most "
                  << rule.max_fraction * 100.0 << " % of the pixels): " << cmp.summary());
        if (cmp.differing_pixels != 0) write_failure_images(test + "-" + cfg.name, reference, result);
        std::printf("[parity] %s %s vs %s: %s (%.3f %% past %.4f, allowed %.3f %%: %s)\n", test.c_str(), cfg.name.c_str(),
                    ref_cfg.name.c_str(), cmp.summary().c_str(), fraction * 100.0, rule.channel, rule.max_fraction * 100.0, rule.why);
        CHECK(fraction <= rule.max_fraction);
        return;
    }
    const Comparison cmp = compare(reference, result, tolerance);
    if (two_compilers && tolerance == 0.0f && cmp.differing_pixels != 0 && frontend::within_half_steps(cmp, result.format)) {
        const frontend::HalfStepRule half;
        std::printf("[parity] %s %s vs %s: %s: within the rule '%s'\n", test.c_str(), cfg.name.c_str(), ref_cfg.name.c_str(),
                    cmp.summary().c_str(), half.why);
        return;
    }
    INFO(test << ": " << cfg.name << " vs " << ref_cfg.name << ": " << cmp.summary());
    if (cmp.differing_pixels != 0) write_failure_images(test + "-" + cfg.name, reference, result);
    // Printed for the parity figures in the closing notes (visible with ctest -V).
    std::printf("[parity] %s %s vs %s: %s\n", test.c_str(), cfg.name.c_str(), ref_cfg.name.c_str(), cmp.summary().c_str());
    CHECK(cmp.differing_pixels == 0);
}

}  // namespace

// The anisotropy cap the stored references were made with (lavapipe: none).
constexpr float kStoredReferenceAnisotropy = 1.0f;

const ImageRule& demo_scene_rule(const std::string& image) {
    // SwiftShader against lavapipe, % of the pixels past 5/255 (the live [parity] figures,
    // 2026-12-24, docs/testing.md), and the rule: twice that, rounded up. The HDR images
    // (demo-hdr, ibl-demo, screen-space-*) count relative differences, so their figures are
    // not the stored thumbnails' (tests/reference/tolerances.txt).
    static const std::map<std::string, ImageRule> rules = {
        {"demo", {5.0f / 255.0f, 0.025, "demo thumbnail: silhouettes, torus checker, shadow edges (SwiftShader 1.17 %)"}},
        {"demo-hdr", {5.0f / 255.0f, 0.025, "demo HDR thumbnail: silhouettes, torus checker, shadow edges (SwiftShader 1.11 %)"}},
        {"debug-normals", {5.0f / 255.0f, 0.003, "demo normals: silhouettes, grille-hole contours (SwiftShader 0.150 %)"}},
        {"debug-base-color", {5.0f / 255.0f, 0.01, "demo base colour: the torus checker's cell edges (SwiftShader 0.358 %)"}},
        {"debug-roughness", {5.0f / 255.0f, 0.002, "demo roughness: silhouettes (SwiftShader 0.052 %)"}},
        {"debug-shadow-cascades", {5.0f / 255.0f, 0.003, "demo cascades: silhouettes, torus checker (SwiftShader 0.124 %)"}},
        {"debug-diffuse-only", {5.0f / 255.0f, 0.025, "demo diffuse: torus checker, shadow edges (SwiftShader 1.11 %)"}},
        {"debug-specular-only", {5.0f / 255.0f, 0.005, "demo specular: silhouettes, bump map (SwiftShader 0.195 %)"}},
        {"bc5-normals", {5.0f / 255.0f, 0.003, "demo normals with BC5: silhouettes, grille-hole contours (SwiftShader 0.124 %)"}},
        {"ibl-demo", {5.0f / 255.0f, 0.025, "demo under the sky, HDR: silhouettes, torus checker, shadow edges (SwiftShader 1.67 %)"}},
        {"ibl-diffuse-only", {5.0f / 255.0f, 0.02, "demo under the sky, diffuse: torus checker, shadow edges (SwiftShader 0.964 %)"}},
        {"ibl-specular-only", {5.0f / 255.0f, 0.005, "demo under the sky, specular: silhouettes, bump map (SwiftShader 0.247 %)"}},
        {"ibl-specular-occlusion", {5.0f / 255.0f, 0.002, "demo specular occlusion: silhouettes (SwiftShader 0.098 %)"}},
        {"screen-space-demo", {5.0f / 255.0f, 0.025, "demo with GTAO and contact shadows, HDR: edges (SwiftShader 1.46 %)"}},
        {"screen-space-demo-unfiltered", {5.0f / 255.0f, 0.025, "demo with unfiltered GTAO, HDR: edges (SwiftShader 1.46 %)"}},
        {"screen-space-debug-ao", {5.0f / 255.0f, 0.01, "GTAO at silhouettes: depth edges move with rasterization (SwiftShader 0.391 %)"}},
        {"screen-space-debug-bent-normals", {5.0f / 255.0f, 0.01, "GTAO at silhouettes (SwiftShader 0.326 %)"}},
        {"screen-space-debug-specular-occlusion", {5.0f / 255.0f, 0.01, "GTAO at silhouettes (SwiftShader 0.277 %)"}},
        {"screen-space-debug-contact-shadows",
         {5.0f / 255.0f, 0.003, "contact-shadow edges move with rasterization (SwiftShader 0.106 %)"}},
        {"aa-spheres-msaa1", {5.0f / 255.0f, 0.002, "sphere silhouettes, no MSAA (SwiftShader 0.087 %)"}},
        {"aa-spheres-msaa1-fxaa", {5.0f / 255.0f, 0.01, "sphere silhouettes under FXAA (SwiftShader 0.289 %)"}},
        {"aa-spheres-msaa4", {5.0f / 255.0f, 0.025, "sphere silhouettes, 4 samples: every edge pixel's coverage (SwiftShader 1.01 %)"}},
        // SwiftShader has 1 and 4 samples only: no figure, the demo-scene bound.
        {"aa-spheres-msaa8", kDemoSceneRule},
    };
    const auto it = rules.find(image);
    if (it == rules.end()) throw std::runtime_error("demo_scene_rule: no rule for '" + image + "' (tests/support/harness.cpp): measure it");
    return it->second;
}

Image render_parity(const std::string& test, const RenderFn& render, float tolerance, const ImageRule& rule, StoredReference stored) {
    const auto& cfg = backend_under_test();
    Image result, reference;
    // Like with like: the parity device is made first, and the device under test gets no more
    // anisotropic filtering than it has (Mesa 22 has none: rhi::apply_known_driver_defects).
    // Without live parity the stored references (made on lavapipe) set the cap: none.
    float max_anisotropy = 1.0f;
    rhi::DeviceInfo ref_info;
    if (live_parity()) {
        const auto& ref_cfg = parity_backend();
        auto device = make_device(ref_cfg);
        reference = render(*device);
        device->wait_idle();
        require_no_messages(*device, ref_cfg.name);
        max_anisotropy = device->info().max_anisotropy;
        ref_info = device->info();
    }
    bool two_compilers = false;
    {
        auto device = make_device(cfg, true, max_anisotropy);
        result = render(*device);
        device->wait_idle();
        require_no_messages(*device, cfg.name);
        two_compilers = live_parity() && two_compilers_of_one_gpu(device->info(), ref_info);
    }
    if (live_parity())
        require_parity(test, reference, result, tolerance, rule, two_compilers);
    else
        std::printf("[parity] %s %s: HM_TEST_PARITY_BACKEND=none, stored reference only\n", test.c_str(), cfg.name.c_str());
    if (stored == StoredReference::Compare) {
        // The stored references were made on lavapipe, with no anisotropic filtering: they are
        // compared with an image made at that setting, whatever the parity device allows
        // (issue 34: at NVIDIA's 16x, five references failed only when a parity device was given).
        if (max_anisotropy == kStoredReferenceAnisotropy) {
            check_stored_reference(test, result);
        } else {
            auto device = make_device(cfg, true, kStoredReferenceAnisotropy);
            const Image as_stored = render(*device);
            device->wait_idle();
            require_no_messages(*device, cfg.name + " (at the stored references' settings)");
            check_stored_reference(test, as_stored);
        }
    }
    return result;
}

std::filesystem::path source_shader_dir() { return std::filesystem::path(HM_SOURCE_DIR) / "shaders"; }

void copy_source_shaders(const TempDir& dir) {
    std::filesystem::copy(source_shader_dir(), dir.path(), std::filesystem::copy_options::recursive);
}

const std::vector<uint32_t>& test_spirv(const std::string& file) {
    const auto* words = hm::shaders::test_shader(file);
    if (!words) throw std::runtime_error("no embedded test shader named " + file);
    return *words;
}

std::unique_ptr<rhi::Shader> load_shader(rhi::Device& device, const std::string& file) {
    rhi::ShaderDesc desc;
    desc.stage = rhi::stage_from_path(file);
    desc.spirv = test_spirv(file);
    desc.name = file;
    return device.create_shader(desc);
}

}  // namespace hm::test
