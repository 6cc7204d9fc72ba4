#include "hm/renderer/shader_library.h"

#include <fstream>
#include <iterator>

#include "hm/rhi/shader_compiler.h"

namespace hm::shaders {
const std::vector<uint32_t>* builtin_shader(std::string_view name);
}

namespace hm::renderer {
namespace {

// Build-time variants (shaders/CMakeLists.txt VARIANTS): name, source, define.
struct Variant {
    const char *name, *source, *define;
};
constexpr Variant kVariants[] = {
    {"forward_ext.frag", "forward.frag", "HM_MATERIAL_EXT"},
    {"forward_transmission.frag", "forward.frag", "HM_MATERIAL_TRANSMISSION"},
    {"forward_ext_tex.frag", "forward.frag", "HM_MATERIAL_EXT_TEXTURES"},
    {"forward_transmission_tex.frag", "forward.frag", "HM_MATERIAL_TRANSMISSION_TEXTURES"},
    {"path_trace_ext.comp", "path_trace.comp", "HM_MATERIAL_EXT"},
    {"depth_prepass_gpu_cull.vert", "depth_prepass.vert", "HM_GPU_CULL"},
    {"forward_gpu_cull.vert", "forward.vert", "HM_GPU_CULL"},
    {"shadow_gpu_cull.vert", "shadow.vert", "HM_GPU_CULL"},
    {"forward_bindless.frag", "forward.frag", "HM_BINDLESS"},
    {"forward_ext_bindless.frag", "forward.frag", "HM_MATERIAL_EXT+HM_BINDLESS"},
    {"forward_transmission_bindless.frag", "forward.frag", "HM_MATERIAL_TRANSMISSION+HM_BINDLESS"},
    {"forward_ext_tex_bindless.frag", "forward.frag", "HM_MATERIAL_EXT_TEXTURES+HM_BINDLESS"},
    {"forward_transmission_tex_bindless.frag", "forward.frag", "HM_MATERIAL_TRANSMISSION_TEXTURES+HM_BINDLESS"},
    {"depth_prepass_bindless.frag", "depth_prepass.frag", "HM_BINDLESS"},
    {"depth_prepass_masked_bindless.frag", "depth_prepass_masked.frag", "HM_BINDLESS"},
    {"shadow_masked_bindless.frag", "shadow_masked.frag", "HM_BINDLESS"}};

// The shaders that sample the material textures (set 1): each has an HM_BINDLESS variant.
constexpr const char* kMaterialShaders[] = {
    "forward.frag",       "forward_ext.frag",          "forward_transmission.frag", "forward_ext_tex.frag", "forward_transmission_tex.frag",
    "depth_prepass.frag", "depth_prepass_masked.frag", "shadow_masked.frag"};

// The variant recompiled as glslang -D does: the define right after the #version line.
rhi::CompileResult compile_variant(const Variant& v, const std::filesystem::path& source_dir) {
    std::ifstream in(source_dir / v.source, std::ios::binary);
    if (!in) return {.error = (source_dir / v.source).string() + ": cannot read (source of the variant " + v.name + ")"};
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t eol = text.find('\n');
    // One define, or several joined by '+' (as in shaders/CMakeLists.txt).
    std::string defines;
    for (size_t at = 0; at != std::string::npos;) {
        const std::string_view all(v.define);
        const size_t plus = all.find('+', at);
        defines += "#define " + std::string(all.substr(at, plus == std::string::npos ? std::string::npos : plus - at)) + " 1\n";
        at = plus == std::string::npos ? plus : plus + 1;
    }
    text.insert(eol == std::string::npos ? text.size() : eol + 1, defines + "#line 2\n");
    return rhi::compile_glsl_source(text, rhi::stage_from_path(v.name), (source_dir / v.source).string() + " (" + v.define + ")",
                                    {source_dir / "common"});
}

}  // namespace

const rhi::Shader& ShaderLibrary::get(const std::string& name) {
    std::string file = name;
    if (bindless_)
        for (const char* m : kMaterialShaders)
            if (name == m) file = name.substr(0, name.size() - 5) + "_bindless.frag";
    auto it = shaders_.find(file);
    if (it != shaders_.end()) return *it->second;
    const auto* words = shaders::builtin_shader(file);
    if (!words) throw rhi::Error("ShaderLibrary: no shader named '" + file + "' in shaders/ (is it listed in shaders/CMakeLists.txt?)");
    auto shader = device_.create_shader({.stage = rhi::stage_from_path(file), .spirv = *words, .name = file});
    const rhi::Shader& ref = *shader;
    shaders_[file] = std::move(shader);
    return ref;
}

std::vector<std::string> ShaderLibrary::reload(const std::filesystem::path& source_dir) {
    std::vector<std::string> errors;
    bool changed = false;
    for (auto& [file, shader] : shaders_) {
        const Variant* variant = nullptr;
        for (const Variant& v : kVariants)
            if (file == v.name) variant = &v;
        auto result = variant ? compile_variant(*variant, source_dir) : rhi::compile_glsl_file(source_dir / file, {source_dir / "common"});
        if (!result.ok()) {
            errors.push_back(result.error);
            continue;
        }
        if (result.spirv == shader->spirv()) continue;
        try {
            shader = device_.create_shader({.stage = rhi::stage_from_path(file), .spirv = result.spirv, .name = file});
            changed = true;
        } catch (const std::exception& e) {
            errors.push_back(file + ": " + e.what());
        }
    }
    if (changed) ++generation_;
    return errors;
}

}  // namespace hm::renderer
