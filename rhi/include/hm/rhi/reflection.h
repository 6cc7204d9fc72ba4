// SPIR-V reflection (SPIRV-Cross core): what resources a shader uses, the layout of its blocks,
// and the check that a pipeline layout provides exactly what the shader declares.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hm/rhi/types.h"

namespace hm::rhi {

struct ReflectedBinding {
    uint32_t set = 0;
    uint32_t binding = 0;
    BindingType type = BindingType::UniformBuffer;
    TextureType texture_type = TextureType::Tex2D;  // for textures
    bool shadow = false;                            // depth-compare sampler in the shader
    bool array = false;                             // an array of textures (`sampler2D t[]`)
    std::string name;                               // block or variable name
};

struct ReflectedMember {
    std::string name;
    uint32_t offset = 0;
    uint32_t size = 0;  // declared size (arrays: whole array)
};

struct ReflectedBlock {
    std::string name;   // block type name, e.g. "GlobalUBO"
    uint32_t size = 0;  // declared size
    std::vector<ReflectedMember> members;
};

struct ShaderReflection {
    std::vector<ReflectedBinding> bindings;
    uint32_t push_constant_size = 0;  // 0 if none
    std::array<uint32_t, 3> workgroup_size{1, 1, 1};
    bool writes_point_size = false;  // a vertex shader whose entry point writes gl_PointSize
};

ShaderReflection reflect(const std::vector<uint32_t>& spirv);

// Layout of a uniform/storage/push-constant block type, by the block's type name (or its
// struct member type name for arrays of structs such as `GPUInstanceData instances[]`).
std::optional<ReflectedBlock> reflect_struct(const std::vector<uint32_t>& spirv, const std::string& type_name);

// Throws rhi::Error if `layout` does not provide every binding the shader uses with the same
// type, or if the push-constant block is larger than the layout's. The message names the
// shader, the set, the binding, and both types.
void validate_layout(const std::string& shader_name, ShaderStage stage, const std::vector<uint32_t>& spirv,
                     const PipelineLayoutDesc& layout);

}  // namespace hm::rhi
