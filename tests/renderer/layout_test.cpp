// The C++ mirrors in gpu_data.h agree with shaders/common/bindings.glsl: size and every member
// offset, read back from the SPIR-V the build produced (SPIRV-Cross reflection).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdio>

#include "hm/renderer/gpu_data.h"
#include "hm/renderer/gpu_scene.h"
#include "hm/renderer/shader_library.h"
#include "hm/renderer/skin_data.h"
#include "hm/rhi/reflection.h"
#include "spirv-tools/optimizer.hpp"

namespace hm::shaders {
const std::vector<uint32_t>* builtin_shader(std::string_view name);
}

using namespace hm;

namespace {

const rhi::ReflectedMember& member(const rhi::ReflectedBlock& b, const std::string& name) {
    for (const auto& m : b.members)
        if (m.name == name) return m;
    FAIL("member " << name << " not found in " << b.name);
    throw std::logic_error("unreachable");
}

rhi::ReflectedBlock block(const char* shader, const char* type) {
    const auto* spirv = shaders::builtin_shader(shader);
    REQUIRE(spirv);
    auto b = rhi::reflect_struct(*spirv, type);
    INFO(type << " in " << shader);
    REQUIRE(b.has_value());
    return *b;
}

}  // namespace

#define CHECK_OFFSET(block, Type, field) CHECK(member(block, #field).offset == offsetof(Type, field))

TEST_CASE("GPUInstanceData matches the shader", "[layout]") {
    const auto b = block("forward.vert", "GPUInstanceData");
    CHECK(b.size == sizeof(renderer::GPUInstanceData));
    CHECK_OFFSET(b, renderer::GPUInstanceData, model);
    CHECK_OFFSET(b, renderer::GPUInstanceData, normal_matrix);
    CHECK_OFFSET(b, renderer::GPUInstanceData, material_index);
    CHECK_OFFSET(b, renderer::GPUInstanceData, det_sign);
    CHECK_OFFSET(b, renderer::GPUInstanceData, flags);
}

TEST_CASE("GPUMaterialData matches the shader", "[layout]") {
    const auto b = block("forward.frag", "GPUMaterialData");
    CHECK(b.size == sizeof(renderer::GPUMaterialData));
    CHECK(b.size == 80);
    CHECK_OFFSET(b, renderer::GPUMaterialData, base_color_factor);
    CHECK_OFFSET(b, renderer::GPUMaterialData, emissive_factor);
    CHECK_OFFSET(b, renderer::GPUMaterialData, metallic_factor);
    CHECK_OFFSET(b, renderer::GPUMaterialData, roughness_factor);
    CHECK_OFFSET(b, renderer::GPUMaterialData, normal_scale);
    CHECK_OFFSET(b, renderer::GPUMaterialData, occlusion_strength);
    CHECK_OFFSET(b, renderer::GPUMaterialData, alpha_cutoff);
    CHECK_OFFSET(b, renderer::GPUMaterialData, flags);
    CHECK_OFFSET(b, renderer::GPUMaterialData, base_color_tex);
    CHECK_OFFSET(b, renderer::GPUMaterialData, normal_tex);
    CHECK_OFFSET(b, renderer::GPUMaterialData, metallic_roughness_tex);
    CHECK_OFFSET(b, renderer::GPUMaterialData, occlusion_emissive_tex);
}

TEST_CASE("GPUDirectionalLight and GlobalUBO match the shader", "[layout]") {
    const auto l = block("forward.frag", "GPUDirectionalLight");
    CHECK(l.size == sizeof(renderer::GPUDirectionalLight));
    CHECK_OFFSET(l, renderer::GPUDirectionalLight, direction_intensity);
    CHECK_OFFSET(l, renderer::GPUDirectionalLight, color_shadow);
    const auto g = block("forward.frag", "GlobalUBO");
    CHECK(g.size == sizeof(renderer::GlobalUBO));
    using renderer::GlobalUBO;
    CHECK_OFFSET(g, GlobalUBO, view);
    CHECK_OFFSET(g, GlobalUBO, projection);
    CHECK_OFFSET(g, GlobalUBO, view_projection);
    CHECK_OFFSET(g, GlobalUBO, inv_view_projection);
    CHECK_OFFSET(g, GlobalUBO, camera_position);
    CHECK_OFFSET(g, GlobalUBO, screen_size);
    CHECK_OFFSET(g, GlobalUBO, lights);
    CHECK_OFFSET(g, GlobalUBO, cascade_view_projection);
    CHECK_OFFSET(g, GlobalUBO, cascade_splits);
    CHECK_OFFSET(g, GlobalUBO, cascade_texel_world);
    CHECK_OFFSET(g, GlobalUBO, shadow_params);
    CHECK_OFFSET(g, GlobalUBO, ambient);
    CHECK_OFFSET(g, GlobalUBO, exposure);
    CHECK_OFFSET(g, GlobalUBO, light_count);
    CHECK_OFFSET(g, GlobalUBO, debug_mode);
    CHECK_OFFSET(g, GlobalUBO, feature_flags);
    CHECK_OFFSET(g, GlobalUBO, ibl_rotation);
    CHECK_OFFSET(g, GlobalUBO, ibl_intensity);
    CHECK_OFFSET(g, GlobalUBO, shadow_light);
    CHECK_OFFSET(g, GlobalUBO, tonemap_operator);
    CHECK_OFFSET(g, GlobalUBO, ibl_sh);
    CHECK_OFFSET(g, GlobalUBO, ao_params);
    CHECK_OFFSET(g, GlobalUBO, contact_params);
    CHECK_OFFSET(g, GlobalUBO, punctual);
    CHECK_OFFSET(g, GlobalUBO, punctual_shadow_params);
    CHECK_OFFSET(g, GlobalUBO, punctual_shadow_vp);
}

TEST_CASE("GPUPunctualLight matches the forward and path-tracing shaders", "[layout]") {
    for (const char* shader : {"forward.frag", "path_trace.comp", "light_cull.comp"}) {
        const auto l = block(shader, "GPUPunctualLight");
        CHECK(l.size == sizeof(renderer::GPUPunctualLight));
        CHECK_OFFSET(l, renderer::GPUPunctualLight, position_range);
        CHECK_OFFSET(l, renderer::GPUPunctualLight, direction_type);
        CHECK_OFFSET(l, renderer::GPUPunctualLight, color_intensity);
        CHECK_OFFSET(l, renderer::GPUPunctualLight, cone);
    }
}

TEST_CASE("push-constant blocks fit the RHI limit", "[layout]") {
    const auto b = block("shadow.vert", "ShadowPush");
    CHECK(b.size == sizeof(renderer::ShadowPush));
    CHECK(b.size <= rhi::kMaxPushConstantBytes);
}

TEST_CASE("PathTracePush matches the path tracer's push-constant block", "[layout]") {
    const auto b = block("path_trace.comp", "PtPush");
    CHECK(b.size == sizeof(renderer::PathTracePush));
    CHECK(b.size <= rhi::kMaxPushConstantBytes);
    CHECK_OFFSET(b, renderer::PathTracePush, camera);
    CHECK_OFFSET(b, renderer::PathTracePush, background);
    CHECK_OFFSET(b, renderer::PathTracePush, counts);
    CHECK_OFFSET(b, renderer::PathTracePush, env);
    CHECK_OFFSET(b, renderer::PathTracePush, params);
    CHECK_OFFSET(b, renderer::PathTracePush, bases);
    CHECK_OFFSET(b, renderer::PathTracePush, probe_origin);
    CHECK_OFFSET(b, renderer::PathTracePush, probe_step);
}

TEST_CASE("GPUProbeGridHeader is the header of forward.frag's probe buffer", "[layout]") {
    const auto b = block("forward.frag", "ProbeBuffer");
    CHECK(member(b, "probe_grid").offset == 0);
    CHECK(member(b, "probe_sh").offset == sizeof(renderer::GPUProbeGridHeader));
}

TEST_CASE("GPUTextureTransforms matches the shader", "[layout]") {
    const auto b = block("forward.frag", "GPUTextureTransforms");
    CHECK(b.size == sizeof(renderer::GPUTextureTransforms));
    CHECK_OFFSET(b, renderer::GPUTextureTransforms, rows);
}

TEST_CASE("GPUMaterialExt matches the forward pass's (extension, transmission) and the path tracer's material-extension variants",
          "[layout]") {
    for (const char* shader : {"forward_ext.frag", "forward_transmission.frag", "path_trace_ext.comp"}) {
        INFO(shader);
        const auto b = block(shader, "GPUMaterialExt");
        CHECK(b.size == sizeof(renderer::GPUMaterialExt));
        CHECK_OFFSET(b, renderer::GPUMaterialExt, specular_color);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, sheen);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, ior);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, clearcoat);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, clearcoat_roughness);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, flags);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, attenuation);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, transmission);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, thickness);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, dispersion);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, iridescence);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, iridescence_ior);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, iridescence_thickness_min);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, iridescence_thickness_max);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, anisotropy);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, anisotropy_direction);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, textures);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, diffuse_transmission);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, scatter);
        CHECK_OFFSET(b, renderer::GPUMaterialExt, texture_slots);
    }
    // The base variant has no extension record at all: scenes without extensions pay nothing.
    const auto* base = shaders::builtin_shader("forward.frag");
    REQUIRE(base);
    CHECK_FALSE(rhi::reflect_struct(*base, "GPUMaterialExt").has_value());
}

TEST_CASE("the extension-texture variant's set 3 is the layout GpuScene binds, and only it has one", "[layout]") {
    const auto b = block("forward_ext_tex.frag", "GPUExtTextureTransforms");
    CHECK(b.size == sizeof(renderer::GPUExtTextureTransforms));
    CHECK_OFFSET(b, renderer::GPUExtTextureTransforms, rows);
    const auto ext_record = block("forward_ext_tex.frag", "GPUMaterialExt");  // the record the textures multiply
    CHECK(ext_record.size == sizeof(renderer::GPUMaterialExt));
    CHECK(member(ext_record, "textures").offset == offsetof(renderer::GPUMaterialExt, textures));

    const rhi::BindGroupLayoutDesc want = renderer::material_ext_texture_layout_desc();
    const rhi::ShaderReflection tex = rhi::reflect(*shaders::builtin_shader("forward_ext_tex.frag"));
    std::vector<rhi::ReflectedBinding> set3;
    uint32_t textures = 0;
    for (const auto& r : tex.bindings) {
        if (r.set == 3) set3.push_back(r);
        if (r.type == rhi::BindingType::SampledTexture) ++textures;
    }
    CHECK(set3.size() == want.entries.size());
    for (const auto& e : want.entries) {
        INFO("set 3 binding " << e.binding);
        const auto it = std::find_if(set3.begin(), set3.end(), [&](const rhi::ReflectedBinding& r) { return r.binding == e.binding; });
        REQUIRE(it != set3.end());
        CHECK(it->type == e.type);
    }
    // The fragment stage's texture units: llvmpipe's GL has 32 per stage, lavapipe 32 samplers.
    const rhi::ShaderReflection base = rhi::reflect(*shaders::builtin_shader("forward.frag"));
    const auto base_textures = std::count_if(base.bindings.begin(), base.bindings.end(),
                                             [](const rhi::ReflectedBinding& r) { return r.type == rhi::BindingType::SampledTexture; });
    std::printf("[layout] forward_ext_tex.frag samples %u textures (forward.frag: %zu)\n", textures, size_t(base_textures));
    CHECK(textures == uint32_t(base_textures) + renderer::kMaterialExtTextureCount);
    CHECK(textures <= 32u);
    // The other variants declare no set 3: a material without extension textures binds none.
    for (const char* shader : {"forward.frag", "forward_ext.frag"}) {
        INFO(shader);
        const auto r = rhi::reflect(*shaders::builtin_shader(shader));
        CHECK(std::none_of(r.bindings.begin(), r.bindings.end(), [](const rhi::ReflectedBinding& x) { return x.set == 3; }));
    }
    // The bindless variants sample the extension textures from the scene's array (set 1): their
    // set 3 is the transforms alone, the layout GpuScene's one group follows.
    const rhi::BindGroupLayoutDesc bindless_want = renderer::material_ext_texture_layout_desc(true);
    REQUIRE(bindless_want.entries.size() == 1);
    for (const char* shader : {"forward_ext_tex_bindless.frag", "forward_transmission_tex_bindless.frag"}) {
        INFO(shader);
        const auto r = rhi::reflect(*shaders::builtin_shader(shader));
        std::vector<rhi::ReflectedBinding> s3;
        for (const auto& x : r.bindings)
            if (x.set == 3) s3.push_back(x);
        REQUIRE(s3.size() == 1);
        CHECK(s3[0].binding == bindless_want.entries[0].binding);
        CHECK(s3[0].type == rhi::BindingType::StorageBuffer);
        const auto rec = block(shader, "GPUMaterialExt");
        CHECK(rec.size == sizeof(renderer::GPUMaterialExt));
        CHECK_OFFSET(rec, renderer::GPUMaterialExt, texture_slots);
    }
}

TEST_CASE("GPUSkinJob and GPUSkinPush match skinning.comp", "[layout]") {
    const auto j = block("skinning.comp", "GPUSkinJob");
    CHECK(j.size == sizeof(renderer::GPUSkinJob));
    using renderer::GPUSkinJob;
    CHECK_OFFSET(j, GPUSkinJob, vertex_count);
    CHECK_OFFSET(j, GPUSkinJob, src_vertex);
    CHECK_OFFSET(j, GPUSkinJob, dst_vertex);
    CHECK_OFFSET(j, GPUSkinJob, influence_offset);
    CHECK_OFFSET(j, GPUSkinJob, influences);
    CHECK_OFFSET(j, GPUSkinJob, joint_offset);
    CHECK_OFFSET(j, GPUSkinJob, target_offset);
    CHECK_OFFSET(j, GPUSkinJob, target_count);
    CHECK_OFFSET(j, GPUSkinJob, weight_offset);
    const auto p = block("skinning.comp", "GPUSkinPush");
    CHECK(p.size == sizeof(renderer::GPUSkinPush));
    CHECK_OFFSET(p, renderer::GPUSkinPush, groups);
}

namespace {

// SPIR-V opcodes of specialisation constants (OpSpecConstantTrue .. OpSpecConstantOp).
size_t spec_constants(const std::vector<uint32_t>& words) {
    size_t n = 0;
    for (size_t i = 5; i < words.size(); i += words[i] >> 16)
        if (const uint32_t op = words[i] & 0xFFFFu; op >= 48 && op <= 52) ++n;
    return n;
}

// Words after SPIRV-Tools' performance passes (inlining, constant propagation, dead code): what
// a driver's compiler keeps of the module.
size_t optimized_words(const std::vector<uint32_t>& words) {
    spvtools::Optimizer opt(SPV_ENV_UNIVERSAL_1_5);
    opt.RegisterPerformancePasses();
    std::vector<uint32_t> out;
    spvtools::OptimizerOptions options;
    options.set_run_validator(false);
    REQUIRE(opt.Run(words.data(), words.size(), &out, options));
    return out.size();
}

}  // namespace

TEST_CASE("forward_ext.frag specialised to a material's lobes keeps only their code", "[layout]") {
    // Issue 34: the extension variant cost a fixed 34-48 % of the forward pass on an H200 before
    // it evaluated a lobe; ForwardPass specialises hm_ext_lobes (constant 0) to the batch's flags.
    const auto& words = *shaders::builtin_shader("forward_ext.frag");
    REQUIRE(spec_constants(words) > 0);
    const uint32_t kUnlit = 1u << 2, kSheen = 1u << 4, kAll = 0xFFFFFFFFu;  // MATEXT_* (material_ext.glsl)
    const auto unlit = renderer::specialize_spirv(words, {{0u, kUnlit}}, "forward_ext.frag");
    const auto sheen = renderer::specialize_spirv(words, {{0u, kSheen}}, "forward_ext.frag");
    const auto all = renderer::specialize_spirv(words, {{0u, kAll}}, "forward_ext.frag");
    CHECK(spec_constants(unlit) == 0);  // frozen: no backend sees a specialisation constant
    const size_t n_unlit = optimized_words(unlit), n_sheen = optimized_words(sheen), n_all = optimized_words(all);
    std::printf("[layout] forward_ext.frag after dead-code removal: unlit %zu words, sheen %zu, every lobe %zu\n", n_unlit, n_sheen, n_all);
    CHECK(n_unlit * 10 < n_all * 7);  // SPIRV-Tools 2023.1: 49 % of every lobe's
    CHECK(n_sheen < n_all);
    CHECK(n_unlit < n_sheen);
    // A constant the module does not have is a clear error naming the shader.
    CHECK_THROWS_WITH(renderer::specialize_spirv(words, {{7u, 1u}}, "forward_ext.frag"),
                      Catch::Contains("forward_ext.frag has no specialisation constant 7"));
}
