// The GL backend's bindless path in GLSL (issue 31, docs/binding-model.md), without a device: the
// one SPIR-V of each HM_BINDLESS shader, translated for a layout whose material textures are an
// array, declares that array as a storage buffer of ARB_bindless_texture handles at the array's
// SSBO binding point, keeps every access as SPIRV-Cross writes it, and is GLSL 4.50 that glslang
// (the reference front end) compiles. llvmpipe has no ARB_bindless_texture, so this is what runs
// of that path here; the images are compared on a GL that has it (bench/run_device.sh parity).
#include <catch2/catch.hpp>

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>

#include <mutex>
#include <string>
#include <string_view>

#include "gl_translate.h"
#include "hm/rhi/device.h"
#include "hm/rhi/reflection.h"

namespace hm::shaders {
const std::vector<uint32_t>* builtin_shader(std::string_view name);
const std::vector<uint32_t>* test_shader(std::string_view name);
}  // namespace hm::shaders

using namespace hm;

namespace {

// The flattening of docs/binding-model.md written out for the shader's own bindings (sets in
// order, bindings in order, one counter per GL namespace), with `arrays` saying whether a
// texture array takes an SSBO point (the bindless rule) or, wrongly, a texture unit.
gl::SlotTable slots_for(const std::vector<uint32_t>& spirv, bool arrays_as_handles = true) {
    std::vector<rhi::ReflectedBinding> b = rhi::reflect(spirv).bindings;
    std::sort(b.begin(), b.end(), [](const auto& x, const auto& y) { return std::tie(x.set, x.binding) < std::tie(y.set, y.binding); });
    gl::SlotTable t;
    for (const rhi::ReflectedBinding& r : b) {
        const bool handles = r.array && arrays_as_handles;
        uint32_t& counter = r.type == rhi::BindingType::UniformBuffer              ? t.ubo_count
                            : r.type == rhi::BindingType::StorageBuffer || handles ? t.ssbo_count
                            : r.type == rhi::BindingType::SampledTexture           ? t.texture_count
                                                                                   : t.image_count;
        t.entries.push_back({r.set, r.binding, r.type, counter++, handles});
    }
    return t;
}

// glslang's verdict on `glsl` as a GL fragment shader ("" when it compiles).
std::string glslang_errors(const std::string& glsl) {
    static std::once_flag once;
    std::call_once(once, [] { glslang::InitializeProcess(); });
    glslang::TShader shader(EShLangFragment);
    const char* src = glsl.c_str();
    shader.setStrings(&src, 1);
    if (shader.parse(GetDefaultResources(), 450, ECoreProfile, false, false, EShMsgDefault)) return "";
    return shader.getInfoLog();
}

size_t count(const std::string& s, const std::string& what) {
    size_t n = 0;
    for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
    return n;
}

}  // namespace

TEST_CASE("GL bindless: a texture array becomes ARB_bindless_texture handles that glslang compiles, and a mismatched layout is named",
          "[gl][bindless]") {
    for (const char* name :
         {"forward_bindless.frag", "forward_ext_tex_bindless.frag", "depth_prepass_masked_bindless.frag", "shadow_masked_bindless.frag"}) {
        INFO(name);
        const std::vector<uint32_t>* spirv = shaders::builtin_shader(name);
        REQUIRE(spirv != nullptr);
        const gl::SlotTable slots = slots_for(*spirv);
        const gl::SlotAssignment* array = slots.find(1, 0);
        REQUIRE(array != nullptr);
        REQUIRE(array->handles);
        const gl::TranslatedShader t = gl::translate_to_glsl(name, rhi::kStageFragment, *spirv, slots);
        INFO(t.glsl.substr(0, 600));
        CHECK(count(t.glsl, "#extension GL_ARB_bindless_texture : require") == 1);
        CHECK(count(t.glsl, "layout(std430, binding = " + std::to_string(array->slot) +
                                ") readonly buffer HmTextureHandles_1_0 { sampler2D material_textures[]; };") == 1);
        CHECK(count(t.glsl, "uniform sampler2D material_textures") == 0);  // SPIRV-Cross's declaration is gone
        CHECK(count(t.glsl, "nonuniformEXT") == 0);                        // no GLSL 4.50 spelling
        CHECK(count(t.glsl, "material_textures[") >= 2);                   // the accesses stay
        // The array's (set, binding) is used: the pipeline binds the group's handle buffer.
        CHECK(std::find(t.used.begin(), t.used.end(), std::pair<uint32_t, uint32_t>{1, 0}) != t.used.end());
        CHECK(glslang_errors(t.glsl) == "");
    }

    // The conformance case's array (set 0, fragment-chosen elements) likewise.
    const std::vector<uint32_t>* array = shaders::test_shader("texture_array.frag");
    REQUIRE(array != nullptr);
    const gl::TranslatedShader a = gl::translate_to_glsl("texture_array.frag", rhi::kStageFragment, *array, slots_for(*array));
    CHECK(count(a.glsl, "layout(std430, binding = 0) readonly buffer HmTextureHandles_0_0 { sampler2D u_textures[]; };") == 1);
    CHECK(glslang_errors(a.glsl) == "");

    // Shaders without texture arrays translate as before.
    const std::vector<uint32_t>* groups = shaders::builtin_shader("forward.frag");
    REQUIRE(groups != nullptr);
    const gl::TranslatedShader t = gl::translate_to_glsl("forward.frag", rhi::kStageFragment, *groups, slots_for(*groups));
    CHECK(count(t.glsl, "GL_ARB_bindless_texture") == 0);
    CHECK(count(t.glsl, "HmTextureHandles") == 0);
    CHECK(count(t.glsl, "uniform sampler2D base_color_tex;") == 1);
    CHECK(glslang_errors(t.glsl) == "");

    // The shader's array where the layout has one texture: refused, naming shader and binding.
    const std::vector<uint32_t>* bindless = shaders::builtin_shader("forward_bindless.frag");
    REQUIRE(bindless != nullptr);
    REQUIRE_THROWS_WITH(gl::translate_to_glsl("forward_bindless.frag", rhi::kStageFragment, *bindless, slots_for(*bindless, false)),
                        Catch::Contains("shader 'forward_bindless.frag' declares set 1 binding 0 ('material_textures') as a texture array "
                                        "but the layout says one texture"));
}
