// The WebGPU backend against the library it loads (issue 30): the header is a newer Dawn than
// the library, so what the backend declares is checked here against the library itself:
// every wgpu* function it calls exists, every enum value it declares (wgpu_enums.h) names the
// format or feature the backend means, and a missing or foreign library is a clear error.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <spirv-tools/libspirv.hpp>
#include <string>

#include "harness.h"
#include "hm/rhi/reflection.h"
#include "hm/rhi/shader_compiler.h"
#include "hm/rhi_webgpu/raw.h"
#include "hm/rhi_webgpu/webgpu_device.h"
#include "spirv_bridge.h"
#include "webgpu_internal.h"
#include "wgpu_enums.h"

using namespace hm;

TEST_CASE("webgpu library: every wgpu function the backend calls is exported", "[webgpu]") {
    const auto missing = webgpu::missing_functions();
    std::string names;
    for (const auto& n : missing) names += n + " ";
    INFO("missing from " << webgpu::library_path() << ": " << names);
    CHECK(missing.empty());
}

TEST_CASE("webgpu library: each texture format value names the format the backend means", "[webgpu]") {
    auto device = test::make_device(test::parse_backend("webgpu"));
    auto& d = static_cast<webgpu::WebGpuDevice&>(*device);
    const auto& api = webgpu::api();
    // Dawn names both formats when a view's format is incompatible with its texture's: view an
    // R8Unorm texture as each value and read the name back from the message.
    WGPUTextureDescriptor td = WGPU_TEXTURE_DESCRIPTOR_INIT;
    td.size = {4, 4, 1};
    td.format = webgpu::lib::R8Unorm;
    td.usage = WGPUTextureUsage_TextureBinding;
    WGPUTexture texture = api.DeviceCreateTexture(d.device(), &td);
    REQUIRE(texture);
    const std::pair<const char*, WGPUTextureFormat> formats[] = {
#define HM_FORMAT_ENTRY(name, value) {#name, webgpu::lib::name},
        HM_LIB_FORMATS(HM_FORMAT_ENTRY)
#undef HM_FORMAT_ENTRY
    };
    for (const auto& [name, value] : formats) {
        if (value == webgpu::lib::R8Unorm) continue;
        WGPUTextureViewDescriptor vd = WGPU_TEXTURE_VIEW_DESCRIPTOR_INIT;
        vd.format = value;
        std::string message;
        try {
            d.checked("view", [&] { return api.TextureCreateView(texture, &vd); });
        } catch (const rhi::Error& e) {
            message = e.what();
        }
        INFO(name << " = " << int(value) << ": " << message);
        CHECK(message.find(std::string("(TextureFormat::") + name + ")") != std::string::npos);
    }
    api.TextureRelease(texture);
    device->take_messages();
}

TEST_CASE("webgpu raw seam: Dawn's device and entry points for a raw loop, another backend's device refused", "[webgpu]") {
    // hm/rhi_webgpu/raw.h, what bench/raw_webgpu.cpp takes instead of the backend's private headers.
    auto device = test::make_device(test::parse_backend("webgpu"));
    const webgpu::RawDevice raw = webgpu::raw_device(*device);
    CHECK(raw.device != nullptr);
    CHECK(raw.queue != nullptr);
    CHECK(webgpu::get_proc_address("wgpuDeviceCreateBuffer") == reinterpret_cast<WGPUProc>(webgpu::api().DeviceCreateBuffer));
    CHECK(webgpu::get_proc_address("wgpuNoSuchFunction") == nullptr);
    CHECK(webgpu::texture_format(rhi::Format::RGBA8) == webgpu::lib::RGBA8Unorm);
    CHECK(webgpu::texture_format(rhi::Format::D32F) == webgpu::lib::Depth32Float);
    // A raw call Dawn refuses (MapRead combines only with CopyDst) is an error naming the step.
    webgpu::push_error_scope(*device);
    WGPUBufferDescriptor bd = WGPU_BUFFER_DESCRIPTOR_INIT;
    bd.size = 16;
    bd.usage = WGPUBufferUsage_MapRead | WGPUBufferUsage_Vertex;
    WGPUBuffer buffer = webgpu::api().DeviceCreateBuffer(raw.device, &bd);
    REQUIRE_THROWS_WITH(webgpu::pop_error_scope(*device, "raw seam test buffer"),
                        Catch::Matchers::Contains("WebGPU: raw seam test buffer: Buffer usages"));
    if (buffer) webgpu::api().BufferRelease(buffer);
    device->take_messages();

    auto other = test::make_device(test::parse_backend("null"));
    REQUIRE_THROWS_WITH(webgpu::raw_device(*other), Catch::Matchers::Contains("not a WebGPU device"));
}

TEST_CASE("webgpu library: a missing library is 'WebGPU backend unavailable' naming the file", "[webgpu]") {
    // Run by ctest with HM_WEBGPU_LIBRARY set to a file that does not exist.
    rhi::DeviceDesc desc{.backend = rhi::Backend::WebGPU};
    REQUIRE_THROWS_WITH(rhi::create_device(desc), Catch::Matchers::Contains("WebGPU backend unavailable: cannot load") &&
                                                      Catch::Matchers::Contains(std::getenv("HM_WEBGPU_LIBRARY")));
}

TEST_CASE("webgpu library: a library without Dawn's functions is refused, naming what it lacks", "[webgpu]") {
    // Run by ctest with HM_WEBGPU_LIBRARY set to a shared library that is not Dawn (libm).
    rhi::DeviceDesc desc{.backend = rhi::Backend::WebGPU};
    REQUIRE_THROWS_WITH(rhi::create_device(desc),
                        Catch::Matchers::Contains("WebGPU backend unavailable:") && Catch::Matchers::Contains("lacks wgpuCreateInstance"));
}

TEST_CASE("webgpu bridge: every shader's rewritten SPIR-V is valid for Vulkan 1.1", "[webgpu]") {
    // Dawn validates the SPIR-V it is given against Vulkan 1.1's rules ("Produced invalid SPIRV"
    // on NVIDIA for push_layout.comp), so the bridge's output must be valid there: in particular
    // the push-constant block, which becomes a uniform block, where std430 arrays of stride 4
    // are invalid.
    const std::filesystem::path dirs[] = {std::filesystem::path(HM_SOURCE_DIR) / "shaders",
                                          std::filesystem::path(HM_SOURCE_DIR) / "tests" / "shaders"};
    spvtools::SpirvTools tools(SPV_ENV_VULKAN_1_1);
    std::string messages;
    tools.SetMessageConsumer([&](spv_message_level_t, const char*, const spv_position_t&, const char* m) { messages += m; });
    int checked = 0, texture_arrays = 0;
    for (const auto& dir : dirs)
        for (const auto& entry : std::filesystem::directory_iterator(dir)) {
            const auto ext = entry.path().extension();
            if (ext != ".vert" && ext != ".frag" && ext != ".comp") continue;
            const auto compiled = rhi::compile_glsl_file(entry.path(), {std::filesystem::path(HM_SOURCE_DIR) / "shaders" / "common"});
            INFO(entry.path().string() << ": " << compiled.error);
            REQUIRE(compiled.ok());
            // A shader with a runtime texture array (bindless, ShaderNonUniform) never reaches
            // Dawn: WebGPU reports DeviceInfo::bindless false, and the layer above refuses such a
            // layout as Unsupported (conformance_texture_array.cpp's contract case).
            const auto reflected = rhi::reflect(compiled.spirv);
            if (std::any_of(reflected.bindings.begin(), reflected.bindings.end(), [](const rhi::ReflectedBinding& b) { return b.array; })) {
                ++texture_arrays;
                continue;
            }
            const bool storage = webgpu::push_block_needs_storage(compiled.spirv);
            for (int push_set : {-1, 1}) {
                messages.clear();
                const bool valid = tools.Validate(webgpu::bridge_spirv(compiled.spirv, push_set, storage));
                INFO("push set " << push_set << (storage ? " (read-only storage block)" : "") << ": " << messages);
                CHECK(valid);
            }
            if (entry.path().filename() == "push_layout.comp") {
                // Its std430 block (float w[3] at offset 44, stride 4) is no uniform layout: as a
                // uniform block the validator refuses it, so the bridge makes it a storage block.
                CHECK(storage);
                messages.clear();
                CHECK_FALSE(tools.Validate(webgpu::bridge_spirv(compiled.spirv, 1, false)));
                CHECK(messages.find("not aligned to 16") != std::string::npos);
            }
            if (entry.path().filename() == "compute_write.comp") CHECK_FALSE(storage);  // std140 block: stays uniform
            ++checked;
        }
    CHECK(checked > 40);
    CHECK(texture_arrays == 1);  // tests/shaders/texture_array.frag
}
