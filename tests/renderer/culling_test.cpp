// Per-view culling (issue 31, renderer/include/hm/renderer/culling.h): each view draws only the
// instances that can reach its pixels, and the image equals the one drawn with every instance
// in every view, pixel for pixel, on every device. The counts are checked against boxes placed
// so that the visible ones follow from the geometry alone.
#include <catch2/catch.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "render_scene.h"
#include "skip.h"
#include "truth.h"
#include "hm/renderer/culling.h"
#include "hm/renderer/gpu_cull.h"
#include "hm/renderer/gpu_scene.h"
#include "hm/renderer/renderer.h"
#include "hm/renderer/test_access.h"
#include "hm/scene/geometry.h"

using namespace hm;
using namespace hm::test::truth;

namespace {

// n x n unit boxes (half extent 0.5) of one mesh and material, `spacing` apart in X and Z,
// centred on the origin, and a camera above.
scene::Scene box_grid(int n, float spacing, bool lights) {
    scene::Scene s;
    s.name = "culling grid";
    s.materials.push_back(material(glm::vec3(0.7f), 0.0f, 0.6f));
    scene::Primitive box = scene::make_box(glm::vec3(0.5f));
    box.material = 0;
    s.meshes.push_back({"box", {box}});
    for (int z = 0; z < n; ++z)
        for (int x = 0; x < n; ++x)
            s.instances.push_back(
                {0, glm::translate(glm::mat4(1.0f), glm::vec3((x - (n - 1) * 0.5f) * spacing, 0.0f, (z - (n - 1) * 0.5f) * spacing))});
    // A floor under them receives the shadows.
    add_instance(s, scene::make_plane({n * spacing * 2.0f, n * spacing * 2.0f}), material(glm::vec3(0.5f), 0.0f, 1.0f),
                 glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, -0.5f, 0.0f)));
    if (lights) {
        s.directional_lights.push_back({.direction = glm::normalize(glm::vec3(0.4f, -1.0f, 0.3f)), .intensity = 2.0f});
        scene::PunctualLight p;
        p.position = {0.3f, 2.5f, -0.2f};
        p.intensity = 8.0f;
        p.range = 6.0f;
        s.punctual_lights.push_back(p);
    }
    scene::compute_bounds(s);
    return s;
}

// An orthographic view down -Y over x, z in [-half, half] (reverse-Z, as the renderer's).
glm::mat4 top_ortho(float half) {
    return renderer::ortho_reverse_z(-half, half, -half, half, 0.1f, 100.0f) *
           glm::lookAt(glm::vec3(0.0f, 50.0f, 0.0f), glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, -1.0f));
}

// Two 96x64 frames of a lit scene: a quarter of the pixels lit, and equal HDR channel for channel
// and equal after tonemapping.
void check_same_lit_frame(const test::Frame& a, const test::Frame& b) {
    REQUIRE(a.hdr.bytes.size() == b.hdr.bytes.size());
    uint64_t lit = 0, differ = 0;
    for (uint32_t y = 0; y < 64; ++y)
        for (uint32_t x = 0; x < 96; ++x) {
            lit += a.hdr.channel(x, y, 0) > 0.05f ? 1 : 0;
            for (int c = 0; c < 4; ++c) differ += a.hdr.channel(x, y, c) != b.hdr.channel(x, y, c) ? 1 : 0;
        }
    CHECK(lit > 96 * 64 / 4);
    CHECK(differ == 0);
    CHECK(a.ldr.bytes == b.ldr.bytes);
}

}  // namespace

TEST_CASE("culling keeps exactly the instances whose boxes meet the view, in runs of consecutive instances", "[culling][contract]") {
    auto device = test::make_device(test::backend_under_test());
    // The material layout (set 1) GpuScene's groups follow: five sampled textures.
    rhi::BindGroupLayoutDesc material_layout{.entries = {}, .name = "material (set 1)"};
    for (uint32_t i = 0; i < 5; ++i)
        material_layout.entries.push_back({.binding = i, .type = rhi::BindingType::SampledTexture, .stages = rhi::kStageFragment});
    auto layout = device->create_bind_group_layout(material_layout);
    // 31 x 31 boxes 10 apart: centres at -150, -140, ..., 150. A row's culled gap between two
    // views' worth of boxes (26) is past kCullMaxGap, so every run is its own draw.
    static_assert(renderer::kCullMaxGap < 26);
    const scene::Scene s = box_grid(31, 10.0f, false);
    renderer::GpuScene g(*device, s, *layout);
    const uint64_t total = 31 * 31 + 1;  // and the floor
    REQUIRE(g.instance_count() == total);
    REQUIRE(g.cullable());

    // |x|, |z| <= 25 reach boxes with |centre| <= 20 (edges at 20.5; 30 - 0.5 is past 25): 5 x 5,
    // and the floor, which spans every view here.
    const renderer::CullVolume v = renderer::camera_volume(top_ortho(25.0f));
    const renderer::ViewDraws d = g.view_draws(&v);
    CHECK(d.instances == 5 * 5 + 1);
    // The boxes are one instanced draw in row order: the five visible of each of five rows are
    // consecutive, so five draws of five, and one for the floor.
    CHECK(d.draws == 5 + 1);
    // A box edge exactly on the boundary (half 20.5: the boxes at 20 touch it) is kept.
    const renderer::CullVolume touch = renderer::camera_volume(top_ortho(19.5f));
    CHECK(g.view_draws(&touch).instances == 5 * 5 + 1);
    const renderer::CullVolume narrow = renderer::camera_volume(top_ortho(19.4f));
    CHECK(g.view_draws(&narrow).instances == 3 * 3 + 1);
    // No volume: every instance, as uploaded.
    const renderer::ViewDraws all = g.view_draws(nullptr);
    CHECK(all.instances == total);
    // 11 x 11: a gap of 6 (the rest of a row and the start of the next) is drawn with the runs
    // around it: one draw from the first visible box to the last, 5 + 4 x 11 boxes.
    static_assert(renderer::kCullMaxGap >= 6);
    const scene::Scene small = box_grid(11, 10.0f, false);
    renderer::GpuScene gs(*device, small, *layout);
    const renderer::ViewDraws merged = gs.view_draws(&v);
    CHECK(merged.draws == 1 + 1);
    CHECK(merged.instances == 5 + 4 * 11 + 1);

    // A caster volume has no near plane: boxes behind the eye (between the light and its near
    // plane) still cast. The light looks down from y = 50 with its near plane at y = -10.
    const glm::mat4 low_near = renderer::ortho_reverse_z(-25.0f, 25.0f, -25.0f, 25.0f, 60.0f, 100.0f) *
                               glm::lookAt(glm::vec3(0.0f, 50.0f, 0.0f), glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, -1.0f));
    const renderer::CullVolume cam_low = renderer::camera_volume(low_near);
    const renderer::CullVolume cast_low = renderer::caster_volume(low_near, glm::vec2(0.0f));
    CHECK(g.view_draws(&cam_low).instances == 0);
    CHECK(g.view_draws(&cast_low).instances == 5 * 5 + 1);
    // The range sphere of a point light at the origin, radius 11: the boxes at distance <= 11 of
    // it (the centre one, its four neighbours at 10; the diagonal ones' nearest corner is at
    // sqrt(2) * 9.5 = 13.4) and the floor.
    const renderer::CullVolume range = renderer::caster_volume(top_ortho(100.0f), glm::vec2(0.0f), glm::vec3(0.0f), 11.0f);
    CHECK(g.view_draws(&range).instances == 5 + 1);
    test::require_no_messages(*device, "culling counts");
}

TEST_CASE("a box between pixel centres covers no sample, one over a centre does", "[culling][contract]") {
    // A 4 x 4 viewport over x, z in [-2, 2]: pixel centres at -1.5, -0.5, 0.5, 1.5 world units.
    const glm::mat4 vp = top_ortho(2.0f);
    const renderer::CullVolume v = renderer::camera_volume(vp, glm::vec2(4.0f, 4.0f));
    const auto box = [](glm::vec3 c, float h) { return renderer::Bounds{c - glm::vec3(h, 0.0f, h), c + glm::vec3(h, 0.0f, h)}; };
    CHECK(v.covers_no_sample(box({0.0f, 0.0f, 0.0f}, 0.2f)));         // between four centres
    CHECK_FALSE(v.covers_no_sample(box({0.5f, 0.0f, 0.5f}, 0.1f)));   // over one
    CHECK_FALSE(v.covers_no_sample(box({0.0f, 0.0f, 0.0f}, 0.45f)));  // within the margin of four
    CHECK(v.covers_no_sample(box({1.0f, 0.0f, 0.0f}, 0.3f)));         // between columns, any row
    // No viewport (multisampled views): never.
    CHECK_FALSE(renderer::camera_volume(vp).covers_no_sample(box({0.0f, 0.0f, 0.0f}, 0.2f)));
    // The snapping margin of a device's sub-pixel bits: 2^-bits pixels, 1/16 for the 4 bits every
    // API allows (the default), 1/256 for lavapipe's and llvmpipe's 8.
    CHECK(renderer::snap_margin(4) == 1.0f / 16.0f);
    CHECK(renderer::snap_margin(8) == 1.0f / 256.0f);
    CHECK(v.snap == renderer::snap_margin(4));
    renderer::CullVolume fine = v;
    fine.snap = renderer::snap_margin(8);
    // An edge 0.05 pixel from four centres: within 1/16 of them, not within 1/256.
    CHECK(fine.covers_no_sample(box({0.0f, 0.0f, 0.0f}, 0.45f)));
    // 0.002 pixel: within 1/256 (a vertex there may snap onto the centre).
    CHECK_FALSE(fine.covers_no_sample(box({0.0f, 0.0f, 0.0f}, 0.498f)));
    // Far from the origin the float error of the clip positions widens the test: 3 * 10^5 units
    // out a float's step is 1/32 of a unit (here of a pixel), so a box 1/32 pixel beside a centre
    // may cover it there, and does not at the origin (no snapping margin in either).
    const auto beside = [](glm::vec3 o) {
        renderer::CullVolume b = renderer::camera_volume(renderer::ortho_reverse_z(-2.0f, 2.0f, -2.0f, 2.0f, 0.1f, 100.0f) *
                                                             glm::lookAt(o + glm::vec3(0.0f, 50.0f, 0.0f), o, glm::vec3(0.0f, 0.0f, -1.0f)),
                                                         glm::vec2(4.0f, 4.0f));
        b.snap = 0.0f;
        return b.covers_no_sample({o + glm::vec3(0.53125f, 0.0f, -0.6f), o + glm::vec3(0.5625f, 0.0f, -0.4f)});
    };
    CHECK(beside(glm::vec3(0.0f)));
    CHECK_FALSE(beside(glm::vec3(300000.0f, 0.0f, 0.0f)));
}

TEST_CASE("culled views draw the image of every instance in every view, pixel for pixel", "[culling]") {
    // Boxes smaller than a pixel far away, boxes outside the view, a directional light's four
    // cascades and a point light's six faces with a range: every kind of culling happens.
    scene::Scene s = box_grid(48, 1.6f, true);
    scene::Camera cam;
    cam.yfov = 0.9f;
    cam.world = glm::inverse(glm::lookAt(glm::vec3(3.0f, 3.0f, 9.0f), glm::vec3(-2.0f, 0.0f, -8.0f), glm::vec3(0.0f, 1.0f, 0.0f)));
    s.cameras.push_back(cam);
    renderer::RenderSettings culled;
    culled.ao.enabled = false;
    culled.ambient = glm::vec3(0.02f);
    culled.ibl.lut_size = 32;
    culled.ibl.lut_samples = 64;
    culled.shadow.resolution = 256;
    culled.punctual_shadow.resolution = 64;
    renderer::RenderSettings all = culled;
    all.cull_views = false;
    auto device = test::make_device(test::backend_under_test());
    const test::Frame a = test::render_frame(*device, s, culled, 96, 64);
    const test::Frame b = test::render_frame(*device, s, all, 96, 64);
    REQUIRE(test::pass_ran(a.result, "shadow"));
    REQUIRE(test::pass_ran(a.result, "punctual_shadow"));
    INFO("culled: " << test::pass_reason(a.result, "depth_prepass") << "; " << test::pass_reason(a.result, "shadow") << "; "
                    << test::pass_reason(a.result, "punctual_shadow"));
    // Culling happened in every kind of view (the counts the passes report).
    const std::string total = " of " + std::to_string(48 * 48 + 1) + " instances";
    CHECK(test::pass_reason(a.result, "depth_prepass").find(std::to_string(48 * 48 + 1) + total) == std::string::npos);
    CHECK(test::pass_reason(b.result, "depth_prepass").find(std::to_string(48 * 48 + 1) + total) != std::string::npos);
    CHECK(test::pass_reason(a.result, "punctual_shadow").find(std::to_string(48 * 48 + 1) + ",") == std::string::npos);
    check_same_lit_frame(a, b);
    test::require_no_messages(*device, "culled against unculled views");
}

namespace {

// An orthographic camera 50 above the origin looking down -Y (+X right, -Z up in the image),
// half-extent `mag`.
scene::Camera top_down_ortho(float mag) {
    scene::Camera cam;
    cam.perspective = false;
    cam.xmag = cam.ymag = mag;
    cam.zfar = 100.0f;
    cam.world = glm::inverse(glm::lookAt(glm::vec3(0.0f, 50.0f, 0.0f), glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, -1.0f)));
    return cam;
}

// 32 x 32 pixels under an orthographic camera over x, z in [-16, 16]: pixel (i, j)'s centre is
// at x = i - 15.5, z = j - 15.5 (the Y flip maps centres to centres). 1024 flat 0.2-unit quads
// 0.1 above a floor: on even rows, one on each even column's centre (256 that cover a centre)
// and one 0.03 to the right of each odd column's centre (256 that cover none, within 1/16 of a
// pixel of one); on odd rows, one between four centres (512, 0.4 from any). 16 one-pixel points
// 0.3 from a centre (their boxes cover none, their pixels one). A point light above casts the
// quads into six 64-texel faces.
scene::Scene sub_pixel_grid() {
    scene::Scene s;
    s.name = "sub-pixel grid";
    s.materials.push_back(material(glm::vec3(0.9f, 0.2f, 0.1f), 0.0f, 0.6f));
    s.materials.push_back(material(glm::vec3(0.1f, 0.9f, 0.2f), 0.0f, 1.0f));
    scene::Primitive quad = scene::make_plane({0.2f, 0.2f});
    quad.material = 0;
    s.meshes.push_back({"quad", {quad}});
    scene::Primitive point;
    point.topology = scene::Topology::Points;
    point.unlit = true;
    point.material = 1;
    point.vertices.push_back({});
    point.indices.push_back(0);
    scene::compute_primitive_bounds(point);
    s.meshes.push_back({"point", {point}});
    const auto at = [&](int mesh, float x, float y, float z) { s.instances.push_back({mesh, glm::translate(glm::mat4(1.0f), {x, y, z})}); };
    const auto centre = [](int i) { return float(i) - 15.5f; };
    for (int j = 0; j < 32; ++j)
        for (int i = 0; i < 32; ++i) {
            if (j % 2 == 1)
                at(0, centre(i) + 0.5f, 0.1f, centre(j) + 0.5f);
            else
                at(0, centre(i) + (i % 2 == 0 ? 0.0f : 0.13f), 0.1f, centre(j));
        }
    for (int j = 1; j < 32; j += 8)
        for (int i = 1; i < 32; i += 8) at(1, centre(i) + 0.3f, 0.2f, centre(j) + 0.3f);
    add_instance(s, scene::make_plane({32.0f, 32.0f}), material(glm::vec3(0.5f), 0.0f, 1.0f), glm::mat4(1.0f));
    scene::PunctualLight p;
    p.position = {0.3f, 6.0f, -0.2f};
    p.intensity = 20.0f;
    p.range = 12.0f;
    s.punctual_lights.push_back(p);
    scene::compute_bounds(s);
    s.cameras.push_back(top_down_ortho(16.0f));
    return s;
}

// The box grid with both lights, seen from low over its edge (the scene of the case above).
scene::Scene lit_grid(int n = 48) {
    scene::Scene s = box_grid(n, 1.6f, true);
    scene::Camera cam;
    cam.yfov = 0.9f;
    cam.world = glm::inverse(glm::lookAt(glm::vec3(3.0f, 3.0f, 9.0f), glm::vec3(-2.0f, 0.0f, -8.0f), glm::vec3(0.0f, 1.0f, 0.0f)));
    s.cameras.push_back(cam);
    return s;
}

renderer::RenderSettings small_settings(renderer::GpuCulling culling) {
    renderer::RenderSettings r;
    r.ao.enabled = false;
    r.ambient = glm::vec3(0.02f);
    r.ibl.lut_size = 32;
    r.ibl.lut_samples = 64;
    r.shadow.resolution = 256;
    r.punctual_shadow.resolution = 64;
    r.culling = culling;
    return r;
}

}  // namespace

TEST_CASE("the GPU culling path: the instance-cull pass runs first for every view and names its path", "[culling][contract]") {
    auto device = test::make_device(test::backend_under_test());
    if (!renderer::gpu_cull_supported(device->info()))
        return test::skip("DeviceInfo::indirect_first_instance is false: the renderer culls on the CPU here");
    const scene::Scene s = lit_grid(12);
    // 145 instances, culled on the GPU because the settings say so (Auto would cull them on the
    // CPU, below kGpuCullThreshold: the next case).
    const test::Frame gpu = test::render_frame(*device, s, small_settings(renderer::GpuCulling::Gpu), 48, 32);
    REQUIRE(test::pass_ran(gpu.result, "instance_cull"));
    const std::vector<std::string> ran = test::ran_passes(gpu.result);
    REQUIRE(ran.size() > 3);
    CHECK(ran[0] == "instance_cull");
    // One view per layer: the camera, four cascades, six faces of the point light.
    CHECK(test::pass_reason(gpu.result, "instance_cull").find("11 views (camera, 4 cascades, 6 punctual shadow layers)") !=
          std::string::npos);
    for (const char* pass : {"depth_prepass", "shadow", "punctual_shadow"}) {
        INFO(pass << ": " << test::pass_reason(gpu.result, pass));
        CHECK(test::pass_reason(gpu.result, pass).find("culled on the GPU (instance_cull)") != std::string::npos);
    }
    test::require_no_messages(*device, "GPU culling path");
}

TEST_CASE("GPU-culled views draw the CPU-culled image, pixel for pixel", "[culling]") {
    auto device = test::make_device(test::backend_under_test());
    if (!renderer::gpu_cull_supported(device->info()))
        return test::skip("DeviceInfo::indirect_first_instance is false: the renderer culls on the CPU here");
    // The camera, four cascades and six point-light faces each culled on the GPU, against the
    // same views culled on the CPU (which equal the unculled image: the case above).
    // 1025 instances: Auto culls them on the CPU (below kGpuCullThreshold).
    const scene::Scene s = lit_grid(32);
    const test::Frame a = test::render_frame(*device, s, small_settings(renderer::GpuCulling::Gpu), 96, 64);
    const test::Frame b = test::render_frame(*device, s, small_settings(renderer::GpuCulling::Auto), 96, 64);
    REQUIRE(test::pass_ran(a.result, "instance_cull"));
    REQUIRE(!test::pass_ran(b.result, "instance_cull"));
    CHECK(test::pass_reason(b.result, "instance_cull").find("fewer than kGpuCullThreshold (4096)") != std::string::npos);
    REQUIRE(test::pass_ran(a.result, "shadow"));
    REQUIRE(test::pass_ran(a.result, "punctual_shadow"));
    check_same_lit_frame(a, b);
    test::require_no_messages(*device, "GPU-culled against CPU-culled views");
}

TEST_CASE("GPU culling draws runs of batches that share their state as one multi-draw and keeps the CPU-culled image", "[culling]") {
    auto device = test::make_device(test::backend_under_test());
    if (!renderer::gpu_cull_supported(device->info()))
        return test::skip("DeviceInfo::indirect_first_instance is false: the renderer culls on the CPU here");
    // Seven box meshes (one batch each) of three materials in the order 0 1 2 0 1 2 0, the grid's
    // instances dealt to them in turn: the shadow passes (no material group) and, where the
    // materials are bindless, every pass draw the seven batches' records as one call per view;
    // with per-material groups the forward pass draws one call per batch. A run that counted its
    // records wrong would drop or repeat boxes.
    scene::Scene s = lit_grid(20);
    s.materials.push_back(material(glm::vec3(0.9f, 0.3f, 0.2f), 0.0f, 0.4f));
    s.materials.push_back(material(glm::vec3(0.2f, 0.4f, 0.9f), 1.0f, 0.3f));
    const int floor_mesh = s.instances.back().mesh;
    const int first = int(s.meshes.size());
    const int extra_material = int(s.materials.size()) - 2;
    for (int k = 0; k < 7; ++k) {
        scene::Primitive box = scene::make_box(glm::vec3(0.5f));
        box.material = k % 3 == 0 ? 0 : extra_material + k % 3 - 1;
        s.meshes.push_back({"box " + std::to_string(k), {box}});
    }
    int n = 0;
    for (auto& inst : s.instances)
        if (inst.mesh != floor_mesh) inst.mesh = first + n++ % 7;
    scene::compute_bounds(s);
    const test::Frame a = test::render_frame(*device, s, small_settings(renderer::GpuCulling::Gpu), 96, 64);
    const test::Frame b = test::render_frame(*device, s, small_settings(renderer::GpuCulling::Cpu), 96, 64);
    REQUIRE(test::pass_ran(a.result, "instance_cull"));
    REQUIRE(!test::pass_ran(b.result, "instance_cull"));
    REQUIRE(test::pass_ran(a.result, "shadow"));
    REQUIRE(test::pass_ran(a.result, "punctual_shadow"));
    check_same_lit_frame(a, b);
    test::require_no_messages(*device, "GPU-culled runs of batches against CPU-culled views");
}

TEST_CASE("a view with more visible instances than slots draws exactly as many as there are slots", "[culling]") {
    auto device = test::make_device(test::backend_under_test());
    if (!renderer::gpu_cull_supported(device->info()))
        return test::skip("DeviceInfo::indirect_first_instance is false: the renderer culls on the CPU here");
    // 8 x 8 boxes 2 apart under an orthographic camera over [-8, 8]^2 at 4 pixels per unit: box
    // (i, j) covers the pixels around (8 i + 4, 8 j + 4) alone. No light: one view.
    scene::Scene s;
    s.name = "clamp grid";
    s.materials.push_back(material(glm::vec3(0.7f), 0.0f, 0.6f));
    scene::Primitive box = scene::make_box(glm::vec3(0.5f));
    box.material = 0;
    s.meshes.push_back({"box", {box}});
    for (int z = 0; z < 8; ++z)
        for (int x = 0; x < 8; ++x)
            s.instances.push_back({0, glm::translate(glm::mat4(1.0f), glm::vec3(x * 2.0f - 7.0f, 0.0f, z * 2.0f - 7.0f))});
    scene::compute_bounds(s);
    s.cameras.push_back(top_down_ortho(8.0f));
    renderer::RenderSettings settings = small_settings(renderer::GpuCulling::Gpu);
    settings.ambient = glm::vec3(0.5f);
    const auto drawn = [&](uint32_t slots) {
        renderer::Renderer r(*device);
        renderer::TestAccess::set_gpu_cull_capacity(r, slots);
        r.set_scene(s);
        auto out = device->create_texture(
            {.format = rhi::Format::RGBA8_SRGB, .width = 64, .height = 64, .usage = rhi::kTextureRenderTarget, .name = "output"});
        const renderer::CameraView view = test::scene_camera(s, 64, 64);
        renderer::FrameResult f;
        for (int frame = 0; frame < 3; ++frame) f = r.render(view, settings, *out, frame == 2);  // the counters alternate
        r.complete(f);
        REQUIRE(test::pass_ran(f, "instance_cull"));
        const auto counts = r.gpu_cull_counts();
        REQUIRE(counts.size() == 1);
        CHECK(counts[0].first == "camera");
        CHECK(counts[0].second == 64);  // visible, before the clamp
        REQUIRE(f.pixels.size() == 64 * 64 * 4);
        uint32_t boxes = 0;
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i) boxes += uint8_t(f.pixels[((8 * j + 4) * 64 + 8 * i + 4) * 4]) > 100 ? 1 : 0;
        return boxes;
    };
    CHECK(drawn(0) == 64);  // one slot per instance: every box
    CHECK(drawn(40) == 40);
    test::require_no_messages(*device, "GPU culling clamp, end to end");
}

TEST_CASE("sub-pixel culling drops the instances that cover no sample at the device's snapping, and the image stays the same",
          "[culling]") {
    auto device = test::make_device(test::backend_under_test());
    const scene::Scene s = sub_pixel_grid();
    // One renderer for every frame (the pipelines are made once): unculled, culled on the CPU
    // and, where the device can, on the GPU.
    renderer::Renderer r(*device);
    r.set_scene(s);
    auto out = device->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = 32, .height = 32, .usage = rhi::kTextureRenderTarget, .name = "output"});
    struct Shot {
        test::Image ldr, hdr;
        renderer::FrameResult result;
        std::vector<std::pair<std::string, uint32_t>> counts;
    };
    const auto shot = [&](renderer::GpuCulling culling, bool cull) {
        renderer::RenderSettings settings = small_settings(culling);
        settings.cull_views = cull;
        settings.ambient = glm::vec3(0.3f);
        Shot o;
        o.result = r.render(test::scene_camera(s, 32, 32), settings, *out);
        o.ldr = test::read_image(*device, *out);
        REQUIRE(r.hdr());
        o.hdr = test::read_image(*device, *r.hdr());
        o.counts = r.gpu_cull_counts();
        return o;
    };
    const Shot all = shot(renderer::GpuCulling::Cpu, false), cpu = shot(renderer::GpuCulling::Cpu, true);
    REQUIRE(test::pass_ran(all.result, "punctual_shadow"));
    // The quads that cover a centre and the points show, one pixel each.
    uint32_t red = 0, green = 0;
    for (uint32_t y = 0; y < 32; ++y)
        for (uint32_t x = 0; x < 32; ++x) {
            const float cr = all.hdr.channel(x, y, 0), cg = all.hdr.channel(x, y, 1);
            red += cr > 2.0f * cg && cr > 0.05f ? 1 : 0;
            green += cg > 2.0f * cr && cg > 0.05f ? 1 : 0;
        }
    CHECK(red >= 256);
    CHECK(red <= 512);
    CHECK(green == 16);
    CHECK(cpu.hdr.bytes == all.hdr.bytes);
    CHECK(cpu.ldr.bytes == all.ldr.bytes);
    if (!renderer::gpu_cull_supported(device->info()))
        return test::skip("DeviceInfo::indirect_first_instance is false: the CPU-culled image checked, the GPU path not here");
    const Shot gpu = shot(renderer::GpuCulling::Gpu, true);
    CHECK(gpu.hdr.bytes == all.hdr.bytes);
    CHECK(gpu.ldr.bytes == all.ldr.bytes);
    // The camera keeps the floor, the 256 quads over centres, the 16 points (never tested for
    // samples) and, where a vertex may snap 0.03 pixel or more (2^-bits >= 0.03: 4 or 5 bits),
    // the 256 quads beside a centre.
    const uint32_t bits = device->info().subpixel_bits;
    INFO("subpixel bits " << bits);
    CHECK(bits >= 4);  // the least Vulkan and GL allow
    REQUIRE(!gpu.counts.empty());
    CHECK(gpu.counts[0].first == "camera");
    CHECK(gpu.counts[0].second == 1 + 256 + 16 + (std::ldexp(1.0, -int(bits)) >= 0.03 ? 256 : 0));
    // Every face of the light culled (none sees all 1041 instances).
    REQUIRE(gpu.counts.size() == 7);
    for (size_t v = 1; v < 7; ++v) CHECK(gpu.counts[v].second < 1041);
    test::require_no_messages(*device, "sub-pixel culling");
}
