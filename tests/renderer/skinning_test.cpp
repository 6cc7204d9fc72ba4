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
