// The bindless material path (issue 31, docs/binding-model.md): on a device with texture
// arrays (DeviceInfo::bindless: SwiftShader, NVIDIA) every material texture sits in one array
// that GPUMaterialData's indices select, and the frame equals the per-material-group frame
// byte for byte; elsewhere the renderer stays on groups and bindless is a named error. Bad
// indices are refused at load on both paths.
#include <catch2/catch.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include "harness.h"
#include "render_scene.h"
#include "skip.h"
#include "hm/renderer/gpu_scene.h"
#include "hm/renderer/renderer.h"
#include "hm/scene/builtin_scenes.h"
#include "hm/scene/geometry.h"

using namespace hm;

namespace {

// The demo scene (checker torus with a normal map, alpha-masked grille, shadows) with the torus
// also sampling occlusion through a second sampler and emissive from the grille's image: five
// slots in use, two samplers, an index in the emissive half of the packed pair. The torus also
// has a clearcoat (factor, roughness and normal textures) and a sheen (colour texture from the
// grille's image through the second sampler: a pair only an extension texture uses), so the
// extension textures (set 3 on groups) are array elements on the bindless path.
scene::Scene textured_scene() {
    scene::Scene s = scene::make_demo_scene();
    s.samplers.push_back({.mag_filter = scene::Filter::Nearest, .min_filter = scene::Filter::Nearest});
    for (auto& m : s.materials)
        if (m.name == "checker torus") {
            m.occlusion = m.base_color;
            m.occlusion.sampler = 1;
            m.occlusion_strength = 0.8f;
            m.emissive_tex = m.base_color;
            m.emissive_tex.image = 2;
            m.emissive = glm::vec3(0.2f, 0.1f, 0.0f);
            using E = scene::MaterialExtensions;
            m.ext.used |= E::kClearcoat | E::kSheen;
            m.ext.clearcoat = 0.8f;
            m.ext.clearcoat_roughness = 0.4f;
            m.ext.clearcoat_tex = m.base_color;
            m.ext.clearcoat_roughness_tex = m.occlusion;
            m.ext.clearcoat_normal_tex = m.normal;
            m.ext.sheen_color = glm::vec3(0.6f, 0.5f, 0.9f);
            m.ext.sheen_roughness = 0.5f;
            m.ext.sheen_color_tex = m.emissive_tex;
            m.ext.sheen_color_tex.sampler = 1;
        }
    return s;
}

test::Image render_with(rhi::Device& d, renderer::BindingPath path, const scene::Scene& s, bool& bindless, uint32_t& slots) {
    renderer::Renderer r(d, path);
    r.set_scene(s);
    bindless = r.bindless();
    slots = r.gpu_scene()->bindless_textures();
    // The torus samples its five extension textures through set 3 on both paths (on bindless
    // set 3 is the transforms alone, one group for the scene).
    const renderer::GpuScene& g = *r.gpu_scene();
    CHECK(g.material_ext_textures() == ((1u << renderer::kExtTexClearcoat) | (1u << renderer::kExtTexClearcoatRoughness) |
                                        (1u << renderer::kExtTexClearcoatNormal) | (1u << renderer::kExtTexSheenColor)));
    uint32_t with_set3 = 0;
    for (uint32_t m = 0; m <= s.materials.size(); ++m) with_set3 += g.material_ext_texture_group(m) != nullptr ? 1u : 0u;
    CHECK(with_set3 == 1);
    auto out = d.create_texture(
        {.format = rhi::Format::RGBA8_SRGB, .width = 96, .height = 64, .usage = rhi::kTextureRenderTarget, .name = "output"});
    r.render(test::scene_camera(s, 96, 64), {}, *out);
    return test::read_image(d, *out);
}

}  // namespace

TEST_CASE("bindless material and extension textures draw the image of per-material groups, byte for byte", "[bindless]") {
    auto d = test::make_device(test::backend_under_test());
    if (!d->info().bindless) {
        // GL without the extension (llvmpipe): "no GL_ARB_bindless_texture".
        test::skip("no texture arrays (DeviceInfo::bindless false: " +
                   (d->info().bindless_note.empty() ? std::string("the backend has none") : d->info().bindless_note) +
                   "): the renderer draws with groups only here");
        return;
    }
    const scene::Scene s = textured_scene();
    bool bindless = false;
    uint32_t slots = 0;
    const test::Image groups = render_with(*d, renderer::BindingPath::Groups, s, bindless, slots);
    CHECK_FALSE(bindless);
    CHECK(slots == 0);
    const test::Image array = render_with(*d, renderer::BindingPath::Bindless, s, bindless, slots);
    CHECK(bindless);
    // The two stand-ins, then (checker, 0), (normal, 0), (checker, 1), (cut-out, 0), and the
    // sheen colour's (cut-out, 1); the clearcoat textures reuse the torus's pairs.
    CHECK(slots == 7);
    REQUIRE(groups.bytes.size() == array.bytes.size());
    CHECK(groups.bytes == array.bytes);
    // Not an empty frame: the textured torus and the grille are in view.
    size_t lit = 0;
    for (uint32_t y = 0; y < groups.height; ++y)
        for (uint32_t x = 0; x < groups.width; ++x) lit += groups.channel(x, y, 0) + groups.channel(x, y, 1) > 0.05f;
    CHECK(lit > groups.width * groups.height / 8);
    test::require_no_messages(*d, "bindless frame");
}

TEST_CASE("the binding path follows the device, and bindless without texture arrays is a named error", "[bindless][contract]") {
    auto d = test::make_device(test::backend_under_test());
    renderer::Renderer automatic(*d);
    CHECK(automatic.bindless() == d->info().bindless);
    INFO(automatic.binding_reason());
    CHECK(automatic.binding_reason().find(d->info().bindless ? "bindless" : "material groups") == 0);
    if (d->info().bindless) {
        CHECK_FALSE(renderer::Renderer(*d, renderer::BindingPath::Groups).bindless());
    } else {
        try {
            renderer::Renderer r(*d, renderer::BindingPath::Bindless);
            FAIL("a bindless renderer was made on a device without texture arrays");
        } catch (const rhi::Error& e) {
            CHECK(e.code() == rhi::ErrorCode::Unsupported);
            CHECK(e.feature() == "bindless texture arrays");
            CHECK(std::string(e.what()).find("--binding groups") != std::string::npos);
        }
    }
}

TEST_CASE("without texture arrays the renderer names what the device lacks and draws with material groups", "[bindless]") {
    auto d = test::make_device(test::backend_under_test());
    if (d->info().bindless) {
        test::skip("the device has texture arrays (" + d->info().bindless_note + "): the byte-for-byte case compares the two paths");
        return;
    }
    CHECK(d->info().max_bindless_textures == 0);
    // llvmpipe lists neither GL_ARB_bindless_texture nor GL_NV_gpu_shader5; lavapipe has no
    // descriptor indexing (PLATFORM.md).
    const rhi::Backend backend = d->info().backend;
    if (d->info().software && (backend == rhi::Backend::GL || backend == rhi::Backend::Vulkan))
        CHECK(d->info().bindless_note == (backend == rhi::Backend::GL ? "no GL_ARB_bindless_texture" : "no descriptor indexing"));
    const scene::Scene s = textured_scene();
    renderer::Renderer r(*d);
    INFO(r.binding_reason());
    const std::string lacks =
        d->info().bindless_note.empty() ? "the backend has no texture arrays" : "the device has " + d->info().bindless_note;
    CHECK(r.binding_reason().find("material groups: " + lacks + " (DeviceInfo::bindless false)") == 0);
    // The groups frame itself: on GL, whose bindless path is new (issue 31); every other
    // renderer test draws it on Vulkan.
    if (backend != rhi::Backend::GL) return;
    bool bindless = true;
    uint32_t slots = 1;
    const test::Image img = render_with(*d, renderer::BindingPath::Auto, s, bindless, slots);
    CHECK_FALSE(bindless);
    CHECK(slots == 0);
    size_t lit = 0;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x) lit += img.channel(x, y, 0) + img.channel(x, y, 1) > 0.05f;
    CHECK(lit > img.width * img.height / 8);
    test::require_no_messages(*d, "groups frame");
}

TEST_CASE("a texture index past the images or a material index past the materials is refused at load", "[bindless][contract]") {
    auto d = test::make_device(test::backend_under_test());
    for (const auto path : {renderer::BindingPath::Groups, renderer::BindingPath::Auto}) {
        renderer::Renderer r(*d, path);
        scene::Scene bad_image = scene::make_demo_scene();
        bad_image.materials[0].emissive_tex.image = int(bad_image.images.size()) + 4;
        const std::string material0 = "material 0 '" + bad_image.materials[0].name + "': emissive texture is image " +
                                      std::to_string(bad_image.images.size() + 4) + ", past the scene's " +
                                      std::to_string(bad_image.images.size()) + " images";
        REQUIRE_THROWS_WITH(r.set_scene(bad_image), Catch::Contains(material0));
        scene::Scene bad_material = scene::make_demo_scene();
        const int mesh = bad_material.instances[0].mesh;  // the first instance's: the first one checked
        bad_material.meshes[mesh].primitives[0].material = int(bad_material.materials.size()) + 2;
        REQUIRE_THROWS_WITH(r.set_scene(bad_material),
                            Catch::Contains("mesh " + std::to_string(mesh) + " primitive 0 has material " +
                                            std::to_string(bad_material.materials.size() + 2) + ", past the scene's " +
                                            std::to_string(bad_material.materials.size()) + " materials"));
        CHECK(r.gpu_scene() == nullptr);  // nothing half-built became current
    }
}
