// The memory budget counts instances and what the renderer makes of them (issue 31, item 5;
// scene.h render_cost, docs/reliability.md): a file of 10^4 one-triangle nodes is refused
// before allocation under a budget its vertices fit but its instance buffer does not, naming
// the part and its bytes, and it loads and renders under a budget a little above the total.
// The expected bytes come from the layouts: the renderer's structs (checked against the SPIR-V
// in layout_test.cpp) and instance_cull.comp's own structs, reflected here.
#include <catch2/catch.hpp>

#include <cstring>
#include <string>
#include <vector>

#include "files.h"
#include "harness.h"
#include "render_scene.h"
#include "hm/renderer/gpu_data.h"
#include "hm/renderer/renderer.h"
#include "hm/renderer/test_access.h"
#include "hm/rhi/reflection.h"
#include "hm/scene/gltf.h"

namespace hm::shaders {
const std::vector<uint32_t>* builtin_shader(std::string_view name);
}

using namespace hm;
using Catch::Contains;

namespace {

constexpr uint64_t kSide = 100, kNodes = kSide * kSide;

using hm::test::base64;  // tests/support/files.h

// kNodes nodes of one non-indexed triangle (POSITION and NORMAL, no material) on a grid.
std::string grid_gltf() {
    const std::vector<float> data = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0, 0.5f, 0, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    std::vector<uint8_t> bin(data.size() * 4);
    std::memcpy(bin.data(), data.data(), bin.size());
    std::string nodes, roots;
    for (uint64_t i = 0; i < kNodes; ++i) {
        nodes += std::string(i ? "," : "") + R"({"mesh":0,"translation":[)" + std::to_string(double(i % kSide) * 1.5) + "," +
                 std::to_string(double(i / kSide) * 1.5) + ",0]}";
        roots += std::string(i ? "," : "") + std::to_string(i);
    }
    return R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":72,"uri":"data:application/octet-stream;base64,)" + base64(bin) +
           R"("}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":36}],)"
           R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[-0.5,-0.5,0],"max":[0.5,0.5,0]},)"
           R"({"bufferView":1,"componentType":5126,"count":3,"type":"VEC3"}],)"
           R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1}}]}],"nodes":[)" +
           nodes + R"(],"scenes":[{"nodes":[)" + roots + R"(]}],"scene":0})";
}

uint64_t reflected_size(const char* shader, const char* type) {
    const auto* spirv = shaders::builtin_shader(shader);
    REQUIRE(spirv);
    const auto b = rhi::reflect_struct(*spirv, type);
    REQUIRE(b.has_value());
    return b->size;
}

scene::Scene load(const std::string& json, uint64_t budget) {
    return scene::load_gltf_from_memory(std::span(reinterpret_cast<const uint8_t*>(json.data()), json.size()), "grid.gltf",
                                        scene::LoadOptions{.memory_budget = budget});
}

}  // namespace

TEST_CASE("memory budget: 10^4 instances are refused naming the instance buffer, and load above the total", "[memory-budget][contract]") {
    // docs/reliability.md, "the memory budget": per material the scene's Material, its four GPU
    // records and 20 texture slots of 64 bytes; a primitive's vertices and its read and list
    // indices; per node a Node, per mesh instance an Instance; per (instance, primitive) record
    // a GPUInstanceData and 256 bytes of the upload's CPU lists; GPU culling for its views (here
    // the camera alone) a box and a visible-list slot per record, per cluster (at most 64
    // instances of one draw, one more for the mirrored split) a Cluster, its union Box and a 5-word
    // DrawIndexedIndirectArgs per view, and two counters per view.
    const uint64_t material = sizeof(scene::Material) + sizeof(renderer::GPUMaterialData) + sizeof(renderer::GPUTextureTransforms) +
                              sizeof(renderer::GPUMaterialExt) + sizeof(renderer::GPUExtTextureTransforms) + 20 * 64;
    const uint64_t vertices = 3 * sizeof(scene::Vertex) + (3 + 3) * sizeof(uint32_t);
    const uint64_t nodes = kNodes * sizeof(scene::Node), instances = kNodes * sizeof(scene::Instance);
    const uint64_t instance_buffer = kNodes * sizeof(renderer::GPUInstanceData), cpu_lists = kNodes * 256;
    const uint64_t box = reflected_size("instance_cull.comp", "Box"), cluster = reflected_size("instance_cull.comp", "Cluster");
    CHECK(box == 32);
    CHECK(cluster == 32);
    const uint64_t views = 1, clusters = (kNodes + 63) / 64 + 1;
    const uint64_t culling = kNodes * (box + views * 4) + clusters * (cluster + box + views * 5 * 4) + views * 2 * 4;
    const uint64_t total = material + vertices + nodes + instances + instance_buffer + cpu_lists + culling;
    const std::string json = grid_gltf();

    // The vertices, nodes and scene instances fit; the instance buffer does not.
    const uint64_t short_of_records = material + vertices + nodes + instances + instance_buffer - 1;
    try {
        (void)load(json, short_of_records);
        FAIL("the instance buffer fit");
    } catch (const scene::LoadError& e) {
        CHECK_THAT(e.what(), Contains("grid.gltf") && Contains("the renderer's instance buffer: 10000 records") &&
                                 Contains("(" + std::to_string(instance_buffer) + " bytes) beside the") &&
                                 Contains("over the memory budget of " + std::to_string(short_of_records >> 20) + " MiB (" +
                                          std::to_string(short_of_records) + " bytes"));
    }
    // One byte short of the total: the culling buffers, the last part, do not fit.
    try {
        (void)load(json, total - 1);
        FAIL("the culling buffers fit");
    } catch (const scene::LoadError& e) {
        CHECK_THAT(e.what(), Contains("GPU culling's buffers for 1 views") && Contains("(" + std::to_string(culling) + " bytes)"));
    }

    // A little above the total: it loads, and what the renderer makes stays within the charge.
    const scene::Scene s = load(json, total + 4096);
    REQUIRE(s.instances.size() == kNodes);
    auto d = test::make_device(test::backend_under_test());
    renderer::Renderer r(*d);
    r.set_scene(s);
    auto out = d->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = 64, .height = 64, .usage = rhi::kTextureRenderTarget, .name = "output"});
    const renderer::FrameResult f = r.render(test::scene_camera(s, 64, 64), {}, *out);
    CHECK(r.gpu_scene()->instance_buffer().desc().size == instance_buffer);
    const uint64_t culler = renderer::TestAccess::gpu_culler_bytes(r);
    INFO(test::pass_reason(f, "instance_cull"));
    CHECK(culler <= culling);
    if (d->info().indirect_first_instance) CHECK(culler > 0);  // culled on the GPU: 10^4 instances in 157 clusters
    test::require_no_messages(*d, "budget frame");
}
