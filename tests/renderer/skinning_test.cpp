// Skinned geometry through the renderer on every backend (issue 17): a two-joint cylinder bent
// at its elbow renders with parity, its posed vertices on the GPU equal the glTF skinning
// equation evaluated here in double precision, and Renderer::update_pose gives the image a
// fresh set_scene of the same pose gives.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "render_scene.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/animation.h"
#include "hm/scene/builtin_scenes.h"

using namespace hm;
using test::Image;

namespace {

constexpr uint32_t kW = 128, kH = 96;
constexpr uint32_t kRings = 16, kSegments = 16;

// make_skinned_scene's documented weights: joint 1's weight along the tube is 0 below y = 0.75,
// 1 above y = 1.25, linear between (the tube runs from y = 0 to 2, the elbow at y = 1).
double elbow_weight(double y) { return std::clamp((y - 0.75) / 0.5, 0.0, 1.0); }

// The built-in skinned scene with one tube (node 0 the mesh node, 1 the root joint at the
// origin, 2 the elbow), the elbow bent by `bend` radians about +Z. The mesh node is moved to
// x = 5, which must not move the skinned tube (glTF: joints place it).
scene::Scene bent_cylinder(float bend) {
    scene::Scene s = scene::make_skinned_scene(1, kRings, kSegments);
    s.nodes[0].translation = {5.0f, 0.0f, 0.0f};
    s.nodes[2].rotation = glm::angleAxis(bend, glm::vec3(0.0f, 0.0f, 1.0f));
    scene::evaluate(s, -1, 0.0f);
    scene::deform_instances(s);
    return s;
}

// The glTF skinning equation in double precision: sum of w_j * world(joint j) * inverse_bind_j.
glm::dvec3 reference_position(glm::dvec3 rest, double bend) {
    const glm::dmat4 elbow = glm::translate(glm::dmat4(1.0), glm::dvec3(0, 1, 0)) * glm::rotate(glm::dmat4(1.0), bend, glm::dvec3(0, 0, 1));
    const glm::dmat4 joint1 = elbow * glm::translate(glm::dmat4(1.0), glm::dvec3(0, -1, 0));
    const double w1 = elbow_weight(rest.y);
    return glm::dvec3(((1.0 - w1) * glm::dmat4(1.0) + w1 * joint1) * glm::dvec4(rest, 1.0));
}

renderer::RenderSettings small_settings() {
    renderer::RenderSettings s;
    s.shadow.resolution = 256;
    s.shadow.cascades = 1;
    s.ao.enabled = false;
    s.contact.enabled = false;
    return s;
}

// The pixel a world point lands on through `cam` (the renderer's projection flips Y, so NDC -1
// is the top row).
glm::ivec2 pixel_of(const renderer::CameraView& cam, glm::dvec3 p) {
    const glm::vec4 clip = cam.projection * cam.view * glm::vec4(glm::vec3(p), 1.0f);
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    return {int((ndc.x * 0.5f + 0.5f) * kW), int((ndc.y * 0.5f + 0.5f) * kH)};
}

float luminance(const Image& img, glm::ivec2 px) {
    return img.channel(uint32_t(px.x), uint32_t(px.y), 0) + img.channel(uint32_t(px.x), uint32_t(px.y), 1) +
           img.channel(uint32_t(px.x), uint32_t(px.y), 2);
}

}  // namespace

TEST_CASE("a bent two-joint skinned cylinder renders with parity, its arm where the skinning equation puts it", "[renderer][skin]") {
    const float bend = glm::radians(70.0f);
    const scene::Scene s = bent_cylinder(bend);
    test::Frame frame;
    test::render_parity("skinned-cylinder", [&](rhi::Device& d) {
        frame = test::render_frame(d, s, small_settings(), kW, kH);
        return frame.ldr;
    });
    // Truth from the equation, not from the code under test: a point on the upper arm's axis
    // (covered by the tube from any side view) is lit; where the unbent tip would be is not
    // the tube (the ground or the background lie there, both far darker than the lit tube).
    const glm::ivec2 arm = pixel_of(frame.camera, reference_position({0, 1.8, 0}, bend));
    const glm::ivec2 unbent = pixel_of(frame.camera, {0, 1.9, 0});
    INFO("arm pixel " << arm.x << "," << arm.y << "  unbent-tip pixel " << unbent.x << "," << unbent.y);
    REQUIRE(arm.x >= 0);
    REQUIRE(arm.x < int(kW));
    REQUIRE(arm.y >= 0);
    REQUIRE(arm.y < int(kH));
    // The tube's red dominates where it is drawn.
    CHECK(frame.ldr.channel(uint32_t(arm.x), uint32_t(arm.y), 0) > 1.5f * frame.ldr.channel(uint32_t(arm.x), uint32_t(arm.y), 2));
    CHECK(frame.ldr.channel(uint32_t(unbent.x), uint32_t(unbent.y), 0) <
          1.2f * frame.ldr.channel(uint32_t(unbent.x), uint32_t(unbent.y), 2) + 0.02f);
    CHECK(luminance(frame.ldr, arm) > 0.0f);
}

TEST_CASE("posed vertices on the GPU equal the skinning equation in double precision, and update_pose equals a fresh upload",
          "[renderer][skin]") {
    auto device = test::make_device(test::backend_under_test());
    renderer::Renderer r(*device);
    const scene::Scene rest = bent_cylinder(0.0f);
    const float bend = glm::radians(45.0f);
    const scene::Scene bent = bent_cylinder(bend);
    r.set_scene(rest);
    r.update_pose(bent);
    // The vertex buffer holds the meshes in order: the rest tube (0), the ground (1), then the
    // posed tube (2) that the skinned instance draws.
    const auto bytes = device->read_buffer(r.gpu_scene()->vertex_buffer());
    std::vector<scene::Vertex> gpu(bytes.size() / sizeof(scene::Vertex));
    std::memcpy(gpu.data(), bytes.data(), gpu.size() * sizeof(scene::Vertex));
    const auto& rest_tube = rest.meshes[0].primitives[0].vertices;
    const size_t posed_first = rest_tube.size() + rest.meshes[1].primitives[0].vertices.size();
    REQUIRE(gpu.size() >= posed_first + rest_tube.size());
    double worst = 0.0;
    for (size_t v = 0; v < rest_tube.size(); ++v) {
        worst = std::max(worst, glm::length(glm::dvec3(gpu[posed_first + v].position) - reference_position(rest_tube[v].position, bend)));
    }
    INFO("largest distance from the double-precision reference " << worst);
    CHECK(worst < 1e-5);
    // The renderer's scene follows the pose: the skinned instance draws its posed mesh with the
    // identity (the mesh node's x = 5 never applies), whose bounds reach the bent tip.
    const scene::Instance& tube = r.scene()->instances[0];
    CHECK(tube.world == glm::mat4(1.0f));
    CHECK(double(r.scene()->meshes[size_t(tube.mesh)].primitives[0].bounds_min.x) < reference_position({0, 2, 0}, bend).x + 1e-5);
    test::require_no_messages(*device, "update_pose");

    // The same pose through update_pose and through set_scene: the same image, bit for bit.
    const auto cam = test::scene_camera(bent, kW, kH);
    const Image fresh = test::render_frame(*device, bent, cam, small_settings(), kW, kH).ldr;
    auto target = device->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = "pose target"});
    r.update_pose(rest);
    r.update_pose(bent);
    r.render(cam, small_settings(), *target);
    const Image updated = test::read_image(*device, *target);
    CHECK(test::compare(fresh, updated).differing_pixels == 0);

    // Another scene is no pose of this one: a clear error, and the uploaded pose stays.
    scene::Scene other = scene::make_skinned_scene(2, kRings, kSegments);
    scene::deform_instances(other);
    CHECK_THROWS_WITH(r.update_pose(other), Catch::Matchers::Contains("not a pose of the same scene"));
    CHECK(r.scene()->instances.size() == bent.instances.size());
}

// ---- GPU skinning and morph targets (renderer/passes/skinning_pass.h) ---------------------------
namespace {

// Two skinned tubes bent by their own angles and a third, unskinned instance of the same mesh
// (morph only), each with its own weight of one morph target that moves positions, normals and
// tangents. Eight influences per vertex: each joint's weight is split between JOINTS_0 and
// JOINTS_1 (half each), so the blend is still elbow_weight's.
struct Pose {
    float bend[2];
    float weight[3];
};

scene::Scene gpu_test_scene(const Pose& pose) {
    scene::Scene s = scene::make_skinned_scene(2, kRings, kSegments);
    scene::Primitive& p = s.meshes[0].primitives[0];
    scene::MorphTarget target;
    for (size_t v = 0; v < p.vertices.size(); ++v) {
        scene::Vertex& x = p.vertices[v];
        x.tangent = glm::vec4(-x.normal.z, 0.0f, x.normal.x, 1.0f);  // around the ring
        const float w1 = p.weights0[v][1];
        p.weights0[v] = {0.5f * (1.0f - w1), 0.5f * w1, 0.0f, 0.0f};
        p.joints1.push_back({1, 0, 0, 0});
        p.weights1.push_back({0.5f * w1, 0.5f * (1.0f - w1), 0.0f, 0.0f});
        target.position.push_back({0.08f * x.normal.x, 0.05f * x.position.y, 0.08f * x.normal.z});
        target.normal.push_back({0.0f, 0.3f, 0.0f});
        target.tangent.push_back({0.0f, 0.2f, 0.1f});
    }
    p.targets = {target};
    s.meshes[0].weights = {0.0f};
    for (int i = 0; i < 2; ++i) {
        s.nodes[size_t(3 * i)].weights = {pose.weight[i]};
        s.nodes[size_t(3 * i + 2)].rotation = glm::angleAxis(pose.bend[i], glm::vec3(0.0f, 0.0f, 1.0f));
    }
    s.instances.push_back(scene::Instance{0, glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 0.0f, 1.5f)), -1, -1, {pose.weight[2]}});
    scene::evaluate(s, -1, 0.0f);
    scene::compute_deformed_bounds(s);
    return s;
}

struct RefVertex {
    glm::dvec3 position, normal, tangent;
};

// Morph target, then the glTF skinning equation, in double precision (skinned instances:
// world space; the unskinned one: object space, its world applies in the vertex shader).
RefVertex reference_vertex(const scene::Scene& rest, size_t v, double weight, const glm::dvec3* root, double bend) {
    const scene::Primitive& p = rest.meshes[0].primitives[0];
    const scene::MorphTarget& t = p.targets[0];
    const scene::Vertex& x = p.vertices[v];
    glm::dvec3 pos = glm::dvec3(x.position) + weight * glm::dvec3(t.position[v]);
    glm::dvec3 n = glm::dvec3(x.normal) + weight * glm::dvec3(t.normal[v]);
    glm::dvec3 tan = glm::dvec3(glm::vec3(x.tangent)) + weight * glm::dvec3(t.tangent[v]);
    if (root) {
        const glm::dmat4 bent = glm::translate(glm::dmat4(1.0), glm::dvec3(0, 1, 0)) *
                                glm::rotate(glm::dmat4(1.0), bend, glm::dvec3(0, 0, 1)) *
                                glm::translate(glm::dmat4(1.0), glm::dvec3(0, -1, 0));
        const double w1 = elbow_weight(double(x.position.y));
        const glm::dmat4 m = glm::translate(glm::dmat4(1.0), *root) * ((1.0 - w1) * glm::dmat4(1.0) + w1 * bent);
        pos = glm::dvec3(m * glm::dvec4(pos, 1.0));
        const glm::dmat3 linear(m);
        n = glm::transpose(glm::inverse(linear)) * n;
        tan = linear * tan;
    }
    return {pos, glm::normalize(n), glm::normalize(tan)};
}

struct VertexError {
    double position = 0, normal = 0, tangent = 0;
    double unmorphed = 1e30;  // the smallest error a pose without the morph target would have
};

// The posed ranges of the vertex buffer against reference_vertex, for every deformed instance.
VertexError posed_vertex_error(rhi::Device& device, const renderer::Renderer& r, const scene::Scene& rest, const Pose& pose) {
    const auto bytes = device.read_buffer(r.gpu_scene()->vertex_buffer());
    std::vector<scene::Vertex> gpu(bytes.size() / sizeof(scene::Vertex));
    std::memcpy(gpu.data(), bytes.data(), gpu.size() * sizeof(scene::Vertex));
    const renderer::GpuDeformation* d = r.gpu_scene()->deformation();
    REQUIRE(d);
    REQUIRE(d->jobs().size() == 3);
    VertexError e;
    double unmorphed = 0.0;
    for (const auto& job : d->jobs()) {
        REQUIRE(job.dst_vertex + job.vertex_count <= gpu.size());
        const bool skinned = job.instance < 2;
        const glm::dvec3 root = skinned ? glm::dvec3(rest.nodes[size_t(3 * job.instance + 1)].translation) : glm::dvec3(0.0);
        const double bend = skinned ? double(pose.bend[job.instance]) : 0.0;
        // Instances: the two tubes, the ground (not deformed), the morph-only tube.
        const double weight = pose.weight[skinned ? job.instance : 2];
        for (size_t v = 0; v < job.vertex_count; ++v) {
            const scene::Vertex& g = gpu[job.dst_vertex + v];
            const RefVertex ref = reference_vertex(rest, v, weight, skinned ? &root : nullptr, bend);
            e.position = std::max(e.position, glm::length(glm::dvec3(g.position) - ref.position));
            e.normal = std::max(e.normal, glm::length(glm::dvec3(g.normal) - ref.normal));
            e.tangent = std::max(e.tangent, glm::length(glm::dvec3(glm::vec3(g.tangent)) - ref.tangent));
            CHECK(g.tangent.w == 1.0f);
            const RefVertex flat = reference_vertex(rest, v, 0.0, skinned ? &root : nullptr, bend);
            unmorphed = std::max(unmorphed, glm::length(glm::dvec3(g.position) - flat.position));
        }
    }
    e.unmorphed = unmorphed;
    return e;
}

}  // namespace

// Bounds: float32 steps are 6e-8 relative; a posed value is about twenty dependent operations
// on numbers of magnitude <= 4 (positions) or 1 (frames, through a 3x3 inverse whose condition
// number stays below 3 for these blends), so the float result lies within 1e-5 of the double
// one. Forgetting the morph target (weights 0.7, -0.4, 0.5 of deltas up to 0.1) misses by far more.
TEST_CASE("GPU skinning and morph targets: the posed vertex buffer equals the equations in double precision", "[renderer][skin]") {
    auto device = test::make_device(test::backend_under_test());
    renderer::Renderer r(*device);
    const Pose a{{glm::radians(45.0f), glm::radians(-30.0f)}, {0.7f, -0.4f, 0.5f}};
    const Pose b{{glm::radians(80.0f), glm::radians(20.0f)}, {-0.3f, 1.0f, 0.0f}};
    const scene::Scene sa = gpu_test_scene(a), sb = gpu_test_scene(b);
    r.set_scene(sa);
    auto target = device->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = 32, .height = 24, .usage = rhi::kTextureRenderTarget, .name = "skin target"});
    const auto cam = test::scene_camera(sa, 32, 24);
    renderer::RenderSettings settings = small_settings();
    settings.shadow.enabled = false;
    const renderer::FrameResult first = r.render(cam, settings, *target);
    CHECK(test::pass_ran(first, "skinning"));
    VertexError e = posed_vertex_error(*device, r, sa, a);
    INFO("pose a: position " << e.position << ", normal " << e.normal << ", tangent " << e.tangent << ", without the morph "
                             << e.unmorphed);
    CHECK(e.position < 1e-5);
    CHECK(e.normal < 1e-5);
    CHECK(e.tangent < 1e-5);
    CHECK(e.unmorphed > 1e-2);

    // The same pose again: the buffer holds it, the pass does not run.
    const renderer::FrameResult again = r.render(cam, settings, *target);
    CHECK_FALSE(test::pass_ran(again, "skinning"));
    CHECK_THAT(test::pass_reason(again, "skinning"), Catch::Matchers::Contains("already holds this pose"));

    // A new pose through update_pose (evaluated, not deformed): only joints and weights change.
    r.update_pose(sb);
    CHECK(test::pass_ran(r.render(cam, settings, *target), "skinning"));
    e = posed_vertex_error(*device, r, sa, b);
    INFO("pose b: position " << e.position << ", normal " << e.normal << ", tangent " << e.tangent);
    CHECK(e.position < 1e-5);
    CHECK(e.normal < 1e-5);
    CHECK(e.tangent < 1e-5);

    // The CPU path poses the same buffer ranges to the same equations.
    settings.skinning = renderer::Skinning::Cpu;
    const renderer::FrameResult cpu = r.render(cam, settings, *target);
    CHECK_FALSE(test::pass_ran(cpu, "skinning"));
    CHECK_THAT(test::pass_reason(cpu, "skinning"), Catch::Matchers::Contains("skinning = cpu"));
    e = posed_vertex_error(*device, r, sa, b);
    INFO("pose b on the CPU: position " << e.position << ", normal " << e.normal << ", tangent " << e.tangent);
    CHECK(e.position < 1e-5);
    CHECK(e.normal < 1e-5);
    CHECK(e.tangent < 1e-5);
    test::require_no_messages(*device, "GPU skinning");
}

// The truth of this image is the CPU-skinned render of the same scene (whose vertices the test
// above checks against the equations) and the other device: no stored picture.
TEST_CASE("a GPU-skinned and morphed render equals the CPU-skinned one under the parity rule", "[renderer][skin]") {
    const scene::Scene s = gpu_test_scene({{glm::radians(60.0f), glm::radians(-40.0f)}, {0.8f, -0.5f, 0.6f}});
    renderer::RenderSettings gpu = small_settings(), cpu = small_settings();
    cpu.skinning = renderer::Skinning::Cpu;
    test::Frame gpu_frame;
    const Image gpu_image = test::render_parity(
        "gpu-skinned-morphed",
        [&](rhi::Device& d) {
            gpu_frame = test::render_frame(d, s, gpu, kW, kH);
            return gpu_frame.ldr;
        },
        0.0f, {}, test::StoredReference::None);
    CHECK(test::pass_ran(gpu_frame.result, "skinning"));
    auto device = test::make_device(test::backend_under_test());
    const test::Frame cpu_frame = test::render_frame(*device, s, cpu, kW, kH);
    CHECK_FALSE(test::pass_ran(cpu_frame.result, "skinning"));
    const auto c = test::compare(gpu_image, cpu_frame.ldr, 5.0f / 255.0f);
    INFO(c.summary());
    CHECK(c.fraction() <= 0.001);
    // Not the rest pose: the posed tubes moved pixels.
    const test::Frame rest = test::render_frame(*device, scene::make_skinned_scene(2, kRings, kSegments), gpu, kW, kH);
    CHECK(test::compare(gpu_image, rest.ldr, 5.0f / 255.0f).fraction() > 0.01);
    test::require_no_messages(*device, "CPU-skinned render");
}

TEST_CASE("a static scene creates nothing of the skinning pass", "[renderer][skin]") {
    auto device = test::make_device(test::backend_under_test());
    // Skinned and posed on the CPU before upload: a static scene to the renderer.
    const scene::Scene posed = bent_cylinder(0.5f);
    renderer::Renderer r(*device);
    r.set_scene(posed);
    CHECK(r.gpu_scene()->deformation() == nullptr);
    CHECK((r.gpu_scene()->vertex_buffer().desc().usage & rhi::kBufferStorage) == 0u);
    auto target = device->create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = 32, .height = 24, .usage = rhi::kTextureRenderTarget, .name = "static target"});
    const auto f = r.render(test::scene_camera(posed, 32, 24), small_settings(), *target);
    CHECK_FALSE(test::pass_ran(f, "skinning"));
    CHECK_THAT(test::pass_reason(f, "skinning"), Catch::Matchers::Contains("no skinned or morphed instances"));
    // A skinned scene under skinning = cpu allocates nothing of the GPU path either.
    const scene::Scene skinned = gpu_test_scene({{0.3f, 0.2f}, {0.5f, 0.5f, 0.5f}});
    r.set_scene(skinned);
    renderer::RenderSettings cpu = small_settings();
    cpu.skinning = renderer::Skinning::Cpu;
    r.render(test::scene_camera(skinned, 32, 24), cpu, *target);
    REQUIRE(r.gpu_scene()->deformation());
    CHECK_FALSE(r.gpu_scene()->deformation()->has_gpu_buffers());
    CHECK(r.gpu_scene()->deformation()->gpu_bytes() == 0);
    test::require_no_messages(*device, "static scene");
}
