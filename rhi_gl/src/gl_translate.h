// SPIR-V -> GLSL 4.50 with SPIRV-Cross, and the (set, binding) -> GL slot flattening.
//
// GL has no descriptor sets: UBO binding points, texture units, image units and SSBO binding
// points are four separate flat namespaces. The rule (docs/binding-model.md):
//   walk the pipeline layout's groups in set order and each group's entries in binding order;
//   every entry takes the next free slot of its kind's namespace, starting at 0.
//   The push-constant block takes the UBO slot right after the layout's UBOs
//   (push_constant_ubo == number of UniformBuffer entries in the whole layout).
// Shaders are translated per pipeline because the slot of (set, binding) depends on the
// whole layout, which is only known at pipeline creation.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gl_api.h"
#include "hm/rhi/types.h"

namespace hm::gl {

struct SlotAssignment {
    uint32_t set = 0;
    uint32_t binding = 0;
    rhi::BindingType type = rhi::BindingType::UniformBuffer;
    uint32_t slot = 0;
};

struct SlotTable {
    std::vector<SlotAssignment> entries;  // walk order
    uint32_t ubo_count = 0;
    uint32_t ssbo_count = 0;
    uint32_t texture_count = 0;
    uint32_t image_count = 0;
    uint32_t push_constant_ubo = 0;

    const SlotAssignment* find(uint32_t set, uint32_t binding) const;
};

SlotTable build_slot_table(const rhi::PipelineLayoutDesc& layout);

// Returns GLSL 450 for `spirv` with every resource binding rewritten to its GL slot. Throws
// rhi::Error naming the shader if SPIRV-Cross refuses it or a resource has no slot.
std::string translate_to_glsl(const std::string& shader_name, rhi::ShaderStage stage, const std::vector<uint32_t>& spirv,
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
