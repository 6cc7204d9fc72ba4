// Issue 17 (materials): KHR_materials_ior, _specular, _unlit, _clearcoat and _sheen read from
// the extension JSON with the extensions' defaults and ranges; bad values and unsupported
// required extensions fail naming the material / extension. Files are written in the test.
#include <catch2/catch.hpp>

#include <string>

#include "gltf_builder.h"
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
    // KHR_materials_sss (a Khronos draft) is an extension the renderer does not implement.
    const std::string vs = R"("KHR_materials_sss")";
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_sss":{})", vs, vs)),
                      Contains("requires extension KHR_materials_sss") && Contains("KHR_materials_sheen"));
    const scene::Scene s = load(gltf_with(R"("KHR_materials_sss":{})", vs));
    bool warned = false;
    for (const auto& w : s.warnings) warned |= w.find("KHR_materials_sss is ignored") != std::string::npos;
    CHECK(warned);
    // An extension texture is a textureInfo like the core ones: a bad index fails naming the field.
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_clearcoat":{"clearcoatFactor":1,"clearcoatTexture":{"index":0}})")),
                      Contains("'coat'") && Contains("KHR_materials_clearcoat clearcoatTexture") && Contains("index out of range"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_sheen":{"sheenColorTexture":{"texCoord":0}})")),
                      Contains("'coat'") && Contains("sheenColorTexture has no texture index"));
}

TEST_CASE("KHR_materials transmission, volume, dispersion, iridescence, anisotropy: values, defaults and ranges", "[gltf][material-ext]") {
    using Catch::Matchers::Contains;
    using X = scene::MaterialExtensions;
    const scene::Scene s =
        load(gltf_with(R"("KHR_materials_transmission":{"transmissionFactor":0.8},)"
                       R"("KHR_materials_volume":{"thicknessFactor":0.25,"attenuationDistance":2,"attenuationColor":[0.9,0.5,0.1]},)"
                       R"("KHR_materials_dispersion":{"dispersion":0.4},)"
                       R"("KHR_materials_iridescence":{"iridescenceFactor":1,"iridescenceIor":1.6,"iridescenceThicknessMaximum":800},)"
                       R"("KHR_materials_anisotropy":{"anisotropyStrength":0.6,"anisotropyRotation":1.5})"));
    const X& e = s.materials[0].ext;
    CHECK(e.used == (X::kTransmission | X::kVolume | X::kDispersion | X::kIridescence | X::kAnisotropy));
    CHECK(e.transmission == 0.8f);
    CHECK(e.thickness == 0.25f);
    CHECK(e.attenuation_distance == 2.0f);
    CHECK(e.attenuation_color == glm::vec3(0.9f, 0.5f, 0.1f));
    CHECK(e.dispersion == 0.4f);
    CHECK(e.iridescence_ior == 1.6f);
    CHECK(e.iridescence_thickness_min == 100.0f);  // the extension's default
    CHECK(e.iridescence_thickness_max == 800.0f);
    CHECK(e.anisotropy == 0.6f);
    CHECK(e.anisotropy_rotation == 1.5f);
    CHECK(s.warnings.empty());

    // Defaults disable each one: factor 0 (transmission, iridescence, anisotropy), thickness 0
    // (thin-walled: no volume), dispersion 0.
    const scene::Scene d = load(gltf_with(R"("KHR_materials_transmission":{},"KHR_materials_iridescence":{},)"
                                          R"("KHR_materials_anisotropy":{})"));
    CHECK(d.materials[0].ext.used == 0u);
    CHECK(d.materials[0].ext.iridescence_ior == 1.3f);
    CHECK(d.materials[0].ext.iridescence_thickness_max == 400.0f);
    const scene::Scene thin =
        load(gltf_with(R"("KHR_materials_transmission":{"transmissionFactor":1},"KHR_materials_volume":{"attenuationDistance":1})"));
    CHECK(thin.materials[0].ext.used == X::kTransmission);

    // Volume without transmission, dispersion without a volume: each has nothing to act on.
    auto warned = [](const scene::Scene& sc, const std::string& what) {
        bool w = false;
        for (const auto& m : sc.warnings) w |= m.find(what) != std::string::npos;
        return w;
    };
    const scene::Scene v = load(gltf_with(R"("KHR_materials_volume":{"thicknessFactor":1})"));
    CHECK(v.materials[0].ext.used == 0u);
    CHECK(warned(v, "KHR_materials_volume has no effect without KHR_materials_transmission"));
    const scene::Scene dn =
        load(gltf_with(R"("KHR_materials_transmission":{"transmissionFactor":1},"KHR_materials_dispersion":{"dispersion":1})"));
    CHECK(dn.materials[0].ext.used == X::kTransmission);
    CHECK(warned(dn, "KHR_materials_dispersion needs KHR_materials_volume"));

    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_transmission":{"transmissionFactor":2})")),
                      Contains("'coat'") && Contains("transmissionFactor") && Contains("[0"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_volume":{"attenuationDistance":0})")),
                      Contains("'coat'") && Contains("attenuationDistance must be greater than 0"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_volume":{"thicknessFactor":-1})")),
                      Contains("'coat'") && Contains("thicknessFactor"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_iridescence":{"iridescenceIor":0.5})")),
                      Contains("'coat'") && Contains("iridescenceIor"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_dispersion":{"dispersion":-0.1})")), Contains("'coat'") && Contains("dispersion"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_anisotropy":{"anisotropyStrength":1.5})")),
                      Contains("'coat'") && Contains("anisotropyStrength"));
}

TEST_CASE("KHR_materials_diffuse_transmission: values, defaults, textures and ranges named by file, material and field",
          "[gltf][material-ext]") {
    using Catch::Matchers::Contains;
    using X = scene::MaterialExtensions;
    const std::string dt = R"("KHR_materials_diffuse_transmission")";
    const scene::Scene s = load(gltf_with(
        R"("KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":0.25,"diffuseTransmissionColorFactor":[1,0.9,0.85]})", dt,
        dt));
    const X& e = s.materials[0].ext;
    CHECK(e.used == X::kDiffuseTransmission);
    CHECK(e.diffuse_transmission == 0.25f);
    CHECK(e.diffuse_transmission_color == glm::vec3(1.0f, 0.9f, 0.85f));
    CHECK(!e.diffuse_transmission_tex.valid());
    CHECK(s.warnings.empty());  // supported: required is no error, optional no warning

    // The text's defaults: factor 0 (the core material: no bit, so the material pays nothing),
    // colour white.
    const scene::Scene d = load(gltf_with(R"("KHR_materials_diffuse_transmission":{})", dt));
    CHECK(d.materials[0].ext.used == 0u);
    CHECK(d.materials[0].ext.diffuse_transmission == 0.0f);
    CHECK(d.materials[0].ext.diffuse_transmission_color == glm::vec3(1.0f));
    CHECK(d.warnings.empty());

    // Textures: a textureInfo each (the factor's A channel, the colour's sRGB RGB), with texCoord
    // and KHR_texture_transform.
    const std::string textured =
        R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_materials_diffuse_transmission","KHR_texture_transform"],)"
        R"("images":[{"uri":"data:image/png;base64,)" +
        scene::test::base64(scene::test::tiny_png()) +
        R"("}],)"
        R"("textures":[{"source":0}],)"
        R"("materials":[{"name":"leaf","extensions":{"KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":1,)"
        R"("diffuseTransmissionTexture":{"index":0,"texCoord":1},)"
        R"("diffuseTransmissionColorTexture":{"index":0,"extensions":{"KHR_texture_transform":{"offset":[0.5,0.25]}}}}}}]})";
    const scene::Scene t = load(textured);
    const X& te = t.materials[0].ext;
    CHECK(te.used == X::kDiffuseTransmission);
    CHECK(te.diffuse_transmission_tex.valid());
    CHECK(te.diffuse_transmission_tex.texcoord == 1);
    CHECK(te.diffuse_transmission_color_tex.valid());
    CHECK(te.diffuse_transmission_color_tex.transform.offset == glm::vec2(0.5f, 0.25f));

    // Bad values: each error names the file, the material, the extension and the field.
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":1.5})")),
                      Contains("ext.gltf") && Contains("'coat'") &&
                          Contains("KHR_materials_diffuse_transmission diffuseTransmissionFactor") && Contains("[0"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":-0.1})")),
                      Contains("ext.gltf") && Contains("diffuseTransmissionFactor"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":"half"})")),
                      Contains("'coat'") && Contains("diffuseTransmissionFactor is not a number"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_diffuse_transmission":{"diffuseTransmissionColorFactor":[1,2,0]})")),
                      Contains("'coat'") && Contains("diffuseTransmissionColorFactor[1]"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_diffuse_transmission":{"diffuseTransmissionColorFactor":[1,1]})")),
                      Contains("'coat'") && Contains("diffuseTransmissionColorFactor must be an array of 3"));
    CHECK_THROWS_WITH(
        load(gltf_with(R"("KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":1,"diffuseTransmissionTexture":{"index":3}})")),
        Contains("'coat'") && Contains("KHR_materials_diffuse_transmission diffuseTransmissionTexture") && Contains("index out of range"));

    // KHR_materials_volume entered through the diffuse BTDF (no KHR_materials_transmission): a
    // volume, silently; with a factor of 0 it is ignored with the warning; a scattering volume
    // needs transmission (not yet through diffuse transmission), so volume_scatter warns.
    const std::string vol = R"(,"KHR_materials_volume":{"thicknessFactor":1,"attenuationDistance":2,"attenuationColor":[0.5,0.5,0.5]})";
    const std::string used = dt + R"(,"KHR_materials_volume","KHR_materials_volume_scatter")";
    const scene::Scene v = load(gltf_with(R"("KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":1})" + vol, used));
    CHECK(v.materials[0].ext.used == (X::kDiffuseTransmission | X::kVolume));
    CHECK(v.warnings.empty());
    const scene::Scene v0 = load(gltf_with(R"("KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":0})" + vol, used));
    CHECK(v0.materials[0].ext.used == 0u);
    REQUIRE(v0.warnings.size() == 1);
    CHECK_THAT(v0.warnings[0],
               Contains("KHR_materials_volume has no effect without KHR_materials_transmission or KHR_materials_diffuse_transmission"));
    const scene::Scene vs = load(gltf_with(R"("KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":1})" + vol +
                                               R"(,"KHR_materials_volume_scatter":{"multiscatterColorFactor":[0.5,0.5,0.5]})",
                                           used));
    CHECK(vs.materials[0].ext.used == (X::kDiffuseTransmission | X::kVolume));
    REQUIRE(vs.warnings.size() == 1);
    CHECK_THAT(vs.warnings[0], Contains("KHR_materials_volume_scatter has no effect"));
}

TEST_CASE("KHR_materials_volume_scatter: values, defaults, the older field name, ranges and the volume it needs", "[gltf][material-ext]") {
    using Catch::Matchers::Contains;
    using X = scene::MaterialExtensions;
    const std::string volume = R"("KHR_materials_transmission":{"transmissionFactor":1},"KHR_materials_volume":{"thicknessFactor":0.5},)";
    const std::string used = R"("KHR_materials_transmission","KHR_materials_volume","KHR_materials_volume_scatter")";
    const scene::Scene s = load(gltf_with(
        volume + R"("KHR_materials_volume_scatter":{"multiscatterColorFactor":[0.572,0.227,0.075],"scatterAnisotropy":-0.3})", used));
    const X& e = s.materials[0].ext;
    CHECK(e.used == (X::kTransmission | X::kVolume | X::kVolumeScatter));
    CHECK(e.multiscatter_color == glm::vec3(0.572f, 0.227f, 0.075f));
    CHECK(e.scatter_anisotropy == -0.3f);
    CHECK(s.warnings.empty());  // supported: no "ignored" warning
    // The schema's older name of the colour reads the same; both at once is an error.
    const scene::Scene o = load(gltf_with(volume + R"("KHR_materials_volume_scatter":{"multiscatterColor":[1,0.5,0.25]})"));
    CHECK(o.materials[0].ext.multiscatter_color == glm::vec3(1.0f, 0.5f, 0.25f));
    CHECK(o.materials[0].ext.scatter_anisotropy == 0.0f);  // the default: isotropic
    CHECK_THROWS_WITH(
        load(gltf_with(volume + R"("KHR_materials_volume_scatter":{"multiscatterColor":[1,1,1],"multiscatterColorFactor":[1,1,1]})")),
        Contains("'coat'") && Contains("both multiscatterColorFactor and multiscatterColor"));
    // The default colour 0 is single-scatter albedo 0: the absorbing volume alone, no bit.
    CHECK(load(gltf_with(volume + R"("KHR_materials_volume_scatter":{})")).materials[0].ext.used == (X::kTransmission | X::kVolume));
    // Ranges: the colour in [0, 1], g in [-1, 1] (the schema), numbers only.
    CHECK_THROWS_WITH(load(gltf_with(volume + R"("KHR_materials_volume_scatter":{"multiscatterColorFactor":[0.5,1.5,0]})")),
                      Contains("'coat' KHR_materials_volume_scatter multiscatterColorFactor[1]") && Contains("[0, 1"));
    CHECK_THROWS_WITH(load(gltf_with(volume + R"("KHR_materials_volume_scatter":{"scatterAnisotropy":-1.01})")),
                      Contains("'coat' KHR_materials_volume_scatter scatterAnisotropy") && Contains("[-1"));
    CHECK_THROWS_WITH(load(gltf_with(volume + R"("KHR_materials_volume_scatter":{"scatterAnisotropy":"forward"})")),
                      Contains("scatterAnisotropy is not a number"));
    CHECK_THROWS_WITH(load(gltf_with(volume + R"("KHR_materials_volume_scatter":{"multiscatterColorFactor":[1,1]})")),
                      Contains("multiscatterColorFactor must be an array of 3"));
    CHECK(load(gltf_with(volume + R"("KHR_materials_volume_scatter":{"scatterAnisotropy":1})")).materials[0].ext.scatter_anisotropy ==
          1.0f);
    // Without a volume (no thickness, or no transmission) it has nothing to scatter in: a warning.
    for (const std::string& no_volume :
         {std::string(R"("KHR_materials_transmission":{"transmissionFactor":1},)"),
          std::string(R"("KHR_materials_transmission":{"transmissionFactor":1},"KHR_materials_volume":{},)")}) {
        const scene::Scene w = load(gltf_with(no_volume + R"("KHR_materials_volume_scatter":{"multiscatterColorFactor":[1,1,1]})"));
        CHECK((w.materials[0].ext.used & X::kVolumeScatter) == 0u);
        bool warned = false;
        for (const auto& m : w.warnings)
            warned |= m.find("KHR_materials_volume_scatter has no effect without KHR_materials_volume") != std::string::npos;
        CHECK(warned);
    }
}

TEST_CASE("material extensions: a value that is not a JSON object is an error for a supported extension and a warning for another",
          "[gltf][material-ext]") {
    using Catch::Matchers::Contains;
    // tinygltf drops such a member unseen; the loader finds it in the text and names it.
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_volume_scatter":[1,1,1])")),
                      Contains("ext.gltf") && Contains("material 'coat' KHR_materials_volume_scatter is not a JSON object"));
    CHECK_THROWS_WITH(load(gltf_with(R"("KHR_materials_clearcoat" : true)")), Contains("KHR_materials_clearcoat is not a JSON object"));
    const scene::Scene s = load(gltf_with(R"("VENDOR_materials_fancy":7,"KHR_materials_clearcoat":{"clearcoatFactor":1})"));
    bool warned = false;
    for (const auto& w : s.warnings)
        warned |= w.find("VENDOR_materials_fancy is not a JSON object") != std::string::npos && w.find("ignored") != std::string::npos;
    CHECK(warned);
    CHECK(s.materials[0].ext.clearcoat == 1.0f);  // the rest of the material loads
    // A string that only looks like such a member is no such member.
    const scene::Scene t = load(R"({"asset":{"version":"2.0","generator":"KHR_x: 1"},"materials":[{"name":"KHR_materials_y"}]})");
    CHECK(t.warnings.empty());
}
