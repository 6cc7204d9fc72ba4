// The glslang front end: GLSL 4.60 with #include -> SPIR-V 1.5 for Vulkan 1.2+ semantics.
#include "hm/rhi/shader_compiler.h"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>

#include <fstream>
#include <mutex>
#include <sstream>

namespace hm::rhi {
namespace fs = std::filesystem;

namespace {

// glslang needs one process-wide initialisation; finalisation at exit is harmless to skip.
void ensure_glslang() {
    static std::once_flag once;
    std::call_once(once, [] { glslang::InitializeProcess(); });
}

bool read_file(const fs::path& path, std::string& out) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    out = ss.str();
    return true;
}

// Resolves "#include "x.glsl"" first next to the including file, then in the include dirs.
class Includer final : public glslang::TShader::Includer {
public:
    Includer(fs::path source_dir, std::vector<fs::path> dirs) : source_dir_(std::move(source_dir)), dirs_(std::move(dirs)) {}

    IncludeResult* includeLocal(const char* header, const char* includer, size_t depth) override {
        fs::path base = (includer && *includer) ? fs::path(includer).parent_path() : source_dir_;
        if (auto* r = try_open(base / header)) return r;
        return includeSystem(header, includer, depth);
    }
    IncludeResult* includeSystem(const char* header, const char*, size_t) override {
        for (const auto& dir : dirs_)
            if (auto* r = try_open(dir / header)) return r;
        return nullptr;  // glslang reports "cannot find include file" with file:line
    }
    void releaseInclude(IncludeResult* result) override {
        if (!result) return;
        delete static_cast<std::string*>(result->userData);
        delete result;
    }

private:
    IncludeResult* try_open(const fs::path& p) {
        auto* content = new std::string;
        if (!read_file(p, *content)) {
            delete content;
            return nullptr;
        }
        return new IncludeResult(p.string(), content->data(), content->size(), content);
    }
    fs::path source_dir_;
    std::vector<fs::path> dirs_;
};

EShLanguage to_glslang(ShaderStage s) {
    switch (s) {
        case kStageVertex: return EShLangVertex;
        case kStageFragment: return EShLangFragment;
        case kStageCompute: return EShLangCompute;
        default: throw Error("compile_glsl: a shader has exactly one stage");
    }
}

}  // namespace

ShaderStage stage_from_path(const fs::path& path) {
    const auto ext = path.extension().string();
    if (ext == ".vert") return kStageVertex;
    if (ext == ".frag") return kStageFragment;
    if (ext == ".comp") return kStageCompute;
    throw Error(path.string() + ": unknown shader stage for extension '" + ext + "' (use .vert, .frag or .comp)");
}

CompileResult compile_glsl_source(const std::string& source, ShaderStage stage, const std::string& name,
                                  const std::vector<fs::path>& include_dirs) {
    ensure_glslang();
    CompileResult result;
    const EShLanguage lang = to_glslang(stage);
    glslang::TShader shader(lang);
    const char* text = source.c_str();
    const char* names = name.c_str();
    shader.setStringsWithLengthsAndNames(&text, nullptr, &names, 1);
    shader.setEnvInput(glslang::EShSourceGlsl, lang, glslang::EShClientVulkan, 100);
    shader.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_2);
    shader.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_5);
    Includer includer(fs::path(name).parent_path(), include_dirs);
    const auto messages = static_cast<EShMessages>(EShMsgSpvRules | EShMsgVulkanRules);
    if (!shader.parse(GetDefaultResources(), 460, false, messages, includer)) {
        result.error = shader.getInfoLog();
        if (result.error.empty()) result.error = name + ": compilation failed";
        return result;
    }
    glslang::TProgram program;
    program.addShader(&shader);
    if (!program.link(messages)) {
        result.error = name + ": link failed: " + program.getInfoLog();
        return result;
    }
    glslang::SpvOptions options;
    options.generateDebugInfo = false;
    options.disableOptimizer = true;  // identical output to glslangValidator -V at build time
    glslang::GlslangToSpv(*program.getIntermediate(lang), result.spirv, &options);
    if (result.spirv.empty()) result.error = name + ": SPIR-V generation produced no code";
    return result;
}

CompileResult compile_glsl_file(const fs::path& path, const std::vector<fs::path>& include_dirs) {
    std::string source;
    if (!read_file(path, source)) return CompileResult{{}, path.string() + ": cannot open shader source file"};
    return compile_glsl_source(source, stage_from_path(path), path.string(), include_dirs);
}

}  // namespace hm::rhi
