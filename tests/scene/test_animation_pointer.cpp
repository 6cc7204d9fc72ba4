// KHR_animation_pointer: generated assets whose channels animate material, light, camera and
// node properties through JSON pointers, evaluated at and between keys against the extension's
// text (the LINEAR lerp of glTF 2.0's appendix C, restored values between animations), and the
// malformed pointers the text forbids, each refused by name. No device needed.
#include <catch2/catch.hpp>

#include <cmath>

#include "gltf_builder.h"
#include "load_error.h"
#include "hm/scene/animation.h"
#include "hm/scene/gltf.h"

using namespace hm::scene;
using namespace hm::scene::test;
using Mode = GltfBuilder::BufferMode;
using Catch::Matchers::Contains;

namespace {

std::string idx(int i) { return std::to_string(i); }

// A triangle with material 0 (base colour (1,1,1,1), metallic 0.5, an emissive strength), a
// spot light and a perspective camera, each on its own node; `animations` animates them.
struct PointerScene {
    GltfBuilder b;
    std::string material_ext;  // more members of material 0's "extensions" (each starting with ',')
    std::string node0;         // more members of node 0 (the mesh node), each starting with ','
    std::string material0;     // more members of material 0, each ending with ','
    std::string top;           // more top-level members, each ending with ','
    int pos = b.add(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, Component::Float, "VEC3");
    int times = b.add(std::vector<float>{0.0f, 2.0f}, Component::Float, "SCALAR");
    std::string members(const std::string& channels, const std::string& samplers) const {
        return top +
               R"("extensionsUsed":["KHR_animation_pointer","KHR_lights_punctual","KHR_materials_emissive_strength"],)"
               R"("extensions":{"KHR_lights_punctual":{"lights":[{"type":"spot","color":[1,1,1],"intensity":10,"range":20,)"
               R"("spot":{"innerConeAngle":0.1,"outerConeAngle":0.5}},{"type":"directional","intensity":3}]}},)"
               R"("materials":[{)" +
               material0 +
               R"("pbrMetallicRoughness":{"baseColorFactor":[1,1,1,1],"metallicFactor":0.5},)"
               R"("emissiveFactor":[1,1,1],"extensions":{"KHR_materials_emissive_strength":{"emissiveStrength":2})" +
               material_ext +
               R"(}}],)"
               R"("cameras":[{"type":"perspective","perspective":{"yfov":0.8,"znear":0.1}}],)"
               R"("meshes":[{"primitives":[{"attributes":{"POSITION":)" +
               idx(pos) + R"(},"material":0}]}],"nodes":[{"mesh":0)" + node0 +
               R"(},{"extensions":{"KHR_lights_punctual":{"light":0}}},)"
               R"({"camera":0,"translation":[0,0,5]},{"extensions":{"KHR_lights_punctual":{"light":1}}}],)"
               R"("scenes":[{"nodes":[0,1,2,3]}],"scene":0,"animations":[{"name":"A","channels":[)" +
               channels + R"(],"samplers":[)" + samplers + "]}]";
    }
    // A LINEAR sampler from `times` to a new output accessor of `type` holding `values`.
    std::string sampler(const std::vector<float>& values, const std::string& type, const std::string& interpolation = "LINEAR") {
        const int out = b.add(values, Component::Float, type);
        return R"({"input":)" + idx(times) + R"(,"output":)" + idx(out) + R"(,"interpolation":")" + interpolation + R"("})";
    }
    static std::string channel(int sampler, const std::string& pointer) {
        return R"({"sampler":)" + idx(sampler) + R"(,"target":{"path":"pointer","extensions":{"KHR_animation_pointer":{"pointer":")" +
               pointer + R"("}}}})";
    }
};

bool near(float a, double b) { return std::abs(double(a) - b) < 1e-6; }

}  // namespace

TEST_CASE("KHR_animation_pointer: material, light and camera properties follow their keys, and each pose starts from the loaded values",
          "[gltf][animation][pointer]") {
    TempDir dir;
    PointerScene p;
    const std::string samplers = p.sampler({1, 1, 1, 1, 0, 0.5f, 1, 0.25f}, "VEC4") + "," + p.sampler({0.5f, 1.0f}, "SCALAR") + "," +
                                 p.sampler({10, 30}, "SCALAR") + "," + p.sampler({0.5f, 0.3f}, "SCALAR") + "," +
                                 p.sampler({0.8f, 0.4f}, "SCALAR") + "," + p.sampler({2, 6}, "SCALAR") + "," + p.sampler({3, 0}, "SCALAR") +
                                 "," + p.sampler({1, 1, 1, 0, 1, 0}, "VEC3");
    const std::string channels = PointerScene::channel(0, "/materials/0/pbrMetallicRoughness/baseColorFactor") + "," +
                                 PointerScene::channel(1, "/materials/0/pbrMetallicRoughness/metallicFactor") + "," +
                                 PointerScene::channel(2, "/extensions/KHR_lights_punctual/lights/0/intensity") + "," +
                                 PointerScene::channel(3, "/extensions/KHR_lights_punctual/lights/0/spot/outerConeAngle") + "," +
                                 PointerScene::channel(4, "/cameras/0/perspective/yfov") + "," +
                                 PointerScene::channel(5, "/materials/0/extensions/KHR_materials_emissive_strength/emissiveStrength") +
                                 "," + PointerScene::channel(6, "/extensions/KHR_lights_punctual/lights/1/intensity") + "," +
                                 PointerScene::channel(7, "/extensions/KHR_lights_punctual/lights/0/color");
    Scene s = load_gltf(p.b.write(dir, "pointer.gltf", p.members(channels, samplers), Mode::Embedded));
    REQUIRE(s.animations.size() == 1);
    REQUIRE(s.animations[0].channels.size() == 8);
    REQUIRE(s.punctual_lights.size() == 1);
    REQUIRE(s.directional_lights.size() == 1);
    REQUIRE(s.cameras.size() == 1);
    for (double t : {0.0, 0.5, 1.0, 2.0}) {
        INFO("t = " << t);
        evaluate(s, 0, float(t));
        const double u = t / 2.0;  // keys at 0 and 2 s: the lerp weight
        const Material& m = s.materials[0];
        CHECK(near(m.base_color_factor.r, 1.0 - u));
        CHECK(near(m.base_color_factor.g, 1.0 - 0.5 * u));
        CHECK(near(m.base_color_factor.b, 1.0));
        CHECK(near(m.base_color_factor.a, 1.0 - 0.75 * u));
        CHECK(near(m.metallic, 0.5 + 0.5 * u));
        CHECK(near(m.emissive_strength, 2.0 + 4.0 * u));
        CHECK(near(s.punctual_lights[0].intensity, 10.0 + 20.0 * u));
        CHECK(near(s.punctual_lights[0].outer_cone, 0.5 - 0.2 * u));
        CHECK(near(s.punctual_lights[0].color.r, 1.0 - u));  // keys (1, 1, 1) and (0, 1, 0)
        CHECK(near(s.punctual_lights[0].color.g, 1.0));
        CHECK(near(s.punctual_lights[0].color.b, 1.0 - u));
        CHECK(near(s.directional_lights[0].intensity, 3.0 - 3.0 * u));
        CHECK(near(s.cameras[0].yfov, 0.8 - 0.4 * u));
        // What no channel animates stays as loaded.
        CHECK(near(s.materials[0].roughness, 1.0));
        CHECK(near(s.punctual_lights[0].range, 20.0));
        CHECK(near(s.punctual_lights[0].inner_cone, 0.1));
    }
    // The rest pose restores every animated property to the file's value.
    evaluate(s, -1, 1.0f);
    CHECK(s.materials[0].base_color_factor == glm::vec4(1.0f));
    CHECK(near(s.materials[0].metallic, 0.5));
    CHECK(near(s.materials[0].emissive_strength, 2.0));
    CHECK(near(s.punctual_lights[0].intensity, 10.0));
    CHECK(near(s.punctual_lights[0].outer_cone, 0.5));
    CHECK(s.punctual_lights[0].color == glm::vec3(1.0f));
    CHECK(near(s.directional_lights[0].intensity, 3.0));
    CHECK(near(s.cameras[0].yfov, 0.8));
}

TEST_CASE("KHR_animation_pointer: a node pointer animates like a node target, unsupported properties warn and are ignored",
          "[gltf][animation][pointer]") {
    TempDir dir;
    PointerScene p;
    const std::string samplers =
        p.sampler({0, 0, 0, 4, 0, 0}, "VEC3") + "," + p.sampler({0, 1}, "SCALAR") + "," + p.sampler({0, 0, 1, 1}, "VEC2");
    const std::string channels = PointerScene::channel(0, "/nodes/0/translation") + "," +
                                 PointerScene::channel(1, "/materials/0/extras/glow") + "," +
                                 PointerScene::channel(2, "/materials/0/extensions/KHR_materials_glow/glowFactor");
    Scene s = load_gltf(p.b.write(dir, "node.gltf", p.members(channels, samplers), Mode::Embedded));
    REQUIRE(s.animations[0].channels.size() == 1);
    CHECK(s.animations[0].channels[0].path == AnimationPath::Translation);
    CHECK(s.animations[0].channels[0].node == 0);
    evaluate(s, 0, 1.0f);
    CHECK(near(s.instances[0].world[3].x, 2.0));
    std::string warnings;
    for (const std::string& w : s.warnings) warnings += w + "\n";
    CHECK_THAT(warnings, Contains("'/materials/0/extras/glow': 'extras' are application-specific; the channel is ignored"));
    CHECK_THAT(warnings, Contains("glowFactor': the material extension 'KHR_materials_glow' is not animated; the channel is ignored"));
}

TEST_CASE("KHR_animation_pointer: malformed pointers, undefined properties, wrong types and invalid values are refused by name",
          "[gltf][animation][pointer]") {
    TempDir dir;
    int n = 0;
    auto refused = [&](const std::string& pointer, const std::vector<float>& values, const std::string& type) {
        PointerScene p;
        const std::string samplers = p.sampler(values, type);
        return load_error(
            p.b.write(dir, "bad" + std::to_string(n++) + ".gltf", p.members(PointerScene::channel(0, pointer), samplers), Mode::Embedded));
    };
    CHECK_THAT(refused("materials/0/alphaCutoff", {0, 1}, "SCALAR"), Contains("is not a JSON pointer (it must start with '/')"));
    CHECK_THAT(refused("/materials/3/alphaCutoff", {0, 1}, "SCALAR"),
               Contains("names materials 3 but the file has 1 (index out of range)"));
    CHECK_THAT(refused("/materials/x/alphaCutoff", {0, 1}, "SCALAR"), Contains("'x' is not an index into materials"));
    CHECK_THAT(refused("/materials/0/shininess", {0, 1}, "SCALAR"),
               Contains("'/materials/0/shininess' names no animatable property of the glTF object model"));
    CHECK_THAT(refused("/materials/0/normalTexture/scale", {0, 1}, "SCALAR"),
               Contains("names a property the file does not define (the material has no normalTexture)"));
    CHECK_THAT(refused("/cameras/0/perspective/zfar", {10, 20}, "SCALAR"),
               Contains("names a property the file does not define (the camera has no zfar (it is infinite))"));
    CHECK_THAT(refused("/cameras/0/orthographic/xmag", {1, 2}, "SCALAR"),
               Contains("names a property the file does not define (the camera is perspective)"));
    CHECK_THAT(refused("/extensions/KHR_lights_punctual/lights/1/spot/innerConeAngle", {0, 0.1f}, "SCALAR"),
               Contains("(the light is a directional light, not a spot)"));
    CHECK_THAT(refused("/materials/0/pbrMetallicRoughness/baseColorFactor", {1, 1, 1, 0, 0, 0}, "VEC3"),
               Contains("accessor has 3 components per element; VEC4 is required by '/materials/0/pbrMetallicRoughness/baseColorFactor'"));
    CHECK_THAT(refused("/materials/0/pbrMetallicRoughness/roughnessFactor", {0.5f, 1.5f}, "SCALAR"),
               Contains("key 1 for '/materials/0/pbrMetallicRoughness/roughnessFactor': the value must be in [0, 1]"));
    CHECK_THAT(refused("/extensions/KHR_lights_punctual/lights/0/intensity", {1, -1}, "SCALAR"),
               Contains("key 1 for '/extensions/KHR_lights_punctual/lights/0/intensity': the value must not be negative"));
    CHECK_THAT(refused("/materials/0/alpha~2Cutoff", {0, 1}, "SCALAR"), Contains("has '~' not followed by 0 or 1 (RFC 6901)"));
    // The same property twice in one animation, by pointer and by a plain node target.
    PointerScene p;
    const std::string samplers = p.sampler({0, 0, 0, 1, 1, 1}, "VEC3");
    const std::string twice =
        PointerScene::channel(0, "/nodes/0/translation") + R"(,{"sampler":0,"target":{"node":0,"path":"translation"}})";
    CHECK_THAT(load_error(p.b.write(dir, "twice.gltf", p.members(twice, samplers), Mode::Embedded)),
               Contains("twice.gltf: animation 'A' channel 1 animates the property channel 0 already animates"));
}

TEST_CASE("KHR_animation_pointer: KHR_materials_* factors follow their keys, a disabled layer is on while animated, bad keys are refused",
          "[gltf][animation][pointer][material-ext]") {
    TempDir dir;
    PointerScene p;
    // A clearcoat of factor 0 (off at load), a sheen colour, a transmissive scattering volume.
    p.material_ext = R"(,"KHR_materials_clearcoat":{"clearcoatFactor":0},"KHR_materials_sheen":{"sheenColorFactor":[0.5,0.5,0.5]},)"
                     R"("KHR_materials_transmission":{"transmissionFactor":1},"KHR_materials_volume":{"thicknessFactor":1},)"
                     R"("KHR_materials_volume_scatter":{"multiscatterColorFactor":[0.5,0.5,0.5]})";
    const std::string samplers = p.sampler({0.0f, 1.0f}, "SCALAR") + "," + p.sampler({1, 0, 0, 0, 1, 0}, "VEC3") + "," +
                                 p.sampler({-0.5f, 0.9f}, "SCALAR") + "," + p.sampler({2.0f, 4.0f}, "SCALAR");
    const std::string channels = PointerScene::channel(0, "/materials/0/extensions/KHR_materials_clearcoat/clearcoatFactor") + "," +
                                 PointerScene::channel(1, "/materials/0/extensions/KHR_materials_sheen/sheenColorFactor") + "," +
                                 PointerScene::channel(2, "/materials/0/extensions/KHR_materials_volume_scatter/scatterAnisotropy") + "," +
                                 PointerScene::channel(3, "/materials/0/extensions/KHR_materials_volume/thicknessFactor");
    Scene s = load_gltf(p.b.write(dir, "ext.gltf", p.members(channels, samplers), Mode::Embedded));
    REQUIRE(s.animations.size() == 1);
    REQUIRE(s.animations[0].channels.size() == 4);
    using X = MaterialExtensions;
    // The clearcoat's bit is set at load (its factor 0 would have left the layer out of the shader).
    CHECK((s.materials[0].ext.used & X::kClearcoat) != 0u);
    CHECK(s.materials[0].ext.clearcoat == 0.0f);
    for (double t : {0.0, 0.5, 2.0}) {
        evaluate(s, 0, float(t));
        const double u = std::min(t / 2.0, 1.0);  // LINEAR between the keys at 0 s and 2 s
        const MaterialExtensions& e = s.materials[0].ext;
        CHECK(near(e.clearcoat, u));
        CHECK(near(e.sheen_color.x, 1.0 - u));
        CHECK(near(e.sheen_color.y, u));
        CHECK(near(e.sheen_color.z, 0.0));
        CHECK(near(e.scatter_anisotropy, -0.5 + 1.4 * u));
        CHECK(near(e.thickness, 2.0 + 2.0 * u));
    }
    evaluate(s, -1, 0.0f);  // the rest pose restores the loaded values
    CHECK(s.materials[0].ext.clearcoat == 0.0f);
    CHECK(s.materials[0].ext.sheen_color == glm::vec3(0.5f));
    CHECK(s.materials[0].ext.scatter_anisotropy == 0.0f);
    CHECK(s.materials[0].ext.thickness == 1.0f);

    // Refused by name: a factor of an extension the material lacks, a key out of the schema's range.
    int n = 0;
    auto refused = [&](const std::string& pointer, const std::vector<float>& values, const std::string& type) {
        PointerScene q;
        q.material_ext = p.material_ext;
        const std::string sm = q.sampler(values, type);
        return load_error(
            q.b.write(dir, "bad" + std::to_string(n++) + ".gltf", q.members(PointerScene::channel(0, pointer), sm), Mode::Embedded));
    };
    CHECK_THAT(refused("/materials/0/extensions/KHR_materials_iridescence/iridescenceFactor", {0, 1}, "SCALAR"),
               Contains("names a property the file does not define (the material has no KHR_materials_iridescence)"));
    CHECK_THAT(refused("/materials/0/extensions/KHR_materials_clearcoat/clearcoatFactor", {0, 1.5f}, "SCALAR"),
               Contains("key 1 for '/materials/0/extensions/KHR_materials_clearcoat/clearcoatFactor': the value must be in [0"));
    CHECK_THAT(refused("/materials/0/extensions/KHR_materials_volume_scatter/scatterAnisotropy", {0, -2}, "SCALAR"),
               Contains("the value must be in [-1"));
    CHECK_THAT(refused("/materials/0/extensions/KHR_materials_sheen/sheenColorFactor", {0, 1}, "SCALAR"),
               Contains("VEC3 is required by '/materials/0/extensions/KHR_materials_sheen/sheenColorFactor'"));
    CHECK_THAT(refused("/materials/0/extensions/KHR_materials_clearcoat/shininess", {0, 1}, "SCALAR"),
               Contains("names no animatable property"));
}

// KHR_node_visibility's `visible` through a pointer (issue 32): a boolean, an unsigned byte per
// key with STEP, 0 false and anything else true. The mesh node is hidden at load and kept (its
// instance hidden) because it is animated; the spot light's node is shown then hidden.
TEST_CASE("KHR_animation_pointer: KHR_node_visibility visible shows and hides instances and lights with STEP",
          "[gltf][animation][pointer]") {
    TempDir dir;
    PointerScene p;
    p.node0 = R"(,"extensions":{"KHR_node_visibility":{"visible":false}})";
    const int show = p.b.add(std::vector<uint8_t>{0, 1}, Component::UnsignedByte, "SCALAR");
    const int hide = p.b.add(std::vector<uint8_t>{7, 0}, Component::UnsignedByte, "SCALAR");  // 7: true
    const std::string samplers = R"({"input":)" + idx(p.times) + R"(,"output":)" + idx(show) + R"(,"interpolation":"STEP"},)" +
                                 R"({"input":)" + idx(p.times) + R"(,"output":)" + idx(hide) + R"(,"interpolation":"STEP"})";
    const std::string channels = PointerScene::channel(0, "/nodes/0/extensions/KHR_node_visibility/visible") + "," +
                                 PointerScene::channel(1, "/nodes/1/extensions/KHR_node_visibility/visible");
    std::string members = p.members(channels, samplers);
    members.replace(members.find("\"KHR_animation_pointer\","), 24, "\"KHR_animation_pointer\",\"KHR_node_visibility\",");
    Scene s = load_gltf(p.b.write(dir, "visibility.gltf", members, Mode::Embedded));
    REQUIRE(s.instances.size() == 1);  // kept, though hidden
    CHECK(!s.instances[0].visible);
    CHECK(s.bounds_min == glm::vec3(0.0f));  // nothing visible: empty bounds
    CHECK(s.bounds_max == glm::vec3(0.0f));
    REQUIRE(s.animations[0].channels.size() == 2);
    CHECK(s.animations[0].channels[0].path == AnimationPath::Visibility);
    for (const std::string& w : s.warnings) CHECK_THAT(w, !Contains("visib"));
    evaluate(s, 0, 1.0f);  // STEP holds key 0: node 0 hidden, node 1 shown (7)
    CHECK(!s.instances[0].visible);
    CHECK(s.punctual_lights[0].visible);
    evaluate(s, 0, 2.0f);
    CHECK(s.instances[0].visible);
    CHECK(!s.punctual_lights[0].visible);
    evaluate(s, -1, 0.0f);  // the rest pose: each node's own value from the file
    CHECK(!s.instances[0].visible);
    CHECK(s.punctual_lights[0].visible);

    // A boolean must be STEP, an unsigned byte, not normalized.
    auto refused = [&](const std::string& sampler, const std::string& name, const std::string& why) {
        PointerScene q;
        const int out = q.b.add(std::vector<uint8_t>{0, 1}, Component::UnsignedByte, "SCALAR", sampler == "normalized");
        const int f = q.b.add(std::vector<float>{0, 1}, Component::Float, "SCALAR");
        const std::string smp = R"({"input":)" + idx(q.times) + R"(,"output":)" + idx(sampler == "float" ? f : out) +
                                R"(,"interpolation":")" + (sampler == "linear" ? "LINEAR" : "STEP") + R"("})";
        const std::string file = q.b.write(
            dir, name, q.members(PointerScene::channel(0, "/nodes/0/extensions/KHR_node_visibility/visible"), smp), Mode::Embedded);
        CHECK_THAT(load_error(file), Contains(name) && Contains(why));
    };
    refused("linear", "linear.gltf", "KHR_node_visibility visible of node 0, a boolean, with an interpolated sampler");
    refused("float", "float.gltf", "uses FLOAT, which glTF (with KHR_mesh_quantization) does not allow for this use");
    refused("normalized", "normalized.gltf", "uses normalized UNSIGNED_BYTE");
}

// KHR_texture_transform through a pointer (issue 32): the normal texture's offset and scale and
// the occlusion texture's rotation, LINEAR from 0 s to 2 s, at 1 s are the text's lerp halfway;
// the rest pose restores the file's transform. Pointers to a texture the material lacks, to a
// key the extension does not animate, or with the wrong type are refused by name.
TEST_CASE("KHR_animation_pointer: KHR_texture_transform offset, rotation and scale animate the named texture",
          "[gltf][animation][pointer]") {
    TempDir dir;
    write_bytes(dir / "t.png", tiny_png());
    auto scene = [] {
        PointerScene p;
        p.top = R"("textures":[{"source":0}],"images":[{"uri":"t.png"}],)";
        p.material0 = R"("normalTexture":{"index":0,"extensions":{"KHR_texture_transform":{"offset":[0.1,0.2]}}},)"
                      R"("occlusionTexture":{"index":0},)";
        return p;
    };
    const std::string xf = "/extensions/KHR_texture_transform/";
    PointerScene p = scene();
    const std::string samplers =
        p.sampler({0, 0, 1, 0.5f}, "VEC2") + "," + p.sampler({0, 1}, "SCALAR") + "," + p.sampler({1, 1, 3, 5}, "VEC2");
    const std::string channels = PointerScene::channel(0, "/materials/0/normalTexture" + xf + "offset") + "," +
                                 PointerScene::channel(1, "/materials/0/occlusionTexture" + xf + "rotation") + "," +
                                 PointerScene::channel(2, "/materials/0/normalTexture" + xf + "scale");
    Scene s = load_gltf(p.b.write(dir, "xform.gltf", p.members(channels, samplers), Mode::Embedded));
    REQUIRE(s.animations[0].channels.size() == 3);
    for (const std::string& w : s.warnings) CHECK_THAT(w, !Contains("KHR_texture_transform"));
    evaluate(s, 0, 1.0f);
    const Material& m = s.materials[0];
    CHECK(near(m.normal.transform.offset.x, 0.5));
    CHECK(near(m.normal.transform.offset.y, 0.25));
    CHECK(near(m.normal.transform.scale.x, 2.0));
    CHECK(near(m.normal.transform.scale.y, 3.0));
    CHECK(near(m.occlusion.transform.rotation, 0.5));
    CHECK(near(m.normal.transform.rotation, 0.0));  // not animated
    evaluate(s, -1, 0.0f);
    CHECK(near(s.materials[0].normal.transform.offset.x, 0.1));
    CHECK(near(s.materials[0].normal.transform.offset.y, 0.2));
    CHECK(s.materials[0].normal.transform.scale == glm::vec2(1.0f));
    CHECK(s.materials[0].occlusion.transform.is_identity());

    auto refused = [&](const std::string& pointer, const std::string& type, const std::string& why) {
        PointerScene q = scene();
        const std::string smp = q.sampler(type == "SCALAR" ? std::vector<float>{0, 1} : std::vector<float>{0, 0, 1, 1}, type);
        const std::string file = q.b.write(dir, "bad.gltf", q.members(PointerScene::channel(0, pointer), smp), Mode::Embedded);
        CHECK_THAT(load_error(file), Contains(pointer) && Contains(why));
    };
    refused("/materials/0/emissiveTexture" + xf + "offset", "VEC2",
            "names a property the file does not define (the material has no emissiveTexture)");
    refused("/materials/0/normalTexture" + xf + "texCoord", "SCALAR", "names no animatable property");
    refused("/materials/0/normalTexture" + xf + "offset", "SCALAR", "VEC2 is required");
}
