#include "hm/renderer/shader_library.h"

#include <fstream>
#include <iterator>
#include <set>
#include <unordered_map>

#include "hm/rhi/shader_compiler.h"
#include "spirv-tools/optimizer.hpp"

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

std::vector<uint32_t> specialize_spirv(const std::vector<uint32_t>& words, const ShaderLibrary::Specialization& values,
                                       const std::string& name) {
    // Every SpecId asked for must be in the module (SPIRV-Tools would skip a missing one).
    constexpr uint32_t kOpDecorate = 71, kDecorationSpecId = 1;
    std::set<uint32_t> ids;
    for (size_t i = 5; i < words.size();) {
        const uint32_t count = words[i] >> 16;
        if (count == 0 || i + count > words.size())
            throw rhi::Error("ShaderLibrary: " + name + ": malformed SPIR-V at word " + std::to_string(i));
        if ((words[i] & 0xFFFFu) == kOpDecorate && count == 4 && words[i + 2] == kDecorationSpecId) ids.insert(words[i + 3]);
        i += count;
    }
    for (const auto& [id, value] : values)
        if (!ids.count(id)) throw rhi::Error("ShaderLibrary: " + name + " has no specialisation constant " + std::to_string(id));
    std::unordered_map<uint32_t, std::string> defaults;
    for (const auto& [id, value] : values) defaults[id] = std::to_string(value);
    spvtools::Optimizer opt(SPV_ENV_UNIVERSAL_1_5);
    std::string messages;
    opt.SetMessageConsumer(
        [&](spv_message_level_t, const char*, const spv_position_t&, const char* m) { messages += std::string(m) + "; "; });
    opt.RegisterPass(spvtools::CreateSetSpecConstantDefaultValuePass(defaults));
    opt.RegisterPass(spvtools::CreateFreezeSpecConstantValuePass());
    opt.RegisterPass(spvtools::CreateFoldSpecConstantOpAndCompositePass());
    std::vector<uint32_t> out;
    spvtools::OptimizerOptions options;
    options.set_run_validator(false);  // glslang's output, validated where it was compiled
    if (!opt.Run(words.data(), words.size(), &out, options)) throw rhi::Error("ShaderLibrary: cannot specialise " + name + ": " + messages);
    return out;
}

namespace {

std::string describe(const ShaderLibrary::Specialization& values) {
    std::string s;
    for (const auto& [id, value] : values) s += (s.empty() ? " [" : ", ") + std::to_string(id) + "=" + std::to_string(value);
    return s.empty() ? s : s + "]";
}

}  // namespace

const rhi::Shader& ShaderLibrary::get(const std::string& name, const Specialization& values) {
    const rhi::Shader& base = get(name);  // the bindless variant where that is on
    const std::string file = base.name();
    auto key = std::make_pair(file, values);
    auto it = specialized_.find(key);
    if (it != specialized_.end()) return *it->second;
    auto shader = device_.create_shader(
        {.stage = base.stage(), .spirv = specialize_spirv(base.spirv(), values, file), .name = file + describe(values)});
    const rhi::Shader& ref = *shader;
    specialized_[std::move(key)] = std::move(shader);
    return ref;
}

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
    if (changed) {
        ++generation_;
        specialized_.clear();  // made again from the new code on the next get (the passes rebuild their pipelines)
    }
    return errors;
}

}  // namespace hm::renderer
