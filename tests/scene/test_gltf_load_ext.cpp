// Issue 32: the glTF extensions decided at load time (docs/gltf-extensions.md). Each case
// writes its own asset and computes what it expects from the extension's text, in double.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <stb_image_write.h>
#include <meshoptimizer.h>
#include <webp/encode.h>

#include "gltf_builder.h"
#include "hm/scene/gltf.h"
#include "hm/scene/image.h"

using namespace hm;
using Catch::Matchers::Contains;

namespace {

scene::Scene load(const std::string& json, const scene::LoadOptions& options = {}) {
    return scene::load_gltf_from_memory(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(json.data()), json.size()), "ext.gltf",
                                        options);
}

std::vector<uint8_t> png_rgba(int w, int h, const std::vector<uint8_t>& texels) {
    std::vector<uint8_t> out;
    stbi_write_png_to_func(
        [](void* ctx, void* data, int size) {
            auto* v = static_cast<std::vector<uint8_t>*>(ctx);
            v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
        },
        &out, w, h, 4, texels.data(), w * 4);
    return out;
}

// One material named "sg" with `ext` as its KHR_materials_pbrSpecularGlossiness object, plus
// `more` top-level members (images, textures).
std::string spec_gloss_gltf(const std::string& ext, const std::string& more = "") {
    return R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_materials_pbrSpecularGlossiness"],)" + more +
           R"("materials":[{"name":"sg","extensions":{"KHR_materials_pbrSpecularGlossiness":)" + ext + "}}]}";
}

double max3(double a, double b, double c) { return std::max(a, std::max(b, c)); }

}  // namespace

TEST_CASE("KHR_materials_pbrSpecularGlossiness factors become metallic-roughness with the same c_diff, F0 and alpha", "[gltf][load-ext]") {
    const double diffuse[4] = {0.5, 0.25, 0.125, 0.75}, specular[3] = {0.9, 0.6, 0.3}, glossiness = 0.8;
    const scene::Scene s = load(spec_gloss_gltf(R"({"diffuseFactor":[0.5,0.25,0.125,0.75],"specularFactor":[0.9,0.6,0.3],)"
                                                R"("glossinessFactor":0.8})"));
    REQUIRE(s.materials.size() == 1);
    const scene::Material& m = s.materials[0];
    CHECK(s.warnings.empty());
    using X = scene::MaterialExtensions;
    CHECK((m.ext.used & (X::kIor | X::kSpecular)) == (X::kIor | X::kSpecular));
    // The text's BRDF inputs: c_diff = diffuse.rgb * (1 - max(specular)), F0 = specular,
    // alpha = (1 - glossiness)^2, opacity = diffuse.a.
    // The converted material's, from glTF's metallic-roughness with KHR_materials_ior
    // (f0 = ((ior - 1) / (ior + 1))^2) and KHR_materials_specular (dielectric_f0 =
    // min(f0 * specularColor, 1) * specular, dielectric_brdf = fresnel * specular_brdf +
    // (1 - max(fresnel)) * diffuse_brdf, fresnel = dielectric_f0 at normal incidence), metallic
    // blending the dielectric and the metal: F0 = mix(dielectric_f0, baseColor, metallic).
    const double ior = m.ext.ior, f0 = ((ior - 1.0) / (ior + 1.0)) * ((ior - 1.0) / (ior + 1.0));
    double f0_conv[3], max_f0 = 0.0;
    for (int c = 0; c < 3; ++c) {
        const double dielectric = std::min(f0 * double(m.ext.specular_color[c]), 1.0) * double(m.ext.specular);
        f0_conv[c] = dielectric * (1.0 - double(m.metallic)) + double(m.base_color_factor[c]) * double(m.metallic);
        max_f0 = std::max(max_f0, dielectric);
    }
    for (int c = 0; c < 3; ++c) {
        const double cdiff_text = diffuse[c] * (1.0 - max3(specular[0], specular[1], specular[2]));
        const double cdiff_conv = double(m.base_color_factor[c]) * (1.0 - double(m.metallic)) * (1.0 - max_f0);
        CHECK(cdiff_conv == Approx(cdiff_text).margin(1e-6));
        CHECK(f0_conv[c] == Approx(specular[c]).margin(1e-6));
    }
    CHECK(double(m.base_color_factor[3]) == Approx(diffuse[3]).margin(1e-7));
    const double alpha_text = (1.0 - glossiness) * (1.0 - glossiness);
    CHECK(double(m.roughness) * double(m.roughness) == Approx(alpha_text).margin(1e-6));

    // Defaults (diffuse 1, specular 1, glossiness 1): F0 = 1, c_diff = 0, alpha = 0.
    const scene::Material d = load(spec_gloss_gltf("{}")).materials[0];
    CHECK(d.metallic == 0.0f);
    CHECK(d.roughness == 0.0f);
    CHECK(d.base_color_factor == glm::vec4(1.0f));
    CHECK(d.ext.specular_color == glm::vec3(1.0f));
}

TEST_CASE("KHR_materials_pbrSpecularGlossiness textures: diffuse and specular stay sRGB, glossiness becomes a roughness image",
          "[gltf][load-ext]") {
    // 2x2 RGBA: RGB = specular (sRGB), A = glossiness (linear), four different alphas.
    const std::vector<uint8_t> texels = {200, 100, 50, 0, 10, 20, 30, 64, 255, 255, 255, 128, 0, 0, 0, 255};
    const std::string uri = "data:image/png;base64," + scene::test::base64(png_rgba(2, 2, texels));
    const std::string diffuse_uri = "data:image/png;base64," + scene::test::base64(scene::test::tiny_png());
    const double glossiness = 0.6;
    const scene::Scene s = load(spec_gloss_gltf(
        R"({"glossinessFactor":0.6,"specularGlossinessTexture":{"index":0},"diffuseTexture":{"index":1}})",
        R"("images":[{"uri":")" + uri + R"("},{"uri":")" + diffuse_uri + R"("}],)" + R"("textures":[{"source":0},{"source":1}],)"));
    const scene::Material& m = s.materials[0];
    REQUIRE(m.base_color.valid());
    REQUIRE(m.ext.specular_color_tex.valid());
    REQUIRE(m.metallic_roughness.valid());
    CHECK(s.images[size_t(m.base_color.image)].srgb());
    const scene::Image& spec = s.images[size_t(m.ext.specular_color_tex.image)];
    CHECK(spec.srgb());
    for (size_t t = 0; t < 4; ++t) {
        for (size_t c = 0; c < 3; ++c) CHECK(spec.rgba8[t * 4 + c] == texels[t * 4 + c]);  // the specular colour, as stored
    }
    const scene::Image& mr = s.images[size_t(m.metallic_roughness.image)];
    CHECK(!mr.srgb());
    REQUIRE(mr.width == 2);
    REQUIRE(mr.height == 2);
    CHECK(m.metallic == 0.0f);
    for (size_t t = 0; t < 4; ++t) {
        // roughness = 1 - glossinessFactor * A; the image stores it in G (roughnessFactor 1).
        const double expected = 1.0 - glossiness * double(texels[t * 4 + 3]) / 255.0;
        const double got = double(m.roughness) * double(mr.rgba8[t * 4 + 1]) / 255.0;
        CHECK(std::fabs(got - expected) <= 0.5 / 255.0 + 1e-9);
        CHECK(double(m.metallic) * double(mr.rgba8[t * 4 + 2]) == 0.0);
    }
}

TEST_CASE("KHR_materials_pbrSpecularGlossiness values out of range are errors naming the material and the field", "[gltf][load-ext]") {
    CHECK_THROWS_WITH(load(spec_gloss_gltf(R"({"glossinessFactor":1.5})")),
                      Contains("ext.gltf") && Contains("material 'sg'") && Contains("glossinessFactor") && Contains("[0"));
    CHECK_THROWS_WITH(load(spec_gloss_gltf(R"({"diffuseFactor":[1,1,1]})")),
                      Contains("material 'sg'") && Contains("diffuseFactor must be an array of 4"));
    CHECK_THROWS_WITH(load(spec_gloss_gltf(R"({"specularFactor":[0.5,2,0]})")), Contains("'sg'") && Contains("specularFactor[1]"));
    CHECK_THROWS_WITH(load(spec_gloss_gltf(R"({"specularGlossinessTexture":{"index":4}})")),
                      Contains("'sg'") && Contains("specularGlossinessTexture") && Contains("texture 4"));
    // The texts exclude KHR_materials_specular beside it: specular-glossiness wins, and says so.
    const std::string both = R"({"asset":{"version":"2.0"},"materials":[{"name":"sg","extensions":{)"
                             R"("KHR_materials_pbrSpecularGlossiness":{"specularFactor":[0.2,0.3,0.4]},)"
                             R"("KHR_materials_specular":{"specularFactor":0.5,"specularColorFactor":[1,1,1]}}}]})";
    const scene::Scene s = load(both);
    CHECK(s.materials[0].ext.specular == 1.0f);
    CHECK(s.materials[0].ext.specular_color == glm::vec3(0.2f, 0.3f, 0.4f));
    REQUIRE(s.warnings.size() == 1);
    CHECK_THAT(s.warnings[0], Contains("material 'sg'") && Contains("replaces the material's KHR_materials_specular"));
}

namespace {

using scene::test::Component;
using scene::test::GltfBuilder;

const std::vector<float> kTri = {0, 0, 0, 1, 0, 0, 0, 1, 0};

// A triangle mesh used by node 0 (translated by 10 along x) with `instancing` as its
// EXT_mesh_gpu_instancing object, and by node 1 without it.
std::string instanced_gltf(const GltfBuilder& b, int pos, const std::string& instancing) {
    const std::string members = R"("extensionsUsed":["EXT_mesh_gpu_instancing"],"meshes":[{"primitives":[{"attributes":{"POSITION":)" +
                                std::to_string(pos) +
                                R"(}}]}],"nodes":[{"mesh":0,"translation":[10,0,0],"extensions":{"EXT_mesh_gpu_instancing":)" + instancing +
                                R"(}},{"mesh":0}],"scenes":[{"nodes":[0,1]}],"scene":0)";
    return b.json(members, GltfBuilder::BufferMode::Embedded);
}

glm::vec3 apply(const glm::mat4& m, glm::vec3 p) { return glm::vec3(m * glm::vec4(p, 1.0f)); }

}  // namespace

TEST_CASE("EXT_mesh_gpu_instancing: one instance per element, world = node world * T * R * S", "[gltf][load-ext]") {
    GltfBuilder b;
    const int pos = b.add(kTri, Component::Float, "VEC3");
    const int t = b.add(std::vector<float>{1, 2, 3, 0, 0, 0}, Component::Float, "VEC3");
    const double h = std::sqrt(0.5);  // 90 degrees about +z: (0, 0, sin 45, cos 45)
    const int r = b.add(std::vector<float>{0, 0, 0, 1, 0, 0, float(h), float(h)}, Component::Float, "VEC4");
    const int s = b.add(std::vector<float>{1, 1, 1, 2, 3, 4}, Component::Float, "VEC3");
    const scene::Scene sc = load(instanced_gltf(b, pos,
                                                R"({"attributes":{"TRANSLATION":)" + std::to_string(t) + R"(,"ROTATION":)" +
                                                    std::to_string(r) + R"(,"SCALE":)" + std::to_string(s) + "}}"));
    CHECK(sc.warnings.empty());
    // Two instances of node 0 (the mesh is not drawn on its own there), one of node 1.
    REQUIRE(sc.instances.size() == 3);
    CHECK(sc.instances[0].node == 0);
    CHECK(sc.instances[1].node == 0);
    CHECK(sc.instances[2].node == 1);
    // Instance 0: translate(10,0,0) * translate(1,2,3): a point p goes to p + (11, 2, 3).
    const glm::vec3 p(1.0f, 1.0f, 1.0f);
    const glm::vec3 a = apply(sc.instances[0].world, p);
    CHECK(a.x == Approx(12.0f));
    CHECK(a.y == Approx(3.0f));
    CHECK(a.z == Approx(4.0f));
    // Instance 1: scale (2,3,4) -> (2,3,4); rotate 90 about z: (x, y) -> (-y, x) -> (-3, 2, 4);
    // the node's translation -> (7, 2, 4).
    const glm::vec3 c = apply(sc.instances[1].world, p);
    CHECK(c.x == Approx(7.0f).margin(1e-5));
    CHECK(c.y == Approx(2.0f).margin(1e-5));
    CHECK(c.z == Approx(4.0f).margin(1e-5));
    // Node 1 has no extension: its world is the identity.
    CHECK(sc.instances[2].world == glm::mat4(1.0f));
    // Bounds cover the instances, not the un-instanced mesh at node 0: x reaches 11 + 1 = 12.
    CHECK(sc.bounds_max.x == Approx(12.0f));
}

TEST_CASE("EXT_mesh_gpu_instancing: a normalized SHORT rotation is read as the text's quaternion", "[gltf][load-ext]") {
    GltfBuilder b;
    const int pos = b.add(kTri, Component::Float, "VEC3");
    const int16_t q = int16_t(std::lround(std::sqrt(0.5) * 32767.0));
    const int r = b.add(std::vector<int16_t>{0, 0, q, q}, Component::Short, "VEC4", true);
    const scene::Scene sc = load(instanced_gltf(b, pos, R"({"attributes":{"ROTATION":)" + std::to_string(r) + "}}"));
    REQUIRE(sc.instances.size() == 2);
    const glm::vec3 c = apply(sc.instances[0].world, glm::vec3(1.0f, 0.0f, 0.0f));  // (1,0,0) -> (0,1,0), then + (10,0,0)
    CHECK(c.x == Approx(10.0f).margin(1e-4));
    CHECK(c.y == Approx(1.0f).margin(1e-4));
}

TEST_CASE("EXT_mesh_gpu_instancing: a wrong type, component type or count is an error naming the node and the attribute",
          "[gltf][load-ext]") {
    GltfBuilder b;
    const int pos = b.add(kTri, Component::Float, "VEC3");
    const int t2 = b.add(std::vector<float>{1, 2, 3, 4}, Component::Float, "VEC2");
    const int t3 = b.add(std::vector<float>{1, 2, 3, 4, 5, 6}, Component::Float, "VEC3");
    const int s1 = b.add(std::vector<float>{1, 1, 1}, Component::Float, "VEC3");
    const int ru = b.add(std::vector<uint8_t>{0, 0, 0, 255}, Component::UnsignedByte, "VEC4", true);
    auto attrs = [&](const std::string& a) { return instanced_gltf(b, pos, R"({"attributes":{)" + a + "}}"); };
    CHECK_THROWS_WITH(load(attrs(R"("TRANSLATION":)" + std::to_string(t2))),
                      Contains("ext.gltf") && Contains("node 0") && Contains("TRANSLATION") && Contains("3 are required"));
    CHECK_THROWS_WITH(load(attrs(R"("TRANSLATION":)" + std::to_string(t3) + R"(,"SCALE":)" + std::to_string(s1))),
                      Contains("node 0") && Contains("SCALE has 1 elements but TRANSLATION has 2") && Contains("same count"));
    CHECK_THROWS_WITH(load(attrs(R"("ROTATION":)" + std::to_string(ru))),
                      Contains("node 0") && Contains("ROTATION") && Contains("UNSIGNED_BYTE"));
    CHECK_THROWS_WITH(load(attrs(R"("TRANSLATION":99)")), Contains("node 0") && Contains("TRANSLATION"));
    CHECK_THROWS_WITH(load(attrs("")), Contains("node 0") && Contains("none of TRANSLATION, ROTATION, SCALE"));
}

TEST_CASE("KHR_node_visibility: visible false hides the node and all its descendants, cameras stay", "[gltf][load-ext]") {
    GltfBuilder b;
    const int pos = b.add(kTri, Component::Float, "VEC3");
    const std::string hidden = R"("extensions":{"KHR_node_visibility":{"visible":false}})";
    const std::string shown = R"("extensions":{"KHR_node_visibility":{"visible":true}})";
    // 0 hidden with child 1 (visible itself, but under a hidden parent: the text hides it, its
    // light too, not its camera); 2 plain with a hidden child 3; 4 visible.
    const std::string members =
        R"("extensionsUsed":["KHR_node_visibility","KHR_lights_punctual"],)"
        R"("extensions":{"KHR_lights_punctual":{"lights":[{"type":"point"}]}},)"
        R"("cameras":[{"type":"perspective","perspective":{"yfov":0.8,"znear":0.1}}],)"
        R"("meshes":[{"primitives":[{"attributes":{"POSITION":)" +
        std::to_string(pos) + R"(}}]}],"nodes":[{"mesh":0,"children":[1],)" + hidden +
        R"(},{"mesh":0,"camera":0,"extensions":{"KHR_node_visibility":{"visible":true},"KHR_lights_punctual":{"light":0}}},)"
        R"({"mesh":0,"children":[3]},{"mesh":0,)" +
        hidden + R"(},{"mesh":0,)" + shown + R"(}],"scenes":[{"nodes":[0,2,4]}],"scene":0)";
    const scene::Scene s = load(b.json(members, GltfBuilder::BufferMode::Embedded));
    CHECK(s.warnings.empty());
    REQUIRE(s.instances.size() == 2);
    CHECK(s.instances[0].node == 2);
    CHECK(s.instances[1].node == 4);
    CHECK(s.punctual_lights.empty());
    REQUIRE(s.cameras.size() == 1);
    CHECK(s.cameras[0].node == 1);
    REQUIRE(s.nodes.size() == 5);
    CHECK(!s.nodes[0].visible);
    CHECK(s.nodes[1].visible);  // its own property; hidden through node 0
    CHECK(s.nodes[2].visible);
    CHECK(!s.nodes[3].visible);
    CHECK(s.nodes[4].visible);
}

TEST_CASE("KHR_node_visibility: a hidden EXT_mesh_gpu_instancing node makes none of its instances", "[gltf][load-ext]") {
    GltfBuilder b;
    const int pos = b.add(kTri, Component::Float, "VEC3");
    const int t = b.add(std::vector<float>{1, 2, 3, 4, 5, 6}, Component::Float, "VEC3");
    const std::string members = R"("meshes":[{"primitives":[{"attributes":{"POSITION":)" + std::to_string(pos) +
                                R"(}}]}],"nodes":[{"children":[1],"extensions":{"KHR_node_visibility":{"visible":false}}},)"
                                R"({"mesh":0,"extensions":{"EXT_mesh_gpu_instancing":{"attributes":{"TRANSLATION":)" +
                                std::to_string(t) + R"(}}}},{"mesh":0}],"scenes":[{"nodes":[0,2]}])";
    const scene::Scene s = load(b.json(members, GltfBuilder::BufferMode::Embedded));
    REQUIRE(s.instances.size() == 1);
    CHECK(s.instances[0].node == 2);
}

TEST_CASE("KHR_node_visibility: a visible that is not a boolean is an error naming the node", "[gltf][load-ext]") {
    GltfBuilder b;
    const int pos = b.add(kTri, Component::Float, "VEC3");
    const std::string members = R"("meshes":[{"primitives":[{"attributes":{"POSITION":)" + std::to_string(pos) +
                                R"(}}]}],"nodes":[{"name":"lamp","mesh":0,"extensions":{"KHR_node_visibility":{"visible":"no"}}}],)"
                                R"("scenes":[{"nodes":[0]}])";
    CHECK_THROWS_WITH(load(b.json(members, GltfBuilder::BufferMode::Embedded)),
                      Contains("ext.gltf") && Contains("node 'lamp'") && Contains("KHR_node_visibility visible is not a boolean"));
}

namespace {

// Materials base / red / blue; variants Red, Blue, Green; one primitive with material 0 and
// `mappings` as its KHR_materials_variants mappings.
std::string variants_gltf(const GltfBuilder& b, int pos, const std::string& mappings) {
    const std::string members = R"("extensionsUsed":["KHR_materials_variants"],)"
                                R"("extensions":{"KHR_materials_variants":{"variants":[{"name":"Red"},{"name":"Blue"},{"name":"Green"}]}},)"
                                R"("materials":[{"name":"base"},{"name":"red"},{"name":"blue"}],)"
                                R"("meshes":[{"primitives":[{"attributes":{"POSITION":)" +
                                std::to_string(pos) + R"(},"material":0,"extensions":{"KHR_materials_variants":{"mappings":)" + mappings +
                                R"(}}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}])";
    return b.json(members, GltfBuilder::BufferMode::Embedded);
}

scene::LoadOptions variant(const std::string& name) {
    scene::LoadOptions o;
    o.variant = name;
    return o;
}

}  // namespace

TEST_CASE("KHR_materials_variants: the chosen variant's mapped material replaces the primitive's, others fall back", "[gltf][load-ext]") {
    GltfBuilder b;
    const int pos = b.add(kTri, Component::Float, "VEC3");
    const std::string json = variants_gltf(b, pos, R"([{"material":1,"variants":[0]},{"material":2,"variants":[1]}])");
    // No active variant: the text's "vanilla glTF behaviour", and the names are listed.
    const scene::Scene none = load(json);
    CHECK(none.variants == std::vector<std::string>{"Red", "Blue", "Green"});
    CHECK(none.meshes[0].primitives[0].material == 0);
    REQUIRE(none.warnings.size() == 1);
    CHECK_THAT(none.warnings[0], Contains("'Red', 'Blue', 'Green'") && Contains("--variant"));
    // The active variant referenced in a mapping: its material is applied.
    CHECK(load(json, variant("Red")).meshes[0].primitives[0].material == 1);
    CHECK(load(json, variant("Blue")).meshes[0].primitives[0].material == 2);
    // No mapping contains the active variant: the primitive keeps its own material.
    CHECK(load(json, variant("Green")).meshes[0].primitives[0].material == 0);
    CHECK(load(json, variant("Blue")).warnings.empty());
}

TEST_CASE("KHR_materials_variants: an unknown name, an index past the lists or a variant mapped twice is a named error",
          "[gltf][load-ext]") {
    GltfBuilder b;
    const int pos = b.add(kTri, Component::Float, "VEC3");
    CHECK_THROWS_WITH(load(variants_gltf(b, pos, R"([{"material":1,"variants":[0]}])"), variant("Purple")),
                      Contains("ext.gltf") && Contains("no material variant 'Purple'") && Contains("'Red', 'Blue', 'Green'"));
    CHECK_THROWS_WITH(
        load(variants_gltf(b, pos, R"([{"material":1,"variants":[0,5]}])")),
        Contains("mesh 0 primitive 0 KHR_materials_variants mapping 0") && Contains("variant 5") && Contains("has 3 variants"));
    CHECK_THROWS_WITH(load(variants_gltf(b, pos, R"([{"material":7,"variants":[0]}])")),
                      Contains("mapping 0") && Contains("material 7") && Contains("3 materials"));
    CHECK_THROWS_WITH(load(variants_gltf(b, pos, R"([{"material":1,"variants":[0]},{"material":2,"variants":[0]}])")),
                      Contains("mapping 1 maps variant 0, which mapping 0 maps too"));
    const std::string plain = R"({"asset":{"version":"2.0"}})";
    CHECK_THROWS_WITH(load(plain, variant("Red")), Contains("no material variant 'Red'") && Contains("no KHR_materials_variants"));
}

namespace {

// 3x2 RGBA texels, no alpha 0: libwebp's simple lossless encoder may rewrite the RGB of fully
// transparent texels (encode.h), which would make a bit-exact round trip meaningless.
const std::vector<uint8_t> kWebpTexels = {255, 0,  0,  255, 0,   255, 0,   128, 0,   0,   255, 1,
                                          12,  34, 56, 78,  250, 251, 252, 253, 128, 128, 128, 255};

std::vector<uint8_t> encode_webp_lossless(const std::vector<uint8_t>& rgba, int w, int h) {
    uint8_t* out = nullptr;
    const size_t size = WebPEncodeLosslessRGBA(rgba.data(), w, h, w * 4, &out);
    REQUIRE(size > 0);
    std::vector<uint8_t> bytes(out, out + size);
    WebPFree(out);
    return bytes;
}

}  // namespace

TEST_CASE("EXT_texture_webp: a lossless WebP decodes bit-exactly, within the image limits", "[gltf][load-ext][image]") {
    const std::vector<uint8_t> webp = encode_webp_lossless(kWebpTexels, 3, 2);
    const scene::Image img = scene::decode_image(webp, "t.webp");
    CHECK(img.width == 3);
    CHECK(img.height == 2);
    CHECK(!img.hdr);
    CHECK(img.rgba8 == kWebpTexels);
    // The limits decode_image applies to PNG and JPEG apply before the WebP is decoded.
    CHECK_THROWS_WITH(scene::decode_image(webp, "t.webp", scene::ImageLimits{.max_dimension = 2}),
                      Contains("t.webp") && Contains("3x2, too large"));
    CHECK_THROWS_WITH(scene::decode_image(webp, "t.webp", scene::ImageLimits{.max_bytes = 16}),
                      Contains("t.webp") && Contains("too large"));
}

TEST_CASE("EXT_texture_webp: the texture samples the extension's WebP source, not its PNG fallback", "[gltf][load-ext]") {
    const std::string png = "data:image/png;base64," + scene::test::base64(scene::test::tiny_png());
    const std::string webp = "data:image/webp;base64," + scene::test::base64(encode_webp_lossless(kWebpTexels, 3, 2));
    const std::string json = R"({"asset":{"version":"2.0"},"extensionsUsed":["EXT_texture_webp"],)"
                             R"("images":[{"uri":")" +
                             png + R"("},{"uri":")" + webp +
                             R"("}],"textures":[{"source":0,"extensions":{"EXT_texture_webp":{"source":1}}},)"
                             R"({"extensions":{"EXT_texture_webp":{"source":1}}}],)"
                             R"("materials":[{"name":"w","pbrMetallicRoughness":{"baseColorTexture":{"index":0}}},)"
                             R"({"name":"nofallback","emissiveTexture":{"index":1}}]})";
    const scene::Scene s = load(json);
    REQUIRE(s.materials.size() == 2);
    REQUIRE(s.materials[0].base_color.valid());
    const scene::Image& img = s.images[size_t(s.materials[0].base_color.image)];
    CHECK(img.width == 3);
    CHECK(img.rgba8 == kWebpTexels);
    REQUIRE(s.materials[1].emissive_tex.valid());  // a texture with only the extension's source
    CHECK(s.images[size_t(s.materials[1].emissive_tex.image)].rgba8 == kWebpTexels);
    // The PNG fallback is never decoded, and says so.
    REQUIRE(s.warnings.size() == 1);
    CHECK_THAT(s.warnings[0], Contains("image 0") && Contains("not used"));
}

TEST_CASE("EXT_texture_webp: a corrupt or truncated WebP is an error naming the file and the image", "[gltf][load-ext]") {
    std::vector<uint8_t> bad = encode_webp_lossless(kWebpTexels, 3, 2);
    auto gltf = [](const std::vector<uint8_t>& bytes) {
        return R"({"asset":{"version":"2.0"},"images":[{"uri":"data:image/webp;base64,)" + scene::test::base64(bytes) +
               R"("}],"textures":[{"extensions":{"EXT_texture_webp":{"source":0}}}],)"
               R"("materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}]})";
    };
    // The bitstream after the headers overwritten: the header parses, the decode fails.
    std::vector<uint8_t> corrupt = bad;
    for (size_t i = 25; i < corrupt.size(); ++i) corrupt[i] = uint8_t(0xFF ^ corrupt[i]);
    CHECK_THROWS_WITH(load(gltf(corrupt)), Contains("ext.gltf") && Contains("image 0") && Contains("WebP"));
    bad.resize(bad.size() / 2);  // truncated
    CHECK_THROWS_WITH(load(gltf(bad)), Contains("ext.gltf") && Contains("image 0") && Contains("WebP"));
    // A RIFF/WEBP header and nothing usable after it.
    const std::vector<uint8_t> header_only = {'R', 'I', 'F', 'F', 4, 0, 0, 0, 'W', 'E', 'B', 'P'};
    CHECK_THROWS_WITH(load(gltf(header_only)), Contains("image 0") && Contains("cannot decode WebP image"));
    std::string not_base64 = gltf(header_only);
    not_base64.replace(not_base64.find(";base64,") + 8, 4, "@@@@");
    CHECK_THROWS_WITH(load(not_base64), Contains("image 0") && Contains("not base64"));
    CHECK_THROWS_WITH(load(R"({"asset":{"version":"2.0"},"textures":[{"extensions":{"EXT_texture_webp":{}}}],)"
                           R"("materials":[{"name":"m","pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}]})"),
                      Contains("material 'm'") && Contains("EXT_texture_webp has no source"));
}

namespace {

// A quad's positions (ATTRIBUTES) and indices (INDICES), compressed with meshoptimizer's
// encoder into buffer 0; buffer 1 is the texts' placeholder (no uri) the views belong to.
struct MeshoptQuad {
    std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 3};
    std::vector<uint8_t> bin;
    size_t vertex_bytes = 0, index_offset = 0, index_bytes = 0;

    MeshoptQuad() {
        bin.resize(meshopt_encodeVertexBufferBound(4, 12));
        vertex_bytes = meshopt_encodeVertexBuffer(bin.data(), bin.size(), positions.data(), 4, 12);
        REQUIRE(vertex_bytes > 0);
        bin.resize((vertex_bytes + 3) / 4 * 4);
        index_offset = bin.size();
        std::vector<uint8_t> idx(meshopt_encodeIndexSequenceBound(6, 3));
        index_bytes = meshopt_encodeIndexSequence(idx.data(), idx.size(), std::vector<unsigned>{0, 1, 2, 0, 2, 3}.data(), 6);
        REQUIRE(index_bytes > 0);
        bin.insert(bin.end(), idx.begin(), idx.begin() + std::ptrdiff_t(index_bytes));
    }

    // `vertex_ext` / `index_ext` replace the views' extension objects when given.
    std::string gltf(const std::string& ext = "EXT_meshopt_compression", std::string vertex_ext = "", std::string index_ext = "") const {
        if (vertex_ext.empty()) {
            vertex_ext =
                R"({"buffer":0,"byteLength":)" + std::to_string(vertex_bytes) + R"(,"byteStride":12,"count":4,"mode":"ATTRIBUTES"})";
        }
        if (index_ext.empty()) {
            index_ext = R"({"buffer":0,"byteOffset":)" + std::to_string(index_offset) + R"(,"byteLength":)" + std::to_string(index_bytes) +
                        R"(,"byteStride":2,"count":6,"mode":"INDICES"})";
        }
        return R"({"asset":{"version":"2.0"},"extensionsUsed":[")" + ext + R"("],"extensionsRequired":[")" + ext + R"("],)" +
               R"("buffers":[{"byteLength":)" + std::to_string(bin.size()) + R"(,"uri":"data:application/octet-stream;base64,)" +
               scene::test::base64(bin) + R"("},{"byteLength":60,"extensions":{")" + ext + R"(":{"fallback":true}}}],)" +
               R"("bufferViews":[{"buffer":1,"byteLength":48,"byteStride":12,"extensions":{")" + ext + R"(":)" + vertex_ext + "}}," +
               R"({"buffer":1,"byteOffset":48,"byteLength":12,"extensions":{")" + ext + R"(":)" + index_ext + "}}]," +
               R"("accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
               R"({"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}],)"
               R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}]})";
    }
};

}  // namespace

TEST_CASE("EXT_meshopt_compression and KHR_meshopt_compression: compressed views decode to the encoded data", "[gltf][load-ext]") {
    const MeshoptQuad q;
    for (const char* ext : {"EXT_meshopt_compression", "KHR_meshopt_compression"}) {
        INFO(ext);
        const scene::Scene s = load(q.gltf(ext));
        REQUIRE(s.meshes.size() == 1);
        const scene::Primitive& p = s.meshes[0].primitives[0];
        // Without normals the loader un-indexes (flat normals): vertex i is position indices[i].
        REQUIRE(p.vertices.size() == q.indices.size());
        for (size_t i = 0; i < q.indices.size(); ++i) {
            const float* expected = &q.positions[size_t(q.indices[i]) * 3];
            CHECK(p.vertices[i].position == glm::vec3(expected[0], expected[1], expected[2]));
        }
        CHECK(s.warnings.empty());
    }
}

TEST_CASE("EXT_meshopt_compression: declared sizes that lie and rule breaks are errors naming the bufferView", "[gltf][load-ext]") {
    const MeshoptQuad q;
    const std::string n = std::to_string(q.vertex_bytes);
    // The compressed range past the end of its buffer.
    CHECK_THROWS_WITH(load(q.gltf("EXT_meshopt_compression",
                                  R"({"buffer":0,"byteOffset":8,"byteLength":100000,"byteStride":12,"count":4,"mode":"ATTRIBUTES"})")),
                      Contains("ext.gltf") && Contains("bufferView 0") && Contains("EXT_meshopt_compression") && Contains("out of range"));
    // count x byteStride must equal the view's byteLength (48).
    CHECK_THROWS_WITH(
        load(q.gltf("EXT_meshopt_compression", R"({"buffer":0,"byteLength":)" + n + R"(,"byteStride":12,"count":5,"mode":"ATTRIBUTES"})")),
        Contains("bufferView 0") && Contains("count 5 x byteStride 12") && Contains("byteLength is 48"));
    // A stream cut short: the decoder's own check.
    CHECK_THROWS_WITH(load(q.gltf("EXT_meshopt_compression", R"({"buffer":0,"byteLength":)" + std::to_string(q.vertex_bytes / 2) +
                                                                 R"(,"byteStride":12,"count":4,"mode":"ATTRIBUTES"})")),
                      Contains("bufferView 0") && Contains("does not decode"));
    CHECK_THROWS_WITH(
        load(q.gltf("EXT_meshopt_compression", R"({"buffer":0,"byteLength":)" + n + R"(,"byteStride":12,"count":4,"mode":"POINTS"})")),
        Contains("bufferView 0") && Contains("mode 'POINTS'"));
    CHECK_THROWS_WITH(load(q.gltf("EXT_meshopt_compression", "",
                                  R"({"buffer":0,"byteLength":4,"byteStride":2,"count":6,"mode":"INDICES","filter":"OCTAHEDRAL"})")),
                      Contains("bufferView 1") && Contains("allows no filter"));
    CHECK_THROWS_WITH(
        load(q.gltf("EXT_meshopt_compression", R"({"buffer":7,"byteLength":1,"byteStride":12,"count":4,"mode":"ATTRIBUTES"})")),
        Contains("bufferView 0") && Contains("buffer 7") && Contains("index out of range"));
    CHECK_THROWS_WITH(load(q.gltf("EXT_meshopt_compression", R"({"buffer":0,"byteStride":12,"count":4,"mode":"ATTRIBUTES"})")),
                      Contains("bufferView 0") && Contains("no byteLength"));
}

TEST_CASE("EXT_meshopt_compression: TRIANGLES indices and EXPONENTIAL positions decode to the encoded quad", "[gltf][load-ext]") {
    MeshoptQuad q;
    q.positions = {0.3f, -1.25f, 0.0f, 2.0f, 0.1f, 0.0f, 2.0f, 3.5f, 0.0f, 0.3f, 3.5f, 0.0f};
    constexpr int kBits = 16;  // mantissa bits of the exponential filter
    std::vector<uint32_t> filtered(12);
    meshopt_encodeFilterExp(filtered.data(), 4, 12, kBits, q.positions.data());
    q.bin.assign(meshopt_encodeVertexBufferBound(4, 12), 0);
    q.vertex_bytes = meshopt_encodeVertexBuffer(q.bin.data(), q.bin.size(), filtered.data(), 4, 12);
    REQUIRE(q.vertex_bytes > 0);
    q.bin.resize((q.vertex_bytes + 3) / 4 * 4);
    q.index_offset = q.bin.size();
    const std::vector<unsigned> tris = {0, 1, 2, 0, 2, 3};
    std::vector<uint8_t> idx(meshopt_encodeIndexBufferBound(6, 4));
    q.index_bytes = meshopt_encodeIndexBuffer(idx.data(), idx.size(), tris.data(), 6);
    REQUIRE(q.index_bytes > 0);
    q.bin.insert(q.bin.end(), idx.begin(), idx.begin() + std::ptrdiff_t(q.index_bytes));
    const std::string n = std::to_string(q.vertex_bytes);
    const scene::Scene s =
        load(q.gltf("EXT_meshopt_compression",
                    R"({"buffer":0,"byteLength":)" + n + R"(,"byteStride":12,"count":4,"mode":"ATTRIBUTES","filter":"EXPONENTIAL"})",
                    R"({"buffer":0,"byteOffset":)" + std::to_string(q.index_offset) + R"(,"byteLength":)" + std::to_string(q.index_bytes) +
                        R"(,"byteStride":2,"count":6,"mode":"TRIANGLES"})"));
    const scene::Primitive& p = s.meshes[0].primitives[0];
    REQUIRE(p.vertices.size() == 6);  // un-indexed (no normals): three vertices per triangle
    // The triangle codec keeps the triangles and their winding but may rotate each one's
    // vertices; the exponential filter keeps each vector to kBits of mantissa under a shared
    // exponent, so a component is within max|component| * 2^-(kBits - 2) of the original.
    auto near = [&](glm::vec3 got, unsigned v) {
        const float* e = &q.positions[size_t(v) * 3];
        const double scale = std::max({std::fabs(e[0]), std::fabs(e[1]), std::fabs(e[2])});
        const double tol = scale * std::ldexp(1.0, -(kBits - 2));
        return std::fabs(got.x - e[0]) <= tol && std::fabs(got.y - e[1]) <= tol && std::fabs(got.z - e[2]) <= tol;
    };
    for (size_t t = 0; t < 2; ++t) {
        bool matched = false;
        for (size_t r = 0; r < 3 && !matched; ++r) {
            matched = near(p.vertices[t * 3].position, tris[t * 3 + r]) &&
                      near(p.vertices[t * 3 + 1].position, tris[t * 3 + (r + 1) % 3]) &&
                      near(p.vertices[t * 3 + 2].position, tris[t * 3 + (r + 2) % 3]);
        }
        CHECK(matched);
    }
}

TEST_CASE("EXT_texture_webp: a decoded WebP counts against the memory budget", "[gltf][load-ext]") {
    // 300 x 200 RGBA8 is 240,000 bytes, 320,000 with its mips: over a 0.25 MiB (262,144-byte) budget.
    const std::vector<uint8_t> texels(300 * 200 * 4, 200);
    const std::string webp = "data:image/webp;base64," + scene::test::base64(encode_webp_lossless(texels, 300, 200));
    const std::string json = R"({"asset":{"version":"2.0"},"images":[{"uri":")" + webp +
                             R"("}],"textures":[{"extensions":{"EXT_texture_webp":{"source":0}}}],)"
                             R"("materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}]})";
    scene::LoadOptions small;
    small.memory_budget = 256u << 10;
    CHECK_THROWS_WITH(load(json, small), Contains("ext.gltf") && Contains("image 0") && Contains("memory budget"));
    scene::LoadOptions enough;
    enough.memory_budget = 4u << 20;
    CHECK(load(json, enough).images.at(0).width == 300);
}
