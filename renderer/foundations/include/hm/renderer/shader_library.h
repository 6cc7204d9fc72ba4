// The pass shaders: SPIR-V compiled at build time and embedded (hm_shaders), or recompiled at
// run time from shaders/ for hot reload. A shader that fails to compile keeps its previous
// working version; the failure (file:line and the compiler's message) is returned.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hm/rhi/device.h"

namespace hm::renderer {

class ShaderLibrary {
public:
    explicit ShaderLibrary(rhi::Device& device) : device_(device) {}

    // The shader of a file name ("forward.frag"); throws rhi::Error for an unknown name.
    const rhi::Shader& get(const std::string& file);
    // The same shader with its specialisation constants (SPIR-V SpecId -> value) frozen to
    // constants (SPIRV-Tools), made once per set of values: every backend then compiles only the
    // code those values reach (forward.frag's hm_ext_lobes, issue 34). Throws rhi::Error naming
    // the shader when SPIRV-Tools refuses it.
    using Specialization = std::map<uint32_t, uint32_t>;
    const rhi::Shader& get(const std::string& file, const Specialization& values);

    // Recompiles every shader loaded so far from `source_dir` (with source_dir/common for
    // includes). Returns the compile errors; shaders that failed keep their old code. Bumps
    // generation() when anything changed, which tells passes to rebuild their pipelines.
    std::vector<std::string> reload(const std::filesystem::path& source_dir);
    uint64_t generation() const { return generation_; }
    // The bindless path (BindingPath): get() of a shader that samples material textures gives
    // its HM_BINDLESS variant ("forward.frag" -> "forward_bindless.frag"), one source for both.
    void set_bindless(bool on) { bindless_ = on; }
    bool bindless() const { return bindless_; }

private:
    bool bindless_ = false;
    rhi::Device& device_;
    std::map<std::string, std::unique_ptr<rhi::Shader>> shaders_;
    std::map<std::pair<std::string, Specialization>, std::unique_ptr<rhi::Shader>> specialized_;  // by file (after bindless) and values
    uint64_t generation_ = 0;
};

// `words` with the specialisation constants named in `values` (SpecId -> value) set and every
// specialisation constant frozen into a plain constant, its operations folded (SPIRV-Tools).
// Throws rhi::Error naming `name` for a SpecId the module does not have.
std::vector<uint32_t> specialize_spirv(const std::vector<uint32_t>& words, const ShaderLibrary::Specialization& values,
                                       const std::string& name);

}  // namespace hm::renderer
