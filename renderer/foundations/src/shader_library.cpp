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
constexpr Variant kVariants[] = {{"forward_ext.frag", "forward.frag", "HM_MATERIAL_EXT"},
                                 {"forward_transmission.frag", "forward.frag", "HM_MATERIAL_TRANSMISSION"},
                                 {"forward_ext_tex.frag", "forward.frag", "HM_MATERIAL_EXT_TEXTURES"},
                                 {"forward_transmission_tex.frag", "forward.frag", "HM_MATERIAL_TRANSMISSION_TEXTURES"},
                                 {"path_trace_ext.comp", "path_trace.comp", "HM_MATERIAL_EXT"},
                                 {"depth_prepass_gpu_cull.vert", "depth_prepass.vert", "HM_GPU_CULL"},
                                 {"forward_gpu_cull.vert", "forward.vert", "HM_GPU_CULL"},
                                 {"shadow_gpu_cull.vert", "shadow.vert", "HM_GPU_CULL"}};

// The variant recompiled as glslang -D does: the define right after the #version line.
rhi::CompileResult compile_variant(const Variant& v, const std::filesystem::path& source_dir) {
    std::ifstream in(source_dir / v.source, std::ios::binary);
    if (!in) return {.error = (source_dir / v.source).string() + ": cannot read (source of the variant " + v.name + ")"};
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t eol = text.find('\n');
    text.insert(eol == std::string::npos ? text.size() : eol + 1, std::string("#define ") + v.define + " 1\n#line 2\n");
    return rhi::compile_glsl_source(text, rhi::stage_from_path(v.name), (source_dir / v.source).string() + " (" + v.define + ")",
                                    {source_dir / "common"});
}

}  // namespace

const rhi::Shader& ShaderLibrary::get(const std::string& file) {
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
