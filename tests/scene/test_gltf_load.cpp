// load_gltf on valid assets: each feature is written at run time and read back.
#include <catch2/catch.hpp>

#include <cmath>

#include <glm/gtc/constants.hpp>

#include "gltf_builder.h"
#include "hm/scene/gltf.h"

using namespace hm::scene;
using namespace hm::scene::test;
using Mode = GltfBuilder::BufferMode;
using Catch::Matchers::Contains;

namespace {

const std::vector<float> kTriPositions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
const std::vector<float> kTriNormals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
// v runs down the image, so the top vertex (0, 1, 0) gets v = 0.
const std::vector<float> kTriUvs = {0, 1, 1, 1, 0, 0};

bool near(glm::vec3 a, glm::vec3 b, float eps = 1e-5f) { return glm::length(a - b) < eps; }
bool near4(glm::vec4 a, glm::vec4 b, float eps = 1e-5f) { return glm::length(a - b) < eps; }

// A unit quad in the XY plane facing +Z: 4 vertices, 2 triangles.
struct Quad {
    std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    std::vector<float> normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    std::vector<float> uvs = {0, 1, 1, 1, 1, 0, 0, 0};
    std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 3};
};

}  // namespace

TEST_CASE("embedded triangle glTF loads", "[gltf]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    const int nrm = b.add(kTriNormals, Component::Float, "VEC3");
    const int uv = b.add(kTriUvs, Component::Float, "VEC2");
    const int idx = b.add(std::vector<uint16_t>{0, 1, 2}, Component::UnsignedShort, "SCALAR");
    const std::string prim = R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"NORMAL":)" + std::to_string(nrm) +
                             R"(,"TEXCOORD_0":)" + std::to_string(uv) + R"(},"indices":)" + std::to_string(idx) + "}";
    const Scene s = load_gltf(b.write(dir, "tri.gltf", single_mesh_members(prim), Mode::Embedded));
    REQUIRE(s.meshes.size() == 1);
    REQUIRE(s.meshes[0].primitives.size() == 1);
    const Primitive& p = s.meshes[0].primitives[0];
    CHECK(s.meshes[0].name == "Tri");
    REQUIRE(p.vertices.size() == 3);
    CHECK(p.indices == std::vector<uint32_t>{0, 1, 2});
    CHECK(p.material == -1);
    CHECK(near(p.vertices[1].position, {1, 0, 0}));
    CHECK(near(p.vertices[2].normal, {0, 0, 1}));
    CHECK(p.vertices[2].uv0 == glm::vec2(0, 0));
    CHECK(p.vertices[0].color == glm::vec4(1.0f));
    CHECK(p.vertices[0].tangent == glm::vec4(0.0f));  // no normal map: nothing generated
    REQUIRE(s.instances.size() == 1);
    CHECK(near(s.bounds_min, {0, 0, 0}));
    CHECK(near(s.bounds_max, {1, 1, 0}));
    CHECK(s.warnings.empty());
}

TEST_CASE("external .bin and external PNG texture", "[gltf]") {
    TempDir dir;
    write_bytes(dir / "albedo.png", tiny_png());
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    const int uv = b.add(kTriUvs, Component::Float, "VEC2");
    const std::string prim =
        R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"TEXCOORD_0":)" + std::to_string(uv) + R"(},"material":0})";
    const std::string more =
        R"("materials":[{"name":"Painted","pbrMetallicRoughness":{"baseColorTexture":{"index":0},"baseColorFactor":[1,0.5,0.25,1],"metallicFactor":0.2,"roughnessFactor":0.7},"alphaMode":"BLEND","doubleSided":true}],)"
        R"("textures":[{"source":0,"sampler":0}],"images":[{"uri":"albedo.png"}],)"
        R"("samplers":[{"magFilter":9728,"minFilter":9985,"wrapS":33071,"wrapT":33648}])";
    const Scene s = load_gltf(b.write(dir, "ext.gltf", single_mesh_members(prim, "Tri", more), Mode::External));
    REQUIRE(s.materials.size() == 1);
    const Material& m = s.materials[0];
    CHECK(m.name == "Painted");
    CHECK(m.base_color_factor == glm::vec4(1, 0.5f, 0.25f, 1));
    CHECK(m.metallic == Approx(0.2f));
    CHECK(m.roughness == Approx(0.7f));
    CHECK(m.alpha_mode == AlphaMode::Blend);
    CHECK(m.double_sided);
    REQUIRE(m.base_color.valid());
    REQUIRE(s.images.size() == 1);
    const Image& img = s.images[size_t(m.base_color.image)];
    CHECK(img.width == 2);
    CHECK(img.height == 2);
    CHECK(img.srgb());
    CHECK_FALSE(img.hdr);
    CHECK_THAT(img.source, Contains("albedo.png"));
    // Row 0 is the top of the file: red, green; row 1: blue, white. Never flipped.
    CHECK(img.rgba8[0] == 255);
    CHECK(img.rgba8[1] == 0);
    CHECK(img.rgba8[4 + 1] == 255);
    CHECK(img.rgba8[8 + 2] == 255);
    REQUIRE(s.samplers.size() == 1);
    CHECK(m.base_color.sampler == 0);
    CHECK(s.samplers[0].mag_filter == Filter::Nearest);
    CHECK(s.samplers[0].min_filter == Filter::Linear);
    CHECK(s.samplers[0].mip_filter == MipFilter::Nearest);
    CHECK(s.samplers[0].wrap_s == Wrap::ClampToEdge);
    CHECK(s.samplers[0].wrap_t == Wrap::MirroredRepeat);
}

TEST_CASE("GLB with an image in a bufferView", "[gltf]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    const int uv = b.add(kTriUvs, Component::Float, "VEC2");
    const int png_view = b.add_view(tiny_png());
    const std::string prim =
        R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"TEXCOORD_0":)" + std::to_string(uv) + R"(},"material":0})";
    const std::string more = R"("materials":[{"emissiveTexture":{"index":0},"emissiveFactor":[1,1,1]}],"textures":[{"source":0}],)"
                             R"("images":[{"bufferView":)" +
                             std::to_string(png_view) + R"(,"mimeType":"image/png"}])";
    const Scene s = load_gltf(b.write(dir, "model.glb", single_mesh_members(prim, "Tri", more), Mode::Glb));
    REQUIRE(s.meshes.size() == 1);
    CHECK(s.meshes[0].primitives[0].vertices.size() == 3);
    REQUIRE(s.images.size() == 1);
    CHECK(s.images[0].width == 2);
    CHECK(s.images[0].srgb());
    CHECK(s.images[0].source == "embedded image 0");
    CHECK(s.materials[0].emissive_tex.image == 0);
    CHECK(s.materials[0].emissive_tex.sampler == -1);
}

TEST_CASE("u8, u16, u32 and absent indices", "[gltf]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(Quad{}.positions, Component::Float, "VEC3");
    const int nrm = b.add(Quad{}.normals, Component::Float, "VEC3");
    const int i8 = b.add(std::vector<uint8_t>{0, 1, 2, 0, 2, 3}, Component::UnsignedByte, "SCALAR");
    const int i16 = b.add(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, Component::UnsignedShort, "SCALAR");
    const int i32 = b.add(std::vector<uint32_t>{0, 1, 2, 0, 2, 3}, Component::UnsignedInt, "SCALAR");
    const int soup = b.add(std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0}, Component::Float, "VEC3");
    auto prim = [&](int indices) {
        std::string p = R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"NORMAL":)" + std::to_string(nrm) + "}";
        if (indices >= 0) p += R"(,"indices":)" + std::to_string(indices);
        return p + "}";
    };
    const std::string soup_prim = R"({"attributes":{"POSITION":)" + std::to_string(soup) + "}}";
    const std::string members = single_mesh_members(prim(i8) + "," + prim(i16) + "," + prim(i32) + "," + soup_prim);
    const Scene s = load_gltf(b.write(dir, "indices.gltf", members, Mode::Embedded));
    REQUIRE(s.meshes[0].primitives.size() == 4);
    for (int i = 0; i < 3; ++i) {
        const Primitive& p = s.meshes[0].primitives[size_t(i)];
        CHECK(p.vertices.size() == 4);
        CHECK(p.indices == std::vector<uint32_t>{0, 1, 2, 0, 2, 3});
    }
    const Primitive& non_indexed = s.meshes[0].primitives[3];
    CHECK(non_indexed.indices == std::vector<uint32_t>{0, 1, 2, 3, 4, 5});
    CHECK(near(non_indexed.vertices[4].position, {1, 1, 0}));
}

TEST_CASE("node hierarchy with TRS and matrix nodes", "[gltf]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    const int nrm = b.add(kTriNormals, Component::Float, "VEC3");
    const std::string prim = R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"NORMAL":)" + std::to_string(nrm) + "}}";
    // root: translate (10, 0, 0); child: rotate 90 degrees about +Y and scale 2; grandchild:
    // a column-major matrix translating by (0, 5, 0). A fourth node is a separate root.
    const float h = std::sqrt(0.5f);
    const std::string members = R"("meshes":[{"primitives":[)" + prim +
                                R"(]}],"nodes":[)"
                                R"({"name":"root","translation":[10,0,0],"children":[1],"mesh":0},)"
                                R"({"name":"child","rotation":[0,)" +
                                std::to_string(h) + R"(,0,)" + std::to_string(h) +
                                R"(],"scale":[2,2,2],"children":[2],"mesh":0},)"
                                R"({"name":"grandchild","matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,5,0,1],"mesh":0},)"
                                R"({"name":"other","mesh":0}],"scenes":[{"nodes":[0,3]}],"scene":0)";
    const Scene s = load_gltf(b.write(dir, "nodes.gltf", members, Mode::Embedded));
    REQUIRE(s.instances.size() == 4);
    auto apply = [](const glm::mat4& m, glm::vec3 p) { return glm::vec3(m * glm::vec4(p, 1.0f)); };
    CHECK(near(apply(s.instances[0].world, {1, 0, 0}), {11, 0, 0}));
    // Rotating +X by 90 degrees about +Y gives -Z; scale 2; then the parent's translation.
    CHECK(near(apply(s.instances[1].world, {1, 0, 0}), {10, 0, -2}, 1e-4f));
    // The grandchild's +5 Y is scaled by its parent's 2.
    CHECK(near(apply(s.instances[2].world, {0, 0, 0}), {10, 10, 0}, 1e-4f));
    CHECK(s.instances[3].world == glm::mat4(1.0f));
    CHECK(s.bounds_max.y == Approx(12.0f));  // grandchild top vertex (0,1,0) -> 10 + 2
}

TEST_CASE("missing normals become flat normals", "[gltf]") {
    TempDir dir;
    GltfBuilder b;
    // A tent: two triangles sharing the ridge edge, tilted +-45 degrees.
    const int pos = b.add(std::vector<float>{0, 0, 0, 0, 0, 1, 1, 1, 0, 1, 1, 1, 2, 0, 0, 2, 0, 1}, Component::Float, "VEC3");
    const int idx = b.add(std::vector<uint16_t>{0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5}, Component::UnsignedShort, "SCALAR");
    const std::string prim = R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(},"indices":)" + std::to_string(idx) + "}";
    const Scene s = load_gltf(b.write(dir, "flat.gltf", single_mesh_members(prim), Mode::Embedded));
    const Primitive& p = s.meshes[0].primitives[0];
    // Un-indexed: one vertex per corner so each face has its own normal.
    REQUIRE(p.vertices.size() == 12);
    CHECK(p.indices.size() == 12);
    const glm::vec3 left = glm::normalize(glm::vec3(-1, 1, 0));
    const glm::vec3 right = glm::normalize(glm::vec3(1, 1, 0));
    for (int v = 0; v < 6; ++v) CHECK(near(p.vertices[size_t(v)].normal, left));
    for (int v = 6; v < 12; ++v) CHECK(near(p.vertices[size_t(v)].normal, right));
    CHECK(near(p.vertices[3].position, {1, 1, 0}));
}

namespace {

// A quad with a normal-mapped material and no TANGENT, with the given uvs.
Scene load_normal_mapped_quad(const TempDir& dir, const std::vector<float>& uvs, const std::string& name) {
    write_bytes(dir / "n.png", tiny_png());
    GltfBuilder b;
    Quad q;
    const int pos = b.add(q.positions, Component::Float, "VEC3");
    const int nrm = b.add(q.normals, Component::Float, "VEC3");
    const int uv = b.add(uvs, Component::Float, "VEC2");
    const int idx = b.add(q.indices, Component::UnsignedShort, "SCALAR");
    const std::string prim = R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"NORMAL":)" + std::to_string(nrm) +
                             R"(,"TEXCOORD_0":)" + std::to_string(uv) + R"(},"indices":)" + std::to_string(idx) + R"(,"material":0})";
    const std::string more =
        R"("materials":[{"normalTexture":{"index":0,"scale":0.5}}],"textures":[{"source":0}],"images":[{"uri":"n.png"}])";
    return load_gltf(b.write(dir, name, single_mesh_members(prim, "Quad", more), Mode::Embedded));
}

}  // namespace

TEST_CASE("tangents are generated for normal-mapped primitives", "[gltf][tangent]") {
    TempDir dir;
    SECTION("standard mapping: +X tangent, w = +1") {
        const Scene s = load_normal_mapped_quad(dir, Quad{}.uvs, "std.gltf");
        CHECK(s.materials[0].normal_scale == Approx(0.5f));
        CHECK_FALSE(s.images[0].srgb());
        for (const Vertex& v : s.meshes[0].primitives[0].vertices) CHECK(near4(v.tangent, {1, 0, 0, 1}));
    }
    SECTION("u mirrored: -X tangent, w = -1") {
        const Scene s = load_normal_mapped_quad(dir, {1, 1, 0, 1, 0, 0, 1, 0}, "mirror.gltf");
        for (const Vertex& v : s.meshes[0].primitives[0].vertices) CHECK(near4(v.tangent, {-1, 0, 0, -1}));
    }
    SECTION("zero uv area: zero tangent") {
        const Scene s = load_normal_mapped_quad(dir, {0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f, 0.5f}, "degenerate.gltf");
        for (const Vertex& v : s.meshes[0].primitives[0].vertices) CHECK(v.tangent == glm::vec4(0.0f));
    }
}

namespace {

// A quad with a KHR_materials_anisotropy material (no normal map) and no TANGENT; with or
// without TEXCOORD_0.
Scene load_anisotropic_quad(const TempDir& dir, bool with_uvs, const std::string& name) {
    GltfBuilder b;
    Quad q;
    const int pos = b.add(q.positions, Component::Float, "VEC3");
    const int nrm = b.add(q.normals, Component::Float, "VEC3");
    const int uv = b.add(q.uvs, Component::Float, "VEC2");
    const int idx = b.add(q.indices, Component::UnsignedShort, "SCALAR");
    const std::string prim = R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"NORMAL":)" + std::to_string(nrm) +
                             (with_uvs ? R"(,"TEXCOORD_0":)" + std::to_string(uv) : std::string()) + R"(},"indices":)" +
                             std::to_string(idx) + R"(,"material":0})";
    const std::string more = R"("extensionsUsed":["KHR_materials_anisotropy"],)"
                             R"("materials":[{"name":"brushed","extensions":{"KHR_materials_anisotropy":{"anisotropyStrength":0.5}}}])";
    return load_gltf(b.write(dir, name, single_mesh_members(prim, "Quad", more), Mode::Embedded));
}

}  // namespace

TEST_CASE("tangents are generated for anisotropic materials without TANGENT", "[gltf][tangent][material-ext]") {
    TempDir dir;
    SECTION("with TEXCOORD_0: +X tangent, w = +1, as for a normal map") {
        const Scene s = load_anisotropic_quad(dir, true, "aniso.gltf");
        for (const Vertex& v : s.meshes[0].primitives[0].vertices) CHECK(near4(v.tangent, {1, 0, 0, 1}));
        CHECK(s.warnings.empty());
    }
    SECTION("without uvs: tangents stay zero, and a warning names the primitive and the consequence") {
        const Scene s = load_anisotropic_quad(dir, false, "aniso-no-uv.gltf");
        for (const Vertex& v : s.meshes[0].primitives[0].vertices) CHECK(v.tangent == glm::vec4(0.0f));
        REQUIRE(s.warnings.size() == 1);
        CHECK_THAT(s.warnings[0], Contains("Quad") && Contains("anisotropic material but no TEXCOORD_0") && Contains("isotropic"));
    }
}

TEST_CASE("KHR_texture_transform and KHR_materials_emissive_strength", "[gltf]") {
    TempDir dir;
    write_bytes(dir / "e.png", tiny_png());
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    const int nrm = b.add(kTriNormals, Component::Float, "VEC3");
    const int uv = b.add(kTriUvs, Component::Float, "VEC2");
    const std::string prim = R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"NORMAL":)" + std::to_string(nrm) +
                             R"(,"TEXCOORD_0":)" + std::to_string(uv) + R"(,"TEXCOORD_1":)" + std::to_string(uv) + R"(},"material":0})";
    const std::string more =
        R"("extensionsUsed":["KHR_texture_transform","KHR_materials_emissive_strength"],)"
        R"("extensionsRequired":["KHR_texture_transform"],)"
        R"("materials":[{"emissiveFactor":[1,0.5,0],"extensions":{"KHR_materials_emissive_strength":{"emissiveStrength":5.5}},)"
        R"("pbrMetallicRoughness":{"baseColorTexture":{"index":0,"extensions":{"KHR_texture_transform":)"
        R"({"offset":[0.25,0.5],"scale":[2,3],"rotation":1.5707963,"texCoord":1}}}},)"
        R"("occlusionTexture":{"index":0,"strength":0.25}}],)"
        R"("textures":[{"source":0}],"images":[{"uri":"e.png"}])";
    const Scene s = load_gltf(b.write(dir, "xform.gltf", single_mesh_members(prim, "Tri", more), Mode::Embedded));
    const Material& m = s.materials[0];
    CHECK(m.emissive == glm::vec3(1, 0.5f, 0));
    CHECK(m.emissive_strength == Approx(5.5f));
    CHECK(m.occlusion_strength == Approx(0.25f));
    CHECK(m.base_color.transform.offset == glm::vec2(0.25f, 0.5f));
    CHECK(m.base_color.transform.scale == glm::vec2(2, 3));
    CHECK(m.base_color.transform.rotation == Approx(1.5707963f));
    REQUIRE(m.base_color.transform.texcoord.has_value());
    CHECK(m.base_color.texcoord == 1);
    CHECK(m.occlusion.transform.is_identity());
    CHECK(m.occlusion.texcoord == 0);
    // The same PNG is sRGB for base colour and linear for occlusion: stored twice.
    REQUIRE(s.images.size() == 2);
    CHECK(s.images[size_t(m.base_color.image)].srgb());
    CHECK_FALSE(s.images[size_t(m.occlusion.image)].srgb());
    // matrix(): uv (1, 0) scaled to (2, 0), rotated 90 degrees to (0, 2), offset to (0.25, 2.5).
    const glm::vec3 t = m.base_color.transform.matrix() * glm::vec3(1, 0, 1);
    CHECK(t.x == Approx(0.25f).margin(1e-5));
    CHECK(t.y == Approx(2.5f).margin(1e-5));
}

TEST_CASE("KHR_lights_punctual and cameras", "[gltf]") {
    TempDir dir;
    GltfBuilder b;
    const float h = std::sqrt(0.5f);
    const std::string rot_down = "[" + std::to_string(-h) + ",0,0," + std::to_string(h) + "]";  // -90 deg about X
    const std::string members =
        R"("extensionsUsed":["KHR_lights_punctual"],)"
        R"("extensions":{"KHR_lights_punctual":{"lights":[)"
        R"({"type":"directional","color":[1,0.9,0.8],"intensity":3},)"
        R"({"type":"point","intensity":100,"range":20,"name":"bulb"},)"
        R"({"type":"spot","intensity":50,"spot":{"innerConeAngle":0.2,"outerConeAngle":0.6}}]}},)"
        R"("cameras":[{"type":"perspective","name":"persp","perspective":{"yfov":0.9,"znear":0.05,"aspectRatio":1.5}},)"
        R"({"type":"orthographic","orthographic":{"xmag":4,"ymag":3,"znear":0.1,"zfar":50}}],)"
        R"("nodes":[{"rotation":)" +
        rot_down +
        R"(,"extensions":{"KHR_lights_punctual":{"light":0}}},)"
        R"({"translation":[1,2,3],"extensions":{"KHR_lights_punctual":{"light":1}}},)"
        R"({"translation":[0,5,0],"rotation":)" +
        rot_down +
        R"(,"extensions":{"KHR_lights_punctual":{"light":2}}},)"
        R"({"translation":[0,1,10],"scale":[3,3,3],"camera":0},{"camera":1}],)"
        R"("scenes":[{"nodes":[0,1,2,3,4]}])";
    const Scene s = load_gltf(b.write(dir, "lights.gltf", members, Mode::Embedded));
    REQUIRE(s.directional_lights.size() == 1);
    CHECK(near(s.directional_lights[0].direction, {0, -1, 0}, 1e-5f));
    CHECK(s.directional_lights[0].intensity == Approx(3.0f));
    CHECK(s.directional_lights[0].color == glm::vec3(1, 0.9f, 0.8f));
    REQUIRE(s.punctual_lights.size() == 2);
    CHECK(s.punctual_lights[0].type == PunctualLightType::Point);
    CHECK(s.punctual_lights[0].name == "bulb");
    CHECK(near(s.punctual_lights[0].position, {1, 2, 3}));
    CHECK(s.punctual_lights[0].range == Approx(20.0f));
    CHECK(s.punctual_lights[1].type == PunctualLightType::Spot);
    CHECK(s.punctual_lights[1].outer_cone == Approx(0.6f));
    CHECK(near(s.punctual_lights[1].direction, {0, -1, 0}, 1e-5f));
    REQUIRE(s.cameras.size() == 2);
    CHECK(s.cameras[0].perspective);
    CHECK(s.cameras[0].name == "persp");
    CHECK(s.cameras[0].yfov == Approx(0.9f));
    CHECK(s.cameras[0].aspect == Approx(1.5f));
    CHECK(s.cameras[0].zfar == 0.0f);  // infinite
    CHECK(near(glm::vec3(s.cameras[0].world[3]), {0, 1, 10}));
    CHECK(glm::length(glm::vec3(s.cameras[0].world[0])) == Approx(1.0f));  // node scale removed
    CHECK_FALSE(s.cameras[1].perspective);
    CHECK(s.cameras[1].xmag == Approx(4.0f));
    CHECK(s.cameras[1].zfar == Approx(50.0f));
}

TEST_CASE("KHR_mesh_quantization attributes", "[gltf]") {
    TempDir dir;
    GltfBuilder b;
    // Positions as non-normalized SHORT, normals as normalized BYTE (padded to 4 bytes per
    // element with a stride), uvs as normalized USHORT, colours as normalized UBYTE VEC3.
    GltfBuilder& q = b;
    const int qpos_view = q.add_view(std::vector<int16_t>{0, 0, 0, 0, 0, 100, 0, 0, 0, -50, 0, 0}, 8);
    const int qpos = q.add_accessor(qpos_view, Component::Short, 3, "VEC3");
    const int qnrm_view = q.add_view(std::vector<int8_t>{0, 0, 127, 0, 0, 0, 127, 0, 0, -127, 0, 0}, 4);
    const int qnrm = q.add_accessor(qnrm_view, Component::Byte, 3, "VEC3", true);
    const int quv = q.add(std::vector<uint16_t>{0, 65535, 65535, 65535, 0, 0}, Component::UnsignedShort, "VEC2", true);
    const int qcol_view = q.add_view(std::vector<uint8_t>{255, 0, 0, 0, 0, 255, 0, 0, 0, 0, 51, 0}, 4);
    const int qcol = q.add_accessor(qcol_view, Component::UnsignedByte, 3, "VEC3", true);
    const std::string prim = R"({"attributes":{"POSITION":)" + std::to_string(qpos) + R"(,"NORMAL":)" + std::to_string(qnrm) +
                             R"(,"TEXCOORD_0":)" + std::to_string(quv) + R"(,"COLOR_0":)" + std::to_string(qcol) + "}}";
    const std::string more = R"("extensionsUsed":["KHR_mesh_quantization"],"extensionsRequired":["KHR_mesh_quantization"])";
    const Scene s = load_gltf(q.write(dir, "quant.glb", single_mesh_members(prim, "Q", more), Mode::Glb));
    const Primitive& p = s.meshes[0].primitives[0];
    REQUIRE(p.vertices.size() == 3);
    CHECK(near(p.vertices[0].position, {0, 0, 0}));
    CHECK(near(p.vertices[1].position, {0, 100, 0}));
    CHECK(near(p.vertices[2].position, {0, -50, 0}));
    CHECK(near(p.vertices[0].normal, {0, 0, 1}));
    CHECK(near(p.vertices[2].normal, {0, -1, 0}));
    CHECK(p.vertices[0].uv0 == glm::vec2(0, 1));
    CHECK(p.vertices[1].uv0 == glm::vec2(1, 1));
    CHECK(near4(p.vertices[0].color, {1, 0, 0, 1}));
    CHECK(near4(p.vertices[2].color, {0, 0, 0.2f, 1}));
}

// glTF 2.0, "Topology types": each of the seven modes becomes a list of the primitive's
// topology, expected indices written out from the text's equations for 4 vertices.
TEST_CASE("all seven primitive modes become lists: strips and fans with the spec's winding, line strips and loops as segments", "[gltf]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(Quad{}.positions, Component::Float, "VEC3");
    const int nrm = b.add(Quad{}.normals, Component::Float, "VEC3");
    const int strip = b.add(std::vector<uint8_t>{0, 1, 3, 2}, Component::UnsignedByte, "SCALAR");
    const int three = b.add(std::vector<uint8_t>{0, 1, 2}, Component::UnsignedByte, "SCALAR");
    const std::string lit = R"("attributes":{"POSITION":)" + std::to_string(pos) + R"(,"NORMAL":)" + std::to_string(nrm) + "}";
    const std::string bare = R"("attributes":{"POSITION":)" + std::to_string(pos) + "}";
    auto prim = [](const std::string& attrs, int mode, int indices = -1) {
        return "{" + attrs + (indices >= 0 ? R"(,"indices":)" + std::to_string(indices) : std::string()) + R"(,"mode":)" +
               std::to_string(mode) + "}";
    };
    const std::string prims = prim(bare, 0) + "," + prim(lit, 1) + "," + prim(bare, 2) + "," + prim(lit, 3) + "," + prim(lit, 4, three) +
                              "," + prim(lit, 5, strip) + "," + prim(lit, 6);
    const Scene s = load_gltf(b.write(dir, "modes.gltf", single_mesh_members(prims), Mode::Embedded));
    const auto& p = s.meshes[0].primitives;
    REQUIRE(p.size() == 7);
    const std::vector<std::pair<Topology, std::vector<uint32_t>>> expected = {
        {Topology::Points, {0, 1, 2, 3}},             // POINTS: p_i = {v_i}
        {Topology::Lines, {0, 1, 2, 3}},              // LINES: {v_2i, v_2i+1}
        {Topology::Lines, {0, 1, 1, 2, 2, 3, 3, 0}},  // LINE_LOOP: the strip and {v_n-1, v_0}
        {Topology::Lines, {0, 1, 1, 2, 2, 3}},        // LINE_STRIP: {v_i, v_i+1}
        {Topology::Triangles, {0, 1, 2}},             // TRIANGLES
        {Topology::Triangles, {0, 1, 3, 1, 2, 3}},    // TRIANGLE_STRIP of indices 0 1 3 2: {v_i, v_i+(1+i%2), v_i+(2-i%2)}
        {Topology::Triangles, {1, 2, 0, 2, 3, 0}},    // TRIANGLE_FAN: {v_i+1, v_i+2, v_0}
    };
    for (size_t i = 0; i < 7; ++i) {
        INFO("mode " << i);
        CHECK(p[i].topology == expected[i].first);
        CHECK(p[i].indices == expected[i].second);
    }
    // Points and lines without NORMAL are unlit with zero normals and keep their 4 vertices (no
    // flat normals); with NORMAL they are lit and keep the file's normals.
    CHECK(p[0].unlit);
    CHECK(p[2].unlit);
    CHECK(p[0].vertices.size() == 4);
    CHECK(p[0].vertices[1].normal == glm::vec3(0.0f));
    CHECK_FALSE(p[1].unlit);
    CHECK_FALSE(p[3].unlit);
    CHECK(near(p[1].vertices[0].normal, {0, 0, 1}));
    CHECK_FALSE(p[4].unlit);
    CHECK(s.warnings.empty());
    // The counts the text requires of each mode.
    auto fails = [&](const std::string& one_prim, const char* text) {
        GltfBuilder c;
        c.add(Quad{}.positions, Component::Float, "VEC3");
        c.add(std::vector<uint8_t>{0, 1, 2}, Component::UnsignedByte, "SCALAR");
        c.add(std::vector<uint8_t>{0}, Component::UnsignedByte, "SCALAR");
        CHECK_THROWS_WITH(load_gltf(c.write(dir, "bad_mode.gltf", single_mesh_members(one_prim), Mode::Embedded)),
                          Contains("bad_mode.gltf") && Contains("primitive 0") && Contains(text));
    };
    const std::string p0 = R"("attributes":{"POSITION":0})";
    fails(prim(p0, 1, 1), "has 3 indices; glTF requires a non-zero multiple of 2 for LINES");
    fails(prim(p0, 3, 2), "has 1 indices; glTF requires at least 2 for LINE_STRIP");
    fails(prim(p0, 2, 2), "at least 2 for LINE_LOOP");
    fails(prim(p0, 5, 2), "at least 3 for TRIANGLE_STRIP");
    fails(prim(p0, 7), "invalid mode 7");
}

TEST_CASE("sparse accessor overrides base values", "[gltf]") {
    TempDir dir;
    GltfBuilder b;
    const int base = b.add_view(kTriPositions);
    const int sp_idx = b.add_view(std::vector<uint16_t>{2, 0});
    const int sp_val = b.add_view(std::vector<float>{0, 7, 0});
    const int pos = b.add_accessor(base, Component::Float, 3, "VEC3", false, 0,
                                   R"("sparse":{"count":1,"indices":{"bufferView":)" + std::to_string(sp_idx) +
                                       R"(,"componentType":5123},"values":{"bufferView":)" + std::to_string(sp_val) + "}}");
    const int nrm = b.add(kTriNormals, Component::Float, "VEC3");
    const std::string prim = R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"NORMAL":)" + std::to_string(nrm) + "}}";
    const Scene s = load_gltf(b.write(dir, "sparse.gltf", single_mesh_members(prim), Mode::Embedded));
    CHECK(near(s.meshes[0].primitives[0].vertices[2].position, {0, 7, 0}));
    CHECK(near(s.meshes[0].primitives[0].vertices[1].position, {1, 0, 0}));
}
