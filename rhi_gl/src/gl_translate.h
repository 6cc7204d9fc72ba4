// SPIR-V -> GLSL 4.50 with SPIRV-Cross, and the (set, binding) -> GL slot flattening.
//
// GL has no descriptor sets: UBO binding points, texture units, image units and SSBO binding
// points are four separate flat namespaces. The rule (docs/binding-model.md):
//   walk the pipeline layout's groups in set order and each group's entries in binding order;
//   every entry takes the next free slot of its kind's namespace, starting at 0.
// The push-constant block takes no slot: it becomes a plain uniform struct (`hm_push`), set
// member by member with glProgramUniform* (PushMember), which is what a direct GL loop does.
// A texture array (BindingLayoutEntry::array_count, GL_ARB_bindless_texture only) takes an SSBO
// binding point: the bind group's storage buffer of resident texture handles, which the GLSL
// declares as a buffer block of samplers in place of SPIRV-Cross's `uniform sampler2D t[]`.
// Shaders are translated per pipeline because the slot of (set, binding) depends on the
// whole layout, which is only known at pipeline creation.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "gl_api.h"
#include "hm/rhi/types.h"

namespace hm::gl {

struct SlotAssignment {
    uint32_t set = 0;
    uint32_t binding = 0;
    rhi::BindingType type = rhi::BindingType::UniformBuffer;
    uint32_t slot = 0;
    // A SampledTexture array: `slot` is an SSBO binding point holding 64-bit texture handles.
    bool handles = false;
};

struct SlotTable {
    std::vector<SlotAssignment> entries;  // walk order
    uint32_t ubo_count = 0;
    uint32_t ssbo_count = 0;
    uint32_t texture_count = 0;
    uint32_t image_count = 0;

    const SlotAssignment* find(uint32_t set, uint32_t binding) const;
};

SlotTable build_slot_table(const rhi::PipelineLayoutDesc& layout);

// One member of the push-constant block, which the GLSL declares as `uniform HmPush hm_push;`
// (a uniform struct: GL has no push constants). Its bytes in the push-constant range go to the
// uniform `name` with the glProgramUniform* call of its type: the values are copied, not converted.
struct PushMember {
    enum class Kind : uint8_t { Float, Int, Uint };
    std::string name;     // for glGetUniformLocation: "hm_push.m1_draw", arrays "hm_push.m0_w[0]"
    uint32_t offset = 0;  // byte offset in the push-constant range (SPIR-V Offset)
    Kind kind = Kind::Float;
    uint32_t columns = 1;  // > 1: a matrix of that many columns
    uint32_t rows = 1;     // components of a vector, rows of a matrix
    bool row_major = false;
    uint32_t matrix_stride = 0;  // bytes between columns (rows when row_major); matrices only
    uint32_t array_size = 1;
    uint32_t array_stride = 0;  // bytes between elements; arrays only
    // Bytes it covers in the push-constant range, from `offset`.
    uint32_t extent() const;
};

struct TranslatedShader {
    std::string glsl;
    std::vector<PushMember> push;  // empty when the shader declares no push-constant block
    // (set, binding) of every resource the entry point uses: only those are bound at a draw.
    std::vector<std::pair<uint32_t, uint32_t>> used;
    // The entry point uses a storage buffer or image that SPIR-V does not mark NonWritable
    // (GLSL `readonly`): its stores need a glMemoryBarrier before a later command reads them.
    bool writes_storage = false;
};

// Returns GLSL 450 for `spirv` with every resource binding rewritten to its GL slot, and the
// push-constant members. Throws rhi::Error naming the shader if SPIRV-Cross refuses it, a
// resource has no slot or a push-constant member has a type GL uniforms cannot hold as is.
TranslatedShader translate_to_glsl(const std::string& shader_name, rhi::ShaderStage stage, const std::vector<uint32_t>& spirv,
                                   const SlotTable& slots);

struct GlslStage {
    GLenum type = 0;  // GL_VERTEX_SHADER ...
    std::string shader_name;
    std::string source;
};

// Compiles and links; throws rhi::Error with the shader name, GL's info log and the generated
// GLSL lines the log points at. The returned program is owned by the caller. `retrievable`:
// link with GL_PROGRAM_BINARY_RETRIEVABLE_HINT (for the program cache).
GLuint build_program(const GlApi& gl, const std::string& pipeline_name, const std::vector<GlslStage>& stages, bool retrievable = false);

// HM_GL_DUMP_SHADERS=<dir>: writes each generated GLSL to <dir>/<pipeline>.<shader>.glsl so a
// porter can read exactly what GL compiled.
void dump_glsl_if_requested(const std::string& pipeline_name, const GlslStage& stage);

}  // namespace hm::gl
