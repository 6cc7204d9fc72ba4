// Issue 17 (materials): KHR_materials_ior, _specular, _unlit, _clearcoat and _sheen read from
// the extension JSON with the extensions' defaults and ranges; bad values and unsupported
// required extensions fail naming the material / extension. Files are written in the test.
#include <catch2/catch.hpp>

#include <string>

#include "hm/scene/gltf.h"

using namespace hm;

namespace {

// A glTF with one material whose "extensions" object is `ext` (and the top-level lists).
std::string gltf_with(const std::string& ext, const std::string& used = "", const std::string& required = "") {
    std::string s = R"({"asset":{"version":"2.0"},)";
    if (!used.empty()) s += R"("extensionsUsed":[)" + used + "],";
    if (!required.empty()) s += R"("extensionsRequired":[)" + required + "],";
    s += R"("materials":[{"name":"coat","extensions":{)" + ext + "}}]}";
    return s;
}

scene::Scene load(const std::string& json) {
    return scene::load_gltf_from_memory(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(json.data()), json.size()), "ext.gltf");
}

}  // namespace

TEST_CASE("KHR_materials extensions: factors are read with the extensions' defaults", "[gltf][material-ext]") {
    const scene::Scene s =
        load(gltf_with(R"("KHR_materials_ior":{"ior":1.8},"KHR_materials_specular":{"specularFactor":0.5,"specularColorFactor":[2,0.5,0]},)"
                       R"("KHR_materials_clearcoat":{"clearcoatFactor":0.75,"clearcoatRoughnessFactor":0.2},)"
                       R"("KHR_materials_sheen":{"sheenColorFactor":[0.9,0.8,0.7]})",
                       R"("KHR_materials_ior","KHR_materials_specular","KHR_materials_clearcoat","KHR_materials_sheen")"));
    REQUIRE(s.materials.size() == 1);
    const scene::MaterialExtensions& e = s.materials[0].ext;
    using X = scene::MaterialExtensions;
    CHECK(e.used == (X::kIor | X::kSpecular | X::kClearcoat | X::kSheen));
    CHECK(e.ior == 1.8f);
    CHECK(e.specular == 0.5f);
    CHECK(e.specular_color == glm::vec3(2.0f, 0.5f, 0.0f));
    CHECK(e.clearcoat == 0.75f);
    CHECK(e.clearcoat_roughness == 0.2f);
    CHECK(e.sheen_color == glm::vec3(0.9f, 0.8f, 0.7f));
    CHECK(e.sheen_roughness == 0.0f);  // the extension's default
    CHECK(s.warnings.empty());         // every extension named is supported: no "ignored" warning

    // Defaults: an empty specular object is specular 1, colour 1; clearcoat 0 and a black sheen
    // disable their layers (the material pays for neither).
    const scene::Scene d = load(gltf_with(R"("KHR_materials_specular":{},"KHR_materials_clearcoat":{},"KHR_materials_sheen":{})"));
    CHECK(d.materials[0].ext.used == X::kSpecular);
    CHECK(d.materials[0].ext.specular == 1.0f);
    CHECK(d.materials[0].ext.specular_color == glm::vec3(1.0f));
    const scene::Scene u = load(gltf_with(R"("KHR_materials_unlit":{})"));
    CHECK(u.materials[0].ext.used == X::kUnlit);
    // No extension: nothing used.
    const scene::Scene none = load(R"({"asset":{"version":"2.0"},"materials":[{"name":"plain"}]})");
    CHECK(none.materials[0].ext.used == 0u);
}

TEST_CASE("KHR_materials extensions: out-of-range values fail naming the material and the field", "[gltf][material-ext]") {
    using Catch::Matchers::Contains;
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_ior":{"ior":0.5})")),
                      Contains("material 'coat'") && Contains("KHR_materials_ior ior") && Contains(">= 1"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_clearcoat":{"clearcoatFactor":1.5})")),
                      Contains("'coat'") && Contains("clearcoatFactor") && Contains("[0"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_sheen":{"sheenColorFactor":[0.5,-1,0]})")),
                      Contains("'coat'") && Contains("sheenColorFactor[1]"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_specular":{"specularColorFactor":[1,1]})")),
                      Contains("'coat'") && Contains("specularColorFactor must be an array of 3"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_sheen":{"sheenRoughnessFactor":"rough"})")),
                      Contains("'coat'") && Contains("sheenRoughnessFactor is not a number"));
    // ior 0 is the extension's special case (f0 = 1), not an error.
    CHECK(load(gltf_with(R"("KHR_materials_ior":{"ior":0})")).materials[0].ext.ior == 0.0f);
}

TEST_CASE("KHR_materials extensions: an unsupported required one is an error naming it, an optional one a warning",
          "[gltf][material-ext]") {
    using Catch::Matchers::Contains;
    CHECK_THROWS_WITH(
        load(gltf_with(R"("KHR_materials_iridescence":{})", R"("KHR_materials_iridescence")", R"("KHR_materials_iridescence")")),
        Contains("requires extension KHR_materials_iridescence") && Contains("KHR_materials_sheen"));
    const scene::Scene s = load(gltf_with(R"("KHR_materials_iridescence":{})", R"("KHR_materials_iridescence")"));
    bool warned = false;
    for (const auto& w : s.warnings) warned |= w.find("KHR_materials_iridescence is ignored") != std::string::npos;
    CHECK(warned);
    // The extensions' textures are not sampled yet: named in a warning, never silently dropped.
    const scene::Scene t = load(gltf_with(R"("KHR_materials_clearcoat":{"clearcoatFactor":1,"clearcoatTexture":{"index":0}})"));
    bool tex_warned = false;
    for (const auto& w : t.warnings)
        tex_warned |= w.find("'coat' KHR_materials_clearcoat clearcoatTexture is not supported yet") != std::string::npos;
    CHECK(tex_warned);
}
