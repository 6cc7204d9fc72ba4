// Lights on animated nodes (issue 17): Renderer::update_pose moves a spot light and turns a
// directional light as evaluate() poses their nodes, and the frame equals a fresh upload of the
// same pose bit for bit; the lit spot lands where the node's transform puts it.
#include <catch2/catch.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "render_scene.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/animation.h"
#include "hm/scene/geometry.h"

using namespace hm;
using test::Image;

namespace {

constexpr uint32_t kW = 96, kH = 96;

// A 10 x 10 grey ground seen from above; node 0 holds a spot light pointing down from height 3
// at (x, 3, 0), node 1 a dim directional light turned by `sun` radians about +X from straight
// down. Both are placed by their nodes (PunctualLight::node, DirectionalLight::node).
scene::Scene rig(float x, float sun) {
    scene::Scene s;
    s.name = "light rig";
    scene::Mesh ground;
    ground.primitives.push_back(scene::make_plane({10.0f, 10.0f}, 8));
    ground.primitives[0].material = 0;
    s.meshes.push_back(ground);
    s.materials.push_back(
        scene::Material{.name = "grey", .base_color_factor = glm::vec4(0.5f, 0.5f, 0.5f, 1.0f), .metallic = 0.0f, .roughness = 1.0f});
    s.instances.push_back(scene::Instance{.mesh = 0});
    s.nodes.resize(2);
    s.nodes[0].translation = {x, 3.0f, 0.0f};
    s.nodes[0].rotation = glm::angleAxis(glm::radians(-90.0f), glm::vec3(1, 0, 0));  // -Z turned to -Y
    s.nodes[1].rotation = glm::angleAxis(glm::radians(-90.0f) + sun, glm::vec3(1, 0, 0));
    s.punctual_lights.push_back(scene::PunctualLight{
        .name = "spot", .type = scene::PunctualLightType::Spot, .intensity = 40.0f, .inner_cone = 0.2f, .outer_cone = 0.3f, .node = 0});
    s.directional_lights.push_back(scene::DirectionalLight{.intensity = 0.2f, .casts_shadows = false, .node = 1});
    scene::evaluate(s, -1, 0.0f);  // places the lights from their nodes
    scene::compute_bounds(s);
    return s;
}

renderer::RenderSettings settings() {
    renderer::RenderSettings s;
    s.shadow.enabled = false;
    s.ao.enabled = false;
    s.contact.enabled = false;
    return s;
}

renderer::CameraView top_camera() {
    renderer::CameraView c;
    c.position = {0.0f, 12.0f, 0.001f};
    c.view = glm::lookAt(c.position, glm::vec3(0.0f), glm::vec3(0, 0, -1));
    c.yfov = glm::radians(45.0f);
    c.projection = renderer::perspective_reverse_z(c.yfov, 1.0f, c.znear, c.zfar);
    return c;
}

// Brightest column of the middle row: where the spot's cone is centred.
uint32_t brightest_column(const Image& img) {
    uint32_t best = 0;
    float value = -1.0f;
    for (uint32_t x = 0; x < kW; ++x)
        if (img.channel(x, kH / 2, 0) > value) value = img.channel(x, kH / 2, 0), best = x;
    return best;
}

// The frame of a renderer given `rest` and then posed to `moved` with update_pose (what the tests
// compare with a fresh render of `moved`); `what` names the case in the no-messages check.
Image render_posed(rhi::Device& device, renderer::Renderer& r, const scene::Scene& rest, const scene::Scene& moved,
                   const renderer::CameraView& cam, const char* target_name, const char* what) {
    r.set_scene(rest);
    r.update_pose(moved);
    auto target = device.create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = kW, .height = kH, .usage = rhi::kTextureRenderTarget, .name = target_name});
    r.render(cam, settings(), *target);
    const Image updated = test::read_image(device, *target);
    test::require_no_messages(device, what);
    return updated;
}

}  // namespace

TEST_CASE("lights on animated nodes: update_pose moves and turns them, equal to a fresh upload of the pose", "[renderer][animation]") {
    const scene::Scene rest = rig(-2.0f, 0.0f);
    const scene::Scene moved = rig(2.0f, 0.6f);
    REQUIRE(moved.punctual_lights[0].position.x == Approx(2.0f));
    REQUIRE(moved.punctual_lights[0].direction.y == Approx(-1.0f).margin(1e-6));
    auto device = test::make_device(test::backend_under_test());
    const auto cam = top_camera();
    const test::Frame at_rest = test::render_frame(*device, rest, cam, settings(), kW, kH);
    const test::Frame fresh = test::render_frame(*device, moved, cam, settings(), kW, kH);
    REQUIRE(!fresh.hdr.bytes.empty());

    renderer::Renderer r(*device);
    const Image updated = render_posed(*device, r, rest, moved, cam, "rig target", "update_pose with lights");
    CHECK(test::compare(fresh.ldr, updated).differing_pixels == 0);
    CHECK(r.scene()->punctual_lights[0].position.x == Approx(2.0f));
    // The truth from the transforms: the camera looks straight down from (0, 12, 0) with a 45
    // degree field, so x = +-2 on the ground is at column 48 +- 2 / (12 tan 22.5) * 48.
    const double half = 12.0 * std::tan(glm::radians(22.5));
    auto column = [&](double x) { return int(std::lround((x / half * 0.5 + 0.5) * kW)); };
    // (The HDR target: the tonemapped spot may saturate.)
    INFO("rest spot column " << brightest_column(at_rest.hdr) << ", moved " << brightest_column(fresh.hdr) << "; expected " << column(-2.0)
                             << " and " << column(2.0));
    CHECK(std::abs(int(brightest_column(at_rest.hdr)) - column(-2.0)) <= 2);
    CHECK(std::abs(int(brightest_column(fresh.hdr)) - column(2.0)) <= 2);
    // The turned sun lights the ground by cos(0.6) of the straight-down sun: away from the spot
    // (a corner), the moved frame is darker.
    const double ratio = fresh.hdr.channel(2, 2, 0) / at_rest.hdr.channel(2, 2, 0);
    INFO("corner ratio " << ratio);
    CHECK(ratio == Approx(std::cos(0.6)).epsilon(0.02));
}

// KHR_animation_pointer (issue 32): a pose that changes a material factor and a light's
// intensity reaches the GPU through update_pose (the material and light buffers are rewritten),
// equal to a fresh upload of the same pose; only the animated channel of the albedo changes.
TEST_CASE("animation pointers: update_pose rewrites material factors and light intensities, equal to a fresh upload",
          "[renderer][animation]") {
    scene::Scene rest = rig(-2.0f, 0.0f);
    rest.punctual_lights[0].gltf_light = 0;
    scene::Animation a;
    a.samplers.push_back({.input = {0.0f, 1.0f}, .output = {0.5f, 0.5f, 0.5f, 1.0f, 0.5f, 0.125f, 0.5f, 1.0f}, .components = 4});
    a.samplers.push_back({.input = {0.0f, 1.0f}, .output = {40.0f, 80.0f}, .components = 1});
    a.channels.push_back({.sampler = 0,
                          .path = scene::AnimationPath::Pointer,
                          .pointer = {.property = scene::PointerProperty::MaterialBaseColorFactor,
                                      .index = 0,
                                      .pointer = "/materials/0/pbrMetallicRoughness/baseColorFactor",
                                      .rest = {0.5f, 0.5f, 0.5f, 1.0f}}});
    a.channels.push_back({.sampler = 1,
                          .path = scene::AnimationPath::Pointer,
                          .pointer = {.property = scene::PointerProperty::LightIntensity,
                                      .index = 0,
                                      .pointer = "/extensions/KHR_lights_punctual/lights/0/intensity",
                                      .rest = {40.0f}}});
    a.end = 1.0f;
    rest.animations.push_back(a);
    scene::Scene moved = rest;
    scene::evaluate(moved, 0, 1.0f);
    REQUIRE(moved.materials[0].base_color_factor == glm::vec4(0.5f, 0.125f, 0.5f, 1.0f));
    REQUIRE(moved.punctual_lights[0].intensity == 80.0f);
    // The directional light alone (the spot off) shows the albedo: only green changes.
    scene::Scene rest_sun = rest, moved_sun = moved;
    rest_sun.punctual_lights[0].intensity = moved_sun.punctual_lights[0].intensity = 0.0f;

    auto device = test::make_device(test::backend_under_test());
    const auto cam = top_camera();
    const test::Frame fresh = test::render_frame(*device, moved, cam, settings(), kW, kH);
    const test::Frame sun_rest = test::render_frame(*device, rest_sun, cam, settings(), kW, kH);
    const test::Frame sun_moved = test::render_frame(*device, moved_sun, cam, settings(), kW, kH);
    REQUIRE(!fresh.hdr.bytes.empty());
    renderer::Renderer r(*device);
    const Image updated = render_posed(*device, r, rest, moved, cam, "pointer target", "update_pose with animation pointers");
    CHECK(test::compare(fresh.ldr, updated).differing_pixels == 0);
    CHECK(r.scene()->materials[0].base_color_factor.g == 0.125f);
    // Red and blue albedo are the same in both poses: those channels are equal wherever lit; the
    // green diffuse term is a quarter (a non-metal's specular does not depend on the albedo, so
    // green falls by less than 4x but must fall).
    const uint32_t x = 8, y = 8;
    CHECK(sun_moved.hdr.channel(x, y, 0) == sun_rest.hdr.channel(x, y, 0));
    CHECK(sun_moved.hdr.channel(x, y, 2) == sun_rest.hdr.channel(x, y, 2));
    CHECK(sun_moved.hdr.channel(x, y, 1) < 0.75f * sun_rest.hdr.channel(x, y, 1));
    CHECK(sun_moved.hdr.channel(x, y, 1) > 0.25f * sun_rest.hdr.channel(x, y, 1));
}

// KHR_animation_pointer on a KHR_materials_* factor (issue 32): a clearcoat animated from 0 to 1
// (its layer on at load, as the loader turns it on) reaches the GPU through update_pose (the
// extension record buffer is rewritten), equal to a fresh upload of the pose and unlike the rest.
TEST_CASE("animation pointers: update_pose rewrites a KHR_materials factor, equal to a fresh upload",
          "[renderer][animation][material-ext]") {
    scene::Scene rest = rig(-2.0f, 0.0f);
    rest.materials[0].ext.used |= scene::MaterialExtensions::kClearcoat;
    rest.materials[0].ext.clearcoat = 0.0f;
    rest.materials[0].ext.clearcoat_roughness = 0.1f;
    scene::Animation a;
    a.samplers.push_back({.input = {0.0f, 1.0f}, .output = {0.0f, 1.0f}, .components = 1});
    a.channels.push_back({.sampler = 0,
                          .path = scene::AnimationPath::Pointer,
                          .pointer = {.property = scene::PointerProperty::MaterialExtension,
                                      .index = 0,
                                      .field = 3,  // material_fields.h: KHR_materials_clearcoat clearcoatFactor
                                      .pointer = "/materials/0/extensions/KHR_materials_clearcoat/clearcoatFactor",
                                      .rest = {0.0f}}});
    a.end = 1.0f;
    rest.animations.push_back(a);
    scene::Scene moved = rest;
    scene::evaluate(moved, 0, 1.0f);
    REQUIRE(moved.materials[0].ext.clearcoat == 1.0f);
    auto device = test::make_device(test::backend_under_test());
    const auto cam = top_camera();
    const test::Frame fresh = test::render_frame(*device, moved, cam, settings(), kW, kH);
    const test::Frame at_rest = test::render_frame(*device, rest, cam, settings(), kW, kH);
    renderer::Renderer r(*device);
    const Image updated = render_posed(*device, r, rest, moved, cam, "pointer target", "update_pose with a material extension pointer");
    CHECK(test::compare(fresh.ldr, updated).differing_pixels == 0);
    CHECK(test::compare(at_rest.ldr, updated).differing_pixels > 0);  // the coat changes the image
}
