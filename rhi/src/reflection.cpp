// SPIR-V reflection through SPIRV-Cross core, and the pipeline-layout check every backend runs
// at pipeline creation, so a shader/layout mismatch fails with a message instead of a driver
// crash or a silent black image.
#include "hm/rhi/reflection.h"
#include "hm/rhi/device.h"

#include <spirv_cross.hpp>

#include <functional>
#include <sstream>

namespace hm::rhi {
namespace {

TextureType texture_type_of(const spirv_cross::SPIRType& t) {
    if (t.image.dim == spv::DimCube) return TextureType::Cube;
    if (t.image.arrayed) return TextureType::Tex2DArray;
    return TextureType::Tex2D;
}

void collect(const spirv_cross::Compiler& c, const spirv_cross::SmallVector<spirv_cross::Resource>& list, BindingType type,
             std::vector<ReflectedBinding>& out) {
    for (const auto& r : list) {
        ReflectedBinding b;
        b.set = c.get_decoration(r.id, spv::DecorationDescriptorSet);
        b.binding = c.get_decoration(r.id, spv::DecorationBinding);
        b.type = type;
        const auto& t = c.get_type(r.type_id);
        if (type == BindingType::SampledTexture || type == BindingType::StorageTexture) {
            b.texture_type = texture_type_of(t);
            b.shadow = t.image.depth;
            b.array = !t.array.empty();
        }
        b.name = r.name.empty() ? c.get_name(r.base_type_id) : r.name;
        out.push_back(b);
    }
}

}  // namespace

ShaderReflection reflect(const std::vector<uint32_t>& spirv) {
    spirv_cross::Compiler c(spirv);
    // Only resources the entry point really uses: a shader may include bindings.glsl and
    // declare more than it touches, and the layout need not provide those.
    const auto res = c.get_shader_resources(c.get_active_interface_variables());
    ShaderReflection out;
    collect(c, res.uniform_buffers, BindingType::UniformBuffer, out.bindings);
    collect(c, res.storage_buffers, BindingType::StorageBuffer, out.bindings);
    collect(c, res.sampled_images, BindingType::SampledTexture, out.bindings);
    collect(c, res.storage_images, BindingType::StorageTexture, out.bindings);
    for (const auto& pc : res.push_constant_buffers)
        out.push_constant_size =
            std::max<uint32_t>(out.push_constant_size, uint32_t(c.get_declared_struct_size(c.get_type(pc.base_type_id))));
    if (c.get_execution_model() == spv::ExecutionModelGLCompute)
        for (uint32_t i = 0; i < 3; ++i) out.workgroup_size[i] = c.get_execution_mode_argument(spv::ExecutionModeLocalSize, i);
    // Accessed by the code the entry point reaches, not merely declared: glslang declares
    // gl_PointSize in every vertex shader's gl_PerVertex block.
    c.update_active_builtins();
    out.writes_point_size = c.has_active_builtin(spv::BuiltInPointSize, spv::StorageClassOutput);
    return out;
}

std::optional<ReflectedBlock> reflect_struct(const std::vector<uint32_t>& spirv, const std::string& type_name) {
    spirv_cross::Compiler c(spirv);
    const auto res = c.get_shader_resources();
    std::optional<ReflectedBlock> found;

    // Depth-first over every block reachable from a resource, so nested structs such as the
    // element type of `GPUMaterialData materials[]` are found by their own name.
    std::function<void(uint32_t, uint32_t)> visit = [&](uint32_t type_id, uint32_t stride) {
        if (found) return;
        const auto& t = c.get_type(type_id);
        if (t.basetype != spirv_cross::SPIRType::Struct) return;
        if (c.get_name(t.self) == type_name) {
            ReflectedBlock b;
            b.name = type_name;
            b.size = stride ? stride : uint32_t(c.get_declared_struct_size(t));
            for (uint32_t i = 0; i < t.member_types.size(); ++i) {
                ReflectedMember m;
                m.name = c.get_member_name(t.self, i);
                m.offset = c.type_struct_member_offset(t, i);
                const auto& mt = c.get_type(t.member_types[i]);
                const bool runtime_array = !mt.array.empty() && mt.array.back() == 0;
                m.size = runtime_array ? 0 : uint32_t(c.get_declared_struct_member_size(t, i));
                b.members.push_back(m);
            }
            found = b;
            return;
        }
        for (uint32_t i = 0; i < t.member_types.size(); ++i) {
            const auto& mt = c.get_type(t.member_types[i]);
            const uint32_t member_stride = mt.array.empty() ? 0 : c.type_struct_member_array_stride(t, i);
            visit(t.member_types[i], member_stride);
        }
    };
    for (const auto* list : {&res.uniform_buffers, &res.storage_buffers, &res.push_constant_buffers})
        for (const auto& r : *list) visit(r.base_type_id, 0);
    return found;
}

void validate_layout(const std::string& shader_name, ShaderStage stage, const std::vector<uint32_t>& spirv,
                     const PipelineLayoutDesc& layout) {
    ShaderReflection refl;
    try {
        refl = reflect(spirv);
    } catch (const std::exception& e) {
        throw Error(ErrorCode::Misuse, shader_name + ": not valid SPIR-V (" + e.what() + ")");
    }
    for (const auto& b : refl.bindings) {
        std::ostringstream where;
        where << shader_name << " (" << to_string(stage) << "): '" << b.name << "' at set " << b.set << ", binding " << b.binding << " ("
              << to_string(b.type) << ")";
        if (b.set >= layout.groups.size() || layout.groups[b.set] == nullptr)
            throw Error(ErrorCode::Misuse, where.str() + " has no bind group layout at set " + std::to_string(b.set) +
                                               " in the pipeline layout; add one to PipelineLayoutDesc::groups");
        const auto& entries = layout.groups[b.set]->desc().entries;
        const BindingLayoutEntry* e = nullptr;
        for (const auto& x : entries)
            if (x.binding == b.binding) e = &x;
        const std::string group_name = layout.groups[b.set]->name();
        if (!e)
            throw Error(ErrorCode::Misuse, where.str() + " is not in bind group layout '" + group_name + "'; add the binding to its desc");
        if (e->type != b.type)
            throw Error(ErrorCode::Misuse, where.str() + " is declared as " + to_string(e->type) + " in bind group layout '" + group_name +
                                               "'; the shader and the layout must agree");
        if (!(e->stages & stage))
            throw Error(ErrorCode::Misuse, where.str() + " is used by the " + to_string(stage) + " stage, but bind group layout '" +
                                               group_name + "' does not list that stage");
        if (b.array != (e->array_count > 0))
            throw Error(ErrorCode::Misuse,
                        where.str() +
                            (b.array ? " is a texture array in the shader but not in" : " is one texture in the shader but an array in") +
                            " bind group layout '" + group_name + "'; set BindingLayoutEntry::array_count to match");
        if ((b.type == BindingType::SampledTexture || b.type == BindingType::StorageTexture) && e->texture_type != b.texture_type)
            throw Error(ErrorCode::Misuse, where.str() + " is a " + to_string(b.texture_type) + " texture in the shader but a " +
                                               to_string(e->texture_type) + " texture in bind group layout '" + group_name + "'");
    }
    if (refl.push_constant_size > layout.push_constant_size)
        throw Error(ErrorCode::Misuse, shader_name + " (" + to_string(stage) + "): push-constant block is " +
                                           std::to_string(refl.push_constant_size) + " bytes but the pipeline layout declares " +
                                           std::to_string(layout.push_constant_size) + "; raise PipelineLayoutDesc::push_constant_size");
}

}  // namespace hm::rhi
