// GPU culling of instanced draws (issue 31, renderer/foundations gpu_cull.h): the compute pass
// keeps exactly the instances CPU culling keeps (CullVolume::outside), cluster by cluster in
// instance order, each view into its own part of the list, and clamps to a view's capacity:
// with more visible instances than slots it writes no slot past the capacity and its records
// draw exactly `capacity` instances, frame after frame (the counters alternate).
#include <catch2/catch.hpp>

#include <cstring>
#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "hm/renderer/camera.h"
#include "hm/renderer/culling.h"
#include "hm/renderer/gpu_cull.h"
#include "hm/renderer/gpu_scene.h"
#include "hm/renderer/shader_library.h"
#include "skip.h"

using namespace hm;
using renderer::Bounds;
using renderer::DrawCall;

namespace {

// n x n unit boxes 3 apart on the XZ plane, centred on the origin; the view's side planes
// (x, z = +-20.5) fall at least 0.5 from every box, so the visible set follows from the geometry.
constexpr int kGrid = 40;
std::vector<Bounds> grid_boxes() {
    std::vector<Bounds> boxes;
    for (int z = 0; z < kGrid; ++z)
        for (int x = 0; x < kGrid; ++x) {
            const glm::vec3 c((x - (kGrid - 1) * 0.5f) * 3.0f, 0.0f, (z - (kGrid - 1) * 0.5f) * 3.0f);
            boxes.push_back({c - 0.5f, c + 0.5f});
        }
    return boxes;
}

renderer::CullVolume top_view(float half = 20.5f) {
    const glm::mat4 vp = renderer::ortho_reverse_z(-half, half, -half, half, 0.1f, 100.0f) *
                         glm::lookAt(glm::vec3(0.0f, 50.0f, 0.0f), glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, -1.0f));
    return renderer::camera_volume(vp);
}

// Two batches: instances [0, 1000) in two draws of different meshes, [1000, 1600) in one.
std::vector<renderer::DrawBatch> grid_batches() {
    std::vector<renderer::DrawBatch> b(2);
    b[0].draws = {{36, 0, 0, 0, 700}, {6, 36, 24, 700, 300}};
    b[1].draws = {{36, 0, 0, 1000, 600}};
    return b;
}

std::vector<uint32_t> words(rhi::Device& d, const rhi::Buffer& b) {
    const auto bytes = d.read_buffer(b);
    std::vector<uint32_t> w(bytes.size() / 4);
    std::memcpy(w.data(), bytes.data(), w.size() * 4);
    return w;
}

struct Culled {
    std::vector<rhi::DrawIndexedIndirectArgs> records;  // view after view
    std::vector<uint32_t> visible;
};

Culled run(rhi::Device& d, renderer::GpuCuller& culler, const std::vector<renderer::CullVolume>& views) {
    auto cmd = d.begin_commands();
    cmd->begin_compute_pass({.name = "cull"});
    culler.record(*cmd, views);
    cmd->end_compute_pass();
    d.submit(*cmd);
    Culled out;
    const auto a = d.read_buffer(culler.args());
    out.records.resize(size_t(culler.clusters()) * culler.views());
    std::memcpy(out.records.data(), a.data(), out.records.size() * sizeof(rhi::DrawIndexedIndirectArgs));
    out.visible = words(d, culler.visible());
    return out;
}

}  // namespace

TEST_CASE("GPU culling keeps the instances CPU culling keeps, per cluster in instance order", "[culling]") {
    auto device = test::make_device(test::backend_under_test());
    if (!renderer::gpu_cull_supported(device->info()))
        return test::skip("DeviceInfo::indirect_first_instance is false: the renderer culls on the CPU here");
    renderer::ShaderLibrary shaders(*device);
    const auto boxes = grid_boxes();
    const auto batches = grid_batches();
    renderer::GpuCuller culler(*device, shaders.get("instance_cull.comp"), boxes, batches, 2);
    REQUIRE(culler.clusters() == 11 + 5 + 10);  // 700 = 10 full + 60; 300 = 4 + 44; 600 = 9 + 24
    REQUIRE(culler.capacity() == boxes.size());
    // View 1 sees centres within 11.5 of the origin: 8 columns x 8 rows.
    const std::vector<renderer::CullVolume> views = {top_view(), top_view(11.5f)};
    const Culled got = run(*device, culler, views);
    const uint32_t expected_counts[2] = {14 * 14, 8 * 8};
    CHECK(culler.last_counts() == std::vector<uint32_t>{expected_counts[0], expected_counts[1]});

    for (uint32_t v = 0; v < 2; ++v) {
        const renderer::CullVolume& view = views[v];
        uint32_t r = v * culler.clusters(), total = 0, expected_total = 0;
        for (size_t b = 0; b < batches.size(); ++b) {
            CHECK(culler.args_offset(v, b) == uint64_t(r) * 20);
            for (const DrawCall& d : batches[b].draws)
                for (uint32_t i = 0; i < d.instance_count; i += renderer::kCullClusterSize, ++r) {
                    std::vector<uint32_t> want;
                    for (uint32_t k = d.first_instance + i;
                         k < d.first_instance + std::min(d.instance_count, i + renderer::kCullClusterSize); ++k)
                        if (!view.outside(boxes[k])) want.push_back(k);
                    const rhi::DrawIndexedIndirectArgs& rec = got.records[r];
                    INFO("view " << v << ", record " << r);
                    CHECK(rec.index_count == d.index_count);
                    CHECK(rec.first_index == d.first_index);
                    CHECK(rec.vertex_offset == d.vertex_offset);
                    REQUIRE(rec.instance_count == want.size());
                    if (rec.instance_count) {  // within the view's part of the list
                        CHECK(rec.first_instance >= v * culler.capacity());
                        CHECK(rec.first_instance + rec.instance_count <= (v + 1) * culler.capacity());
                    }
                    const std::vector<uint32_t> slice(got.visible.begin() + rec.first_instance,
                                                      got.visible.begin() + rec.first_instance + rec.instance_count);
                    CHECK(slice == want);
                    total += rec.instance_count;
                    expected_total += uint32_t(want.size());
                }
            CHECK(culler.records(b) == r - culler.args_offset(v, b) / 20);
        }
        CHECK(expected_total == expected_counts[v]);  // view 0: centres within 20 of the origin, 14 x 14
        CHECK(total == expected_total);
    }
    test::require_no_messages(*device, "GPU culling");
}

TEST_CASE("GPU culling clamps to the list's capacity: no slot past it is written, exactly capacity instances drawn", "[culling]") {
    auto device = test::make_device(test::backend_under_test());
    if (!renderer::gpu_cull_supported(device->info()))
        return test::skip("DeviceInfo::indirect_first_instance is false: the renderer culls on the CPU here");
    renderer::ShaderLibrary shaders(*device);
    const auto boxes = grid_boxes();
    const auto batches = grid_batches();
    constexpr uint32_t kCapacity = 100, kGuard = 256;  // 196 visible
    renderer::GpuCuller culler(*device, shaders.get("instance_cull.comp"), boxes, batches, 1, kCapacity, kGuard);
    const renderer::CullVolume view = top_view();
    for (int frame = 0; frame < 3; ++frame) {  // each frame adds to the counter the last one zeroed
        const Culled got = run(*device, culler, {view});
        CHECK(culler.last_counts() == std::vector<uint32_t>{196});  // before the clamp
        REQUIRE(got.visible.size() == kCapacity + kGuard);
        for (uint32_t s = kCapacity; s < kCapacity + kGuard; ++s) REQUIRE(got.visible[s] == renderer::GpuCuller::kUnwrittenSlot);
        uint32_t total = 0;
        std::vector<bool> slot_used(kCapacity, false);
        for (const rhi::DrawIndexedIndirectArgs& rec : got.records) {
            total += rec.instance_count;
            for (uint32_t s = rec.first_instance; s < rec.first_instance + rec.instance_count; ++s) {
                REQUIRE(s < kCapacity);
                CHECK(!slot_used[s]);  // slices do not overlap
                slot_used[s] = true;
                REQUIRE(got.visible[s] < boxes.size());
                CHECK(!view.outside(boxes[got.visible[s]]));
                if (s > rec.first_instance) CHECK(got.visible[s] > got.visible[s - 1]);  // instance order
            }
        }
        CHECK(total == kCapacity);
    }
    test::require_no_messages(*device, "GPU culling clamp");
}
