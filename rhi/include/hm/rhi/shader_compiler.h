// GLSL 4.60 -> SPIR-V through glslang, with #include resolved against include directories.
// Used at run time for hot reload and by tests; shipping shaders are compiled at build time by
// the same glslang (glslangValidator) and embedded (see shaders/CMakeLists.txt).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "hm/rhi/types.h"

namespace hm::rhi {

struct CompileResult {
    std::vector<uint32_t> spirv;  // empty on failure
    // On failure: "file:line: message" lines from the compiler, naming the file that failed.
    std::string error;
    bool ok() const { return !spirv.empty(); }
};

// Stage from the file extension: .vert .frag .comp
ShaderStage stage_from_path(const std::filesystem::path& path);

CompileResult compile_glsl_file(const std::filesystem::path& path, const std::vector<std::filesystem::path>& include_dirs);
CompileResult compile_glsl_source(const std::string& source, ShaderStage stage, const std::string& name,
                                  const std::vector<std::filesystem::path>& include_dirs);

}  // namespace hm::rhi
