// The backend-parity harness. Every test runs once per backend (ctest lists each case with a
// [vulkan], [gl-osmesa], [gl-egl] and [vulkan-swiftshader] suffix; HM_TEST_BACKEND selects
// it). Image tests render on the backend under test and on a second backend in the same
// process and compare pixel by pixel; on a mismatch they write reference, result and a diff
// heat map as PNGs. lavapipe and llvmpipe (both Mesa) must agree bit for bit; SwiftShader, an
// independent implementation, is compared with lavapipe under an ImageRule (default:
// Filament's, no channel off by more than 5/255 on more than 0.1 % of the pixels).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "files.h"
#include "hm/rhi/device.h"
#include "hm/rhi/shader_compiler.h"
#include "hm/frontend/image_compare.h"

namespace hm::test {

// One backend configuration a test can run on.
struct BackendConfig {
    std::string name;  // "vulkan", "gl-osmesa", "gl-egl", "vulkan-swiftshader", "null"
    rhi::Backend backend = rhi::Backend::Vulkan;
    rhi::GlContext gl_context = rhi::GlContext::Osmesa;
    std::string adapter;  // device-name filter (rhi::DeviceDesc::adapter)
    // Which implementation family: configs of one family must agree bit for bit.
    std::string family = "mesa";
};

// How closely an independent implementation must match the parity device: a pixel counts as
// off when a channel differs by more than `channel` (unorm: absolute; float formats: relative
// to max(1, |reference|)); at most `max_fraction` of the pixels may be off. A test that needs
// more than the default names why (docs/testing.md lists them).
using frontend::ImageRule;  // hm/frontend/image_compare.h: the one implementation hm_parity shares

// The whole demo scene at 160x96 .. 256x144 (measured 0.1 .. 1.6 % of the pixels past 5/255,
// docs/testing.md): 25 spheres, a torus and a cut-out quad make silhouettes a large share of
// so small an image, and where the two rasterizers cover an edge pixel differently it differs
// by the full contrast; the minified checker's trilinear weights follow each implementation's
// (allowed) LOD approximation; shadow-map and contact-shadow edges move with the caster's
// rasterization. Every such pixel is an edge: interiors agree.
inline constexpr ImageRule kDemoSceneRule{5.0f / 255.0f, 0.025, "demo scene at thumbnail size: edges, minified checker, shadow edges"};
// The live rule of one demo-scene image (issue 33): 5/255 on twice the fraction SwiftShader was
// measured to need against lavapipe on that image, rounded up to 0.2, 0.3, 0.5, 1, 2 or 2.5 %
// (never more than kDemoSceneRule), so each image is held to its own figure. docs/testing.md
// lists the figures and what the differing pixels are. An image without an entry throws.
const ImageRule& demo_scene_rule(const std::string& image);

// The backend under test (HM_TEST_BACKEND, default "vulkan").
const BackendConfig& backend_under_test();
// The backend the test is compared against: Vulkan for GL runs, GL (OSMesa) for Vulkan runs,
// lavapipe for SwiftShader, or HM_TEST_PARITY_BACKEND. Not to be called when live parity is off.
const BackendConfig& parity_backend();
// False when HM_TEST_PARITY_BACKEND=none: no second device, stored references only.
bool live_parity();
// True when the backend under test and the parity backend are different implementations
// (compared under an ImageRule, not bit for bit).
bool parity_is_independent();
BackendConfig parse_backend(const std::string& name);
// True when the backend under test rasterizes on SwiftShader: directly (vulkan-swiftshader) or
// under Dawn (webgpu, whose default adapter is SwiftShader's; on the GPU machine it is not).
// Bounds set by SwiftShader's own arithmetic (its interpolation) apply to both.
inline bool rasterizes_on_swiftshader() {
    const BackendConfig& b = backend_under_test();
    return b.family == "swiftshader" || (b.family == "dawn" && b.adapter.find("SwiftShader") != std::string::npos);
}
// Dawn's Null backend (test device webgpu-null) validates every call and executes none: what a
// copy or readback returns there is undefined, so contract cases skip their byte comparisons.
inline bool runs_no_work(const rhi::Device& d) {
    return d.info().backend == rhi::Backend::WebGPU && d.info().device_name == "Null backend";
}
inline constexpr const char* kNoWorkReason = "Dawn's Null backend executes no copies: readback bytes are undefined there";

// A device with validation on (Vulkan: the Khronos layer; GL: KHR_debug). Fails the test
// (throws) if the backend cannot start. `sync_validation`
// false keeps the layer but drops its synchronization validation (memory soaks only: it grows
// with every submission, rhi::DeviceDesc::sync_validation).
// `max_anisotropy` caps the device's anisotropic filtering (rhi::DeviceDesc).
std::unique_ptr<rhi::Device> make_device(const BackendConfig& cfg, bool sync_validation = true, float max_anisotropy = 16.0f);
// A device's messages, sorted: `failures` are the errors and warnings of type Validation or
// Other (the Khronos layer, KHR_debug errors, RHI misuse); `notes` are the rest: performance
// messages of any severity (a driver's hint is no bug of ours) and Info. With
// `performance_fails` (a test that asks for performance messages) those fail too.
struct SortedMessages {
    std::vector<rhi::Message> failures;
    std::vector<rhi::Message> notes;
};
SortedMessages sort_messages(std::vector<rhi::Message> messages, bool performance_fails = false);
// REQUIREs that the device produced no failing message (sort_messages); prints the notes
// ("[note] ..." on stdout, visible with ctest -V) without failing on them.
void require_no_messages(rhi::Device& device, const std::string& context, bool performance_fails = false);

using frontend::Image;

Image read_image(rhi::Device& device, const rhi::Texture& texture, uint32_t mip = 0, uint32_t layer = 0);

// Every channel of every texel finite; otherwise false, and `where` (if given) names the first
// bad texel, channel and value. The one copy the numerics, screen-space and scene tests share.
bool all_finite(const Image& img, std::string* where = nullptr);

// compare(a, b, tolerance, relative): bit-exact unless tolerance > 0 (hm/frontend/image_compare.h).
using frontend::compare;
using frontend::Comparison;

// Half and float formats (depth included): compared relative to max(1, |reference|).
bool is_float_format(rhi::Format format);

// HM_TEST_OUTPUT, or "test-output": where failure images go.
std::string test_output_dir();
// Writes <out>/<test>/{reference,result,diff}.png (in the stored-reference encoding, reference.h).
void write_failure_images(const std::string& test, const Image& reference, const Image& result);
void write_png(const std::string& path, const Image& image);

// Whether render_parity also compares the image with tests/reference/<test>.png (reference.h).
// Only pictures are stored: a test whose image is a buffer of numbers checked against its own
// double-precision truth, or Monte Carlo output, passes None and says why at the call.
enum class StoredReference { Compare, None };

// Renders `render` on the backend under test and on the parity backend, asserts that both are
// free of validation messages and that they agree: within `tolerance` (0 = bit-identical)
// inside one implementation family, under `rule` across families. Then (`stored`) compares the
// image of the backend under test with its stored reference. HM_TEST_PARITY_BACKEND=none drops
// the live comparison (a machine that has only the backend under test): the stored reference
// is then the only one. Returns the image of the backend under test.
using RenderFn = std::function<Image(rhi::Device&)>;
Image render_parity(const std::string& test, const RenderFn& render, float tolerance = 0.0f, const ImageRule& rule = {},
                    StoredReference stored = StoredReference::Compare);

// Loads embedded test SPIR-V (tests/shaders, compiled at build time by glslang).
std::unique_ptr<rhi::Shader> load_shader(rhi::Device& device, const std::string& file);
const std::vector<uint32_t>& test_spirv(const std::string& file);

// The source tree's shaders/ (HM_SOURCE_DIR at build time), and a copy of it in a TempDir for
// tests that edit shaders and reload them.
std::filesystem::path source_shader_dir();
void copy_source_shaders(const TempDir& dir);

template <class T>
std::span<const std::byte> as_bytes(const std::vector<T>& v) {
    return std::as_bytes(std::span<const T>(v));
}

}  // namespace hm::test
