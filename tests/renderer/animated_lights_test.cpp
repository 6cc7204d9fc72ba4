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

// A frame of the scene renderer `r` holds (after set_scene or update_pose): the output and the HDR
// target. One renderer for all of a case's frames compiles its pipelines once.
struct Shot {
    Image ldr, hdr;
};
Shot shoot(rhi::Device& device, renderer::Renderer& r, const renderer::CameraView& cam, uint32_t w = kW, uint32_t h = kH) {
    auto target = device.create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = w, .height = h, .usage = rhi::kTextureRenderTarget, .name = "shot"});
    r.render(cam, settings(), *target);
    return {test::read_image(device, *target), test::read_image(device, *r.hdr())};
}
Shot shoot_fresh(rhi::Device& device, renderer::Renderer& r, const scene::Scene& s, const renderer::CameraView& cam) {
    r.set_scene(s);
    return shoot(device, r, cam);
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

// KHR_node_visibility through KHR_animation_pointer (issue 32): a box on node 2 and a red point
// light on its child node 3, hidden from 0 s and shown from 1 s (STEP). At each time the frame
// equals the static scene with the box and light absent or present, and update_pose to the other
// time equals a fresh upload of it, in both directions (the drawn instance count grows and shrinks).
TEST_CASE("KHR_node_visibility animated: hidden and shown equal the scene without and with the node, and update_pose",
          "[renderer][animation]") {
    // The rig with the box and the light on a subtree (visible: with them, else without them).
    auto with_box = [](bool box) {
        scene::Scene s = rig(-2.0f, 0.0f);
        s.nodes.resize(4);
        s.nodes[2].translation = {1.5f, 0.5f, 0.0f};
        s.nodes[2].children = {3};
        s.nodes[3].parent = 2;
        s.nodes[3].translation = {0.0f, 1.0f, 0.0f};
        if (box) {
            scene::Mesh m;
            m.primitives.push_back(scene::make_box({0.5f, 0.5f, 0.5f}));
            m.primitives[0].material = 0;
            s.meshes.push_back(m);
            s.instances.push_back(scene::Instance{.mesh = 1, .node = 2});
            s.punctual_lights.push_back(scene::PunctualLight{.name = "lamp", .color = {1.0f, 0.0f, 0.0f}, .intensity = 6.0f, .node = 3});
        } else {
            s.meshes.push_back(scene::Mesh{});  // the same meshes (the box is loaded, never drawn)
            s.meshes[1].primitives.push_back(scene::make_box({0.5f, 0.5f, 0.5f}));
        }
        scene::evaluate(s, -1, 0.0f);
        scene::compute_bounds(s);
        return s;
    };
    scene::Scene animated = with_box(true);
    animated.nodes[2].visible = false;  // as loaded from `visible: false`, kept since it is animated
    scene::Animation a;
    a.samplers.push_back({.input = {0.0f, 1.0f}, .output = {0.0f, 1.0f}, .components = 1, .interpolation = scene::Interpolation::Step});
    a.channels.push_back({.sampler = 0, .node = 2, .path = scene::AnimationPath::Visibility});
    a.end = 1.0f;
    animated.animations.push_back(a);
    auto at = [&](float t) {
        scene::Scene s = animated;
        scene::evaluate(s, 0, t);
        scene::compute_bounds(s);
        return s;
    };
    const scene::Scene hidden = at(0.5f), shown = at(1.5f);
    REQUIRE(!hidden.instances[1].visible);
    REQUIRE(!hidden.punctual_lights[1].visible);  // a child of the hidden node
    REQUIRE(shown.instances[1].visible);
    REQUIRE(shown.punctual_lights[1].visible);
    const scene::Scene absent = with_box(false), present = with_box(true);
    REQUIRE(hidden.bounds_max == absent.bounds_max);  // the hidden box leaves the scene's bounds

    auto device = test::make_device(test::backend_under_test());
    const auto cam = top_camera();
    renderer::Renderer r(*device);
    const Shot f_absent = shoot_fresh(*device, r, absent, cam);
    const Shot f_present = shoot_fresh(*device, r, present, cam);
    const Shot f_shown = shoot_fresh(*device, r, shown, cam);
    const Shot f_hidden = shoot_fresh(*device, r, hidden, cam);
    CHECK(test::compare(f_hidden.hdr, f_absent.hdr).differing_pixels == 0);
    CHECK(test::compare(f_shown.hdr, f_present.hdr).differing_pixels == 0);
    CHECK(test::compare(f_hidden.ldr, f_shown.ldr).differing_pixels > 0);  // the box and its red light are seen
    // The renderer holds `hidden`: posed to `shown` (more instances drawn), then back.
    r.update_pose(shown);
    const Shot hide_to_show = shoot(*device, r, cam);
    CHECK(test::compare(f_shown.hdr, hide_to_show.hdr).differing_pixels == 0);
    r.update_pose(hidden);
    const Shot show_to_hide = shoot(*device, r, cam);
    CHECK(test::compare(f_hidden.hdr, show_to_hide.hdr).differing_pixels == 0);
    test::require_no_messages(*device, "showing and hiding a node");
}

// KHR_texture_transform through KHR_animation_pointer (issue 32): the ground's base-colour
// texture (4 x 4 texels, each its own colour) has its offset, rotation and scale animated LINEAR
// from (0, 0), 0, (1, 1) at 0 s to (0.5, 0), 0.6, (3, 3) at 1 s. At 0.5 s the text's lerp gives
// offset (0.25, 0), rotation 0.3, scale (2, 2): the posed frame equals the frame of a static
// material with that transform, raster and path-traced, and update_pose equals a fresh upload.
TEST_CASE("animation pointers: an animated KHR_texture_transform equals the static transform at a sample time, raster and traced",
          "[renderer][animation]") {
    scene::Scene rest = rig(-2.0f, 0.0f);
    scene::Image img;
    img.width = img.height = 4;
    img.color_space = scene::ColorSpace::Srgb;
    img.source = "texels";
    for (uint32_t i = 0; i < 16; ++i)
        img.rgba8.insert(img.rgba8.end(), {uint8_t(40 + 13 * i), uint8_t(250 - 15 * i), uint8_t(i % 2 ? 220 : 30), 255});
    rest.images.push_back(img);
    rest.samplers.push_back(
        {.mag_filter = scene::Filter::Nearest, .min_filter = scene::Filter::Nearest, .mip_filter = scene::MipFilter::None});
    rest.materials[0].base_color = {.image = 0, .sampler = 0};
    rest.materials[0].base_color_factor = glm::vec4(1.0f);
    scene::Animation a;
    a.samplers.push_back({.input = {0.0f, 1.0f}, .output = {0.0f, 0.0f, 0.5f, 0.0f}, .components = 2});
    a.samplers.push_back({.input = {0.0f, 1.0f}, .output = {0.0f, 0.6f}, .components = 1});
    a.samplers.push_back({.input = {0.0f, 1.0f}, .output = {1.0f, 1.0f, 3.0f, 3.0f}, .components = 2});
    const std::string at = "/materials/0/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/";
    const int kinds[3] = {0, 1, 2};  // material_fields.h: row 0 (baseColorTexture) * 3 + offset, rotation, scale
    const char* keys[3] = {"offset", "rotation", "scale"};
    const std::vector<float> rests[3] = {{0.0f, 0.0f}, {0.0f}, {1.0f, 1.0f}};
    for (int k = 0; k < 3; ++k)
        a.channels.push_back({.sampler = k,
                              .path = scene::AnimationPath::Pointer,
                              .pointer = {.property = scene::PointerProperty::MaterialTextureTransform,
                                          .index = 0,
                                          .field = kinds[k],
                                          .pointer = at + keys[k],
                                          .rest = rests[k]}});
    a.end = 1.0f;
    rest.animations.push_back(a);
    scene::Scene moved = rest;
    scene::evaluate(moved, 0, 0.5f);
    scene::Scene expected = rest;
    expected.animations.clear();
    expected.materials[0].base_color.transform.offset = {0.25f, 0.0f};
    expected.materials[0].base_color.transform.rotation = 0.3f;
    expected.materials[0].base_color.transform.scale = {2.0f, 2.0f};
    const scene::TextureTransform& got = moved.materials[0].base_color.transform;
    CHECK(got.offset.x == Approx(0.25f).margin(1e-7));
    CHECK(got.offset.y == 0.0f);
    CHECK(got.rotation == Approx(0.3f).margin(1e-7));
    CHECK(got.scale == glm::vec2(2.0f));

    auto device = test::make_device(test::backend_under_test());
    const auto cam = top_camera();
    renderer::Renderer r(*device);
    const Shot truth = shoot_fresh(*device, r, expected, cam);
    const Shot fresh = shoot_fresh(*device, r, moved, cam);
    const Shot at_rest = shoot_fresh(*device, r, rest, cam);
    CHECK(test::compare(truth.hdr, fresh.hdr, 1e-6f).differing_pixels == 0);
    CHECK(test::compare(at_rest.ldr, fresh.ldr).differing_pixels > kW * kH / 4);  // the texture moved
    r.update_pose(moved);                                                         // from the rest
    const Shot updated = shoot(*device, r, cam);
    CHECK(test::compare(fresh.hdr, updated.hdr).differing_pixels == 0);

    // The path tracer reads the same transforms (its material table, rebuilt by the pose): 16 x 16
    // pixels, one sample, the posed renderer against a fresh one given the static transform.
    constexpr uint32_t kT = 16;
    renderer::ReferenceSettings ref;
    ref.samples = 1;
    auto traced = [&](renderer::Renderer& rr) {
        auto out = device->create_texture(
            {.format = rhi::Format::RGBA8_SRGB, .width = kT, .height = kT, .usage = rhi::kTextureRenderTarget, .name = "traced"});
        rr.render_reference(cam, settings(), ref, *out);
        return test::read_image(*device, *rr.hdr());
    };
    const Image traced_posed = traced(r);
    r.set_scene(expected);
    const Image traced_truth = traced(r);
    r.set_scene(rest);
    const Image traced_rest = traced(r);
    test::require_no_messages(*device, "tracing a texture transform pose");
    CHECK(test::compare(traced_truth, traced_posed, 1e-6f).differing_pixels == 0);
    CHECK(test::compare(traced_rest, traced_posed).differing_pixels > 0);
}
