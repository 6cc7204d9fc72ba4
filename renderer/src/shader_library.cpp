#include "hm/renderer/shader_library.h"

#include "hm/rhi/shader_compiler.h"

namespace hm::shaders {
const std::vector<uint32_t>* builtin_shader(std::string_view name);
}

namespace hm::renderer {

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
        auto result = rhi::compile_glsl_file(source_dir / file, {source_dir / "common"});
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
