// SPIR-V rewrites for Tint's reader (spirv_bridge.h). Works on the instruction stream: a word
// count and opcode per instruction (SPIR-V 1.x, section 2.3), then SPIRV-Tools' duplicate
// removal, since a pointer type moved from PushConstant to Uniform may now repeat one.
#include "spirv_bridge.h"

#include <spirv-tools/optimizer.hpp>
#include <functional>
#include <string>

#include "hm/rhi/types.h"

namespace hm::webgpu {
namespace {

constexpr uint32_t kOpFunction = 54, kOpEntryPoint = 15, kOpTypePointer = 32, kOpVariable = 59, kOpDecorate = 71;
constexpr uint32_t kDecorationBinding = 33, kDecorationDescriptorSet = 34, kDecorationNonWritable = 24, kDecorationNonReadable = 25;
constexpr uint32_t kDecorationArrayStride = 6, kDecorationMatrixStride = 7, kDecorationOffset = 35, kOpTypeRuntimeArray = 29,
                   kStorageStorageBuffer = 12;
constexpr uint32_t kStoragePushConstant = 9, kStorageUniform = 2, kStorageInput = 1, kStorageOutput = 3, kStoragePrivate = 6,
                   kStorageFunction = 7;
constexpr uint32_t kSpirv13 = 0x00010300;
constexpr uint32_t kOpLoad = 61, kOpCopyObject = 83, kOpFunctionCall = 57, kOpTypeStruct = 30, kOpTypeArray = 28,
                   kOpCompositeConstruct = 80, kOpCopyLogical = 400, kOpFunctionParameter = 55, kOpPhi = 245, kOpConstantTrue = 41,
                   kOpConstantFalse = 42, kOpFirstLogical = 164, kOpLastLogical = 191, kOpAny = 154, kOpAll = 155, kOpTypeBool = 20,
                   kOpImageFetch = 95, kOpImageRead = 98, kOpImageWrite = 99, kOpIsNan = 156, kOpIsInf = 157, kOpFUnordNotEqual = 183,
                   kOpFSub = 131, kOpLogicalNot = 168, kOpLogicalAnd = 167, kOpSelect = 169, kOpExtInst = 12, kOpFirstConvert = 109,
                   kOpLastArithmetic = 152, kOpVectorShuffle = 79;
constexpr uint32_t kExtendMask = 0x1000u | 0x2000u;
constexpr uint32_t kOpTypeInt = 21, kOpTypeSampledImage = 27, kOpTypeImage = 25, kSampledStorage = 2, kDimCube = 3, kDim2D = 1,
                   kImageFormatRgba8 = 4, kImageFormatRgba16f = 2, kImageFormatR8 = 15, kImageFormatRg8 = 13, kImageFormatRg16f = 7,
                   kImageFormatR16f = 9;
constexpr uint32_t kOpTypeVector = 23, kOpAccessChain = 65, kOpStore = 62, kOpConstant = 43, kOpMemberDecorate = 72,
                   kOpCompositeExtract = 81, kOpCompositeInsert = 82, kOpFNegate = 127;

constexpr size_t kHeaderWords = 5;

template <class F>
void for_each_instruction(std::vector<uint32_t>& words, F&& f) {
    for (size_t i = kHeaderWords; i < words.size();) {
        uint32_t count = words[i] >> 16;
        if (count == 0 || i + count > words.size())
            throw rhi::Error("WebGPU: malformed SPIR-V (instruction at word " + std::to_string(i) + ")");
        f(i, words[i] & 0xFFFFu, count);
        i += count;
    }
}

// Tint's reader (this Dawn) refuses SPIR-V 1.4 and later ("Produced invalid SPIRV"), and glslang
// writes 1.5 for Vulkan 1.2. The difference that matters for our shaders is the entry point's
// interface: from 1.4 it lists every global variable, before only Input and Output ones.
std::vector<uint32_t> to_spirv_13(std::vector<uint32_t> words) {
    if (words.size() < kHeaderWords || words[1] <= kSpirv13) return words;
    std::map<uint32_t, uint32_t> storage, result_type, constant, vector_size;
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> vector_of;  // (component, size) -> vector type
    uint32_t bool_type = 0;
    std::map<uint32_t, std::vector<uint32_t>> struct_members;
    std::map<uint32_t, std::pair<uint32_t, uint32_t>> array_of;  // array type -> (element, length id)
    for_each_instruction(words, [&](size_t i, uint32_t op, uint32_t count) {
        if (op == kOpVariable && count >= 4) storage[words[i + 2]] = words[i + 3];
        if ((op == kOpLoad || op == kOpCompositeExtract || op == kOpCopyObject || op == kOpFunctionCall || op == kOpAccessChain ||
             op == kOpFunctionParameter || op == kOpPhi || op == kOpConstantTrue || op == kOpConstantFalse ||
             (op >= kOpFirstLogical && op <= kOpLastLogical) || op == kOpAny || op == kOpAll || op == kOpExtInst ||
             (op >= kOpFirstConvert && op <= kOpLastArithmetic) || op == kOpVectorShuffle || op == kOpCompositeConstruct ||
             op == kOpSelect) &&
            count >= 3)
            result_type[words[i + 2]] = words[i + 1];
        if (op == kOpTypeBool) bool_type = words[i + 1];
        if (op == kOpTypeVector && count == 4)
            vector_of[{words[i + 2], words[i + 3]}] = words[i + 1], vector_size[words[i + 1]] = words[i + 3];
        if (op == kOpTypeStruct)
            struct_members[words[i + 1]] = std::vector<uint32_t>(words.begin() + ptrdiff_t(i + 2), words.begin() + ptrdiff_t(i + count));
        if (op == kOpTypeArray && count == 4) array_of[words[i + 1]] = {words[i + 2], words[i + 3]};
        if (op == kOpConstant && count == 4) constant[words[i + 2]] = words[i + 3];
    });
    uint32_t bound = words[3];
    // Boolean vector types an OpSelect splat needs and the module lacks (declared after OpTypeBool).
    std::vector<std::pair<uint32_t, uint32_t>> new_bool_vectors;  // (id, size)
    auto bool_vector = [&](uint32_t n) {
        auto it = vector_of.find({bool_type, n});
        if (it != vector_of.end()) return it->second;
        uint32_t id = bound++;
        vector_of[{bool_type, n}] = id;
        new_bool_vectors.push_back({id, n});
        return id;
    };
    std::vector<uint32_t> out(words.begin(), words.begin() + kHeaderWords);
    out[1] = kSpirv13;
    // OpCopyLogical (1.4) becomes member-wise extracts and constructs, recursively.
    std::function<uint32_t(uint32_t, uint32_t, uint32_t)> copy = [&](uint32_t to, uint32_t from, uint32_t value) -> uint32_t {
        if (to == from) return value;
        std::vector<uint32_t> to_members, from_members;
        if (struct_members.count(to)) {
            to_members = struct_members[to];
            from_members = struct_members[from];
        } else if (array_of.count(to)) {
            uint32_t n = constant[array_of[to].second];
            to_members.assign(n, array_of[to].first);
            from_members.assign(n, array_of[from].first);
        } else {
            throw rhi::Error("WebGPU: OpCopyLogical of a type the SPIR-V 1.3 rewrite does not know (id " + std::to_string(to) + ")");
        }
        std::vector<uint32_t> parts;
        for (uint32_t k = 0; k < to_members.size(); ++k) {
            uint32_t part = bound++;
            const uint32_t extract[] = {(5u << 16) | kOpCompositeExtract, from_members[k], part, value, k};
            out.insert(out.end(), std::begin(extract), std::end(extract));
            parts.push_back(copy(to_members[k], from_members[k], part));
        }
        uint32_t result = bound++;
        out.push_back((uint32_t(3 + parts.size()) << 16) | kOpCompositeConstruct);
        out.push_back(to);
        out.push_back(result);
        out.insert(out.end(), parts.begin(), parts.end());
        return result;
    };
    for_each_instruction(words, [&](size_t i, uint32_t op, uint32_t count) {
        // 1.4 allows NonWritable on function and private variables (glslang marks constant
        // arrays so); 1.3 does not.
        if (op == kOpDecorate && count == 3 && words[i + 2] == kDecorationNonWritable && storage.count(words[i + 1]) &&
            (storage[words[i + 1]] == kStorageFunction || storage[words[i + 1]] == kStoragePrivate))
            return;
        // 1.4's image operands SignExtend / ZeroExtend (glslang marks integer texel access).
        if ((op == kOpImageFetch || op == kOpImageRead) && count > 5) words[i + 5] &= ~kExtendMask;
        if (op == kOpImageWrite && count > 4) words[i + 4] &= ~kExtendMask;
        // WGSL has no isnan/isinf: x != x (unordered) is NaN; x - x is NaN for NaN and infinities.
        if (op == kOpIsNan && count == 4) {
            const uint32_t inst[] = {(5u << 16) | kOpFUnordNotEqual, words[i + 1], words[i + 2], words[i + 3], words[i + 3]};
            out.insert(out.end(), std::begin(inst), std::end(inst));
            return;
        }
        if (op == kOpIsInf && count == 4) {
            uint32_t type = words[i + 1], x = words[i + 3], ftype = result_type.count(x) ? result_type[x] : 0;
            if (!ftype) throw rhi::Error("WebGPU: isinf of a value whose type the SPIR-V rewrite does not know");
            uint32_t d = bound++, dn = bound++, xn = bound++, notn = bound++;
            const uint32_t inst[] = {(5u << 16) | kOpFSub,
                                     ftype,
                                     d,
                                     x,
                                     x,
                                     (5u << 16) | kOpFUnordNotEqual,
                                     type,
                                     dn,
                                     d,
                                     d,
                                     (5u << 16) | kOpFUnordNotEqual,
                                     type,
                                     xn,
                                     x,
                                     x,
                                     (4u << 16) | kOpLogicalNot,
                                     type,
                                     notn,
                                     xn,
                                     (5u << 16) | kOpLogicalAnd,
                                     type,
                                     words[i + 2],
                                     dn,
                                     notn};
            out.insert(out.end(), std::begin(inst), std::end(inst));
            return;
        }
        // 1.4 lets OpSelect pick whole vectors with a scalar condition; 1.3 needs a vector one.
        if (op == kOpSelect && count == 6 && vector_size.count(words[i + 1]) && result_type.count(words[i + 3]) &&
            result_type[words[i + 3]] == bool_type) {
            uint32_t n = vector_size[words[i + 1]], bv = bool_vector(n), splat = bound++;
            out.push_back(((3 + n) << 16) | kOpCompositeConstruct);
            out.push_back(bv);
            out.push_back(splat);
            for (uint32_t k = 0; k < n; ++k) out.push_back(words[i + 3]);
            const uint32_t inst[] = {(6u << 16) | kOpSelect, words[i + 1], words[i + 2], splat, words[i + 4], words[i + 5]};
            out.insert(out.end(), std::begin(inst), std::end(inst));
            return;
        }
        if (op == kOpCopyLogical && count == 4) {
            uint32_t to = words[i + 1], result = words[i + 2], value = words[i + 3];
            uint32_t built = copy(to, result_type.at(value), value);
            const uint32_t alias[] = {(4u << 16) | kOpCopyObject, to, result, built};
            out.insert(out.end(), std::begin(alias), std::end(alias));
            return;
        }
        if (op != kOpEntryPoint) {
            out.insert(out.end(), words.begin() + ptrdiff_t(i), words.begin() + ptrdiff_t(i + count));
            return;
        }
        // Execution model, function id, the name (a nul-terminated string in words), interface ids.
        size_t name_end = i + 3;
        while (name_end < i + count && (words[name_end] >> 24) != 0) ++name_end;
        ++name_end;
        std::vector<uint32_t> inst(words.begin() + ptrdiff_t(i), words.begin() + ptrdiff_t(name_end));
        for (size_t k = name_end; k < i + count; ++k) {
            uint32_t sc = storage.count(words[k]) ? storage[words[k]] : kStorageInput;
            if (sc == kStorageInput || sc == kStorageOutput) inst.push_back(words[k]);
        }
        inst[0] = (uint32_t(inst.size()) << 16) | kOpEntryPoint;
        out.insert(out.end(), inst.begin(), inst.end());
    });
    if (!new_bool_vectors.empty()) {
        // After OpTypeBool, so every use follows the declaration.
        std::vector<uint32_t> decls;
        for (auto [id, n] : new_bool_vectors) decls.insert(decls.end(), {(4u << 16) | kOpTypeVector, id, bool_type, n});
        for (size_t i = kHeaderWords; i < out.size(); i += out[i] >> 16)
            if ((out[i] & 0xFFFFu) == kOpTypeBool) {
                out.insert(out.begin() + ptrdiff_t(i + (out[i] >> 16)), decls.begin(), decls.end());
                break;
            }
    }
    out[3] = bound;
    return out;
}

constexpr uint32_t kDecorationBuiltIn = 11, kBuiltInPosition = 0;

// Vulkan's clip space has y down (the RHI's projection flips y for it); WebGPU's has y up, and
// Tint's reader keeps gl_Position as written. Every store to the position negates its y, so one
// projection serves both (a viewport of negative height, Vulkan's other way, WebGPU forbids).
std::vector<uint32_t> flip_position_y(const std::vector<uint32_t>& in) {
    std::vector<uint32_t> words = in;
    uint32_t position_var = 0, per_vertex_struct = 0, position_member = 0;
    std::map<uint32_t, uint32_t> pointer_pointee, var_type, vector_component, int_constant;
    std::map<uint32_t, uint32_t> chain_to_position;  // access chain id -> its vec4 type
    for_each_instruction(words, [&](size_t i, uint32_t op, uint32_t count) {
        if (op == kOpDecorate && count >= 4 && words[i + 2] == kDecorationBuiltIn && words[i + 3] == kBuiltInPosition)
            position_var = words[i + 1];
        if (op == kOpMemberDecorate && count >= 5 && words[i + 3] == kDecorationBuiltIn && words[i + 4] == kBuiltInPosition) {
            per_vertex_struct = words[i + 1];
            position_member = words[i + 2];
        }
        if (op == kOpTypePointer && count == 4) pointer_pointee[words[i + 1]] = words[i + 3];
        if (op == kOpVariable && count >= 4) var_type[words[i + 2]] = words[i + 1];
        if (op == kOpTypeVector && count == 4) vector_component[words[i + 1]] = words[i + 2];
        if (op == kOpConstant && count == 4) int_constant[words[i + 2]] = words[i + 3];
    });
    if (!position_var && !per_vertex_struct) return words;
    // The gl_PerVertex variables (an Output variable whose pointee is the struct).
    std::map<uint32_t, bool> per_vertex_vars;
    for (const auto& [var, type] : var_type)
        if (per_vertex_struct && pointer_pointee[type] == per_vertex_struct) per_vertex_vars[var] = true;
    uint32_t bound = words[3];
    std::vector<uint32_t> out(words.begin(), words.begin() + kHeaderWords);
    for_each_instruction(words, [&](size_t i, uint32_t op, uint32_t count) {
        if (op == kOpAccessChain && count == 5 && per_vertex_vars.count(words[i + 3]) && int_constant.count(words[i + 4]) &&
            int_constant[words[i + 4]] == position_member)
            chain_to_position[words[i + 2]] = pointer_pointee[words[i + 1]];
        if (op == kOpStore && count >= 3) {
            uint32_t ptr = words[i + 1], value = words[i + 2], vec = 0;
            if (chain_to_position.count(ptr)) vec = chain_to_position[ptr];
            if (ptr == position_var) vec = pointer_pointee[var_type[ptr]];
            if (vec && vector_component.count(vec)) {
                uint32_t scalar = vector_component[vec], y = bound++, neg = bound++, flipped = bound++;
                const uint32_t insts[] = {(5u << 16) | kOpCompositeExtract,
                                          scalar,
                                          y,
                                          value,
                                          1,
                                          (4u << 16) | kOpFNegate,
                                          scalar,
                                          neg,
                                          y,
                                          (6u << 16) | kOpCompositeInsert,
                                          vec,
                                          flipped,
                                          neg,
                                          value,
                                          1};
                out.insert(out.end(), std::begin(insts), std::end(insts));
                out.insert(out.end(), words.begin() + ptrdiff_t(i), words.begin() + ptrdiff_t(i + count));
                out[out.size() - count + 2] = flipped;
                return;
            }
        }
        out.insert(out.end(), words.begin() + ptrdiff_t(i), words.begin() + ptrdiff_t(i + count));
    });
    out[3] = bound;
    return out;
}

}  // namespace

rhi::Format storage_format(rhi::Format f) {
    switch (f) {
        case rhi::Format::R8:
        case rhi::Format::RG8: return rhi::Format::RGBA8;
        case rhi::Format::R16F:
        case rhi::Format::RG16F: return rhi::Format::RGBA16F;
        default: return f;
    }
}

std::map<std::pair<uint32_t, uint32_t>, ResourceAccess> resource_access(const std::vector<uint32_t>& spirv) {
    std::vector<uint32_t> words = spirv;
    std::map<uint32_t, uint32_t> set, binding, var_type, pointee, element;
    std::map<uint32_t, bool> int_types, integer_images;
    std::map<uint32_t, ResourceAccess> access, struct_access;
    std::map<uint32_t, bool> used;
    bool in_functions = false;  // decorations precede every function (the module's layout rule)
    for_each_instruction(words, [&](size_t i, uint32_t op, uint32_t count) {
        if (op == kOpFunction) in_functions = true;
        if (in_functions) {
            for (uint32_t k = 1; k < count; ++k)
                if (binding.count(words[i + k])) used[words[i + k]] = true;
            return;
        }
        // glslang marks a readonly / writeonly buffer on its block's members.
        if (op == kOpMemberDecorate && count >= 4 && words[i + 3] == kDecorationNonWritable)
            struct_access[words[i + 1]].non_writable = true;
        if (op == kOpMemberDecorate && count >= 4 && words[i + 3] == kDecorationNonReadable)
            struct_access[words[i + 1]].non_readable = true;
        if (op == kOpVariable && count >= 4) var_type[words[i + 2]] = words[i + 1];
        if (op == kOpTypePointer && count == 4) pointee[words[i + 1]] = words[i + 3];
        if (op == kOpTypeInt) int_types[words[i + 1]] = true;
        if (op == kOpTypeSampledImage && count == 3) element[words[i + 1]] = words[i + 2];
        if (op == kOpTypeArray && count == 4) element[words[i + 1]] = words[i + 2];
        if (op == kOpTypeImage && count >= 3 && int_types.count(words[i + 2])) integer_images[words[i + 1]] = true;
        if (op != kOpDecorate || count < 3) return;
        uint32_t id = words[i + 1], deco = words[i + 2];
        if (deco == kDecorationDescriptorSet && count > 3) set[id] = words[i + 3];
        if (deco == kDecorationBinding && count > 3) binding[id] = words[i + 3];
        if (deco == kDecorationNonReadable) access[id].non_readable = true;
        if (deco == kDecorationNonWritable) access[id].non_writable = true;
    });
    std::map<std::pair<uint32_t, uint32_t>, ResourceAccess> out;
    for (const auto& [id, b] : binding) {
        ResourceAccess a = access[id];
        uint32_t type = pointee[var_type[id]];
        while (element.count(type)) type = element[type];
        a.integer = integer_images.count(type) > 0;
        a.used = used.count(id) > 0;
        if (auto it = struct_access.find(pointee[var_type[id]]); it != struct_access.end()) {
            a.non_writable |= it->second.non_writable;
            a.non_readable |= it->second.non_readable;
        }
        out[{set.count(id) ? set[id] : 0, b}] = a;
    }
    return out;
}

// Storage images WebGPU core lacks: a cube becomes a 2D array (the same (x, y, face)
// coordinates), and formats WebGPU cannot store become the wider ones the backend allocates
// (storage_format in spirv_bridge.h).
bool bridge_storage_images(std::vector<uint32_t>& words) {
    bool changed = false;
    for_each_instruction(words, [&](size_t i, uint32_t op, uint32_t count) {
        if (op != kOpTypeImage || count < 9 || words[i + 7] != kSampledStorage) return;
        if (words[i + 3] == kDimCube) {
            words[i + 3] = kDim2D;
            words[i + 5] = 1;  // arrayed
        }
        switch (words[i + 8]) {
            case kImageFormatR8:
            case kImageFormatRg8:
                words[i + 8] = kImageFormatRgba8;
                changed = true;
                break;
            case kImageFormatRg16f:
            case kImageFormatR16f:
                words[i + 8] = kImageFormatRgba16f;
                changed = true;
                break;
            default: break;
        }
    });
    return changed;
}

bool push_block_needs_storage(const std::vector<uint32_t>& spirv) {
    std::vector<uint32_t> words = spirv;
    std::map<uint32_t, uint32_t> pointee, stride;
    std::map<uint32_t, std::vector<uint32_t>> members;  // struct or array type -> member types
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> offset, matrix_stride;
    uint32_t block = 0;
    for_each_instruction(words, [&](size_t i, uint32_t op, uint32_t count) {
        if (op == kOpTypePointer && count == 4) pointee[words[i + 1]] = words[i + 3];
        if (op == kOpVariable && count >= 4 && words[i + 3] == kStoragePushConstant) block = pointee[words[i + 1]];
        if (op == kOpTypeStruct) members[words[i + 1]].assign(words.begin() + ptrdiff_t(i + 2), words.begin() + ptrdiff_t(i + count));
        if ((op == kOpTypeArray || op == kOpTypeRuntimeArray) && count >= 3) members[words[i + 1]] = {words[i + 2]};
        if (op == kOpDecorate && count == 4 && words[i + 2] == kDecorationArrayStride) stride[words[i + 1]] = words[i + 3];
        if (op == kOpMemberDecorate && count == 5 && words[i + 3] == kDecorationOffset) offset[{words[i + 1], words[i + 2]}] = words[i + 4];
        if (op == kOpMemberDecorate && count == 5 && words[i + 3] == kDecorationMatrixStride)
            matrix_stride[{words[i + 1], words[i + 2]}] = words[i + 4];
    });
    // Vulkan's uniform layout (std140, relaxed): arrays and structs inside start at multiples of
    // 16, arrays and matrix columns step in multiples of 16. glslang lays push constants out std430.
    std::function<bool(uint32_t)> std140 = [&](uint32_t type) {
        if (stride.count(type) && stride[type] % 16 != 0) return false;
        auto it = members.find(type);
        if (it == members.end()) return true;
        for (uint32_t m = 0; m < it->second.size(); ++m) {
            const uint32_t t = it->second[m];
            if (members.count(t) && offset.count({type, m}) && offset[{type, m}] % 16 != 0) return false;
            if (matrix_stride.count({type, m}) && matrix_stride[{type, m}] % 16 != 0) return false;
            if (!std140(t)) return false;
        }
        return true;
    };
    return block && !std140(block);
}

std::vector<uint32_t> bridge_spirv(const std::vector<uint32_t>& spirv, int push_set, bool push_storage) {
    std::vector<uint32_t> words = flip_position_y(spirv);
    const bool widened = bridge_storage_images(words);
    uint32_t push_var = 0, block = 0, block_members = 0;
    size_t first_decorate = 0;
    std::map<uint32_t, uint32_t> pointee, member_count;
    for_each_instruction(words, [&](size_t i, uint32_t op, uint32_t count) {
        if (op == kOpTypePointer && count == 4) pointee[words[i + 1]] = words[i + 3];
        if (op == kOpTypeStruct) member_count[words[i + 1]] = count - 2;
        if (op == kOpVariable && count >= 4 && words[i + 3] == kStoragePushConstant) {
            block = pointee[words[i + 1]];
            block_members = member_count[block];
        }
    });
    for_each_instruction(words, [&](size_t i, uint32_t op, uint32_t count) {
        if (op == kOpDecorate && count > 3 && words[i + 2] == kDecorationBinding) words[i + 3] = texture_binding(words[i + 3]);
        if (op == kOpDecorate && !first_decorate) first_decorate = i;
        if (push_set < 0) return;
        const uint32_t moved = push_storage ? kStorageStorageBuffer : kStorageUniform;
        if (op == kOpTypePointer && count == 4 && words[i + 2] == kStoragePushConstant) words[i + 2] = moved;
        if (op == kOpVariable && count >= 4 && words[i + 3] == kStoragePushConstant) {
            words[i + 3] = moved;
            push_var = words[i + 2];
        }
    });
    if (!push_var && !widened) return to_spirv_13(words);
    if (push_var) {
        if (!first_decorate) throw rhi::Error("WebGPU: push-constant block without decorations in SPIR-V");
        std::vector<uint32_t> decorations = {(4u << 16) | kOpDecorate, push_var, kDecorationDescriptorSet, uint32_t(push_set),
                                             (4u << 16) | kOpDecorate, push_var, kDecorationBinding,       kPushBinding};
        // A read-only storage block: NonWritable on every member, as glslang marks a readonly buffer.
        if (push_storage)
            for (uint32_t m = 0; m < block_members; ++m)
                decorations.insert(decorations.end(), {(4u << 16) | kOpMemberDecorate, block, m, kDecorationNonWritable});
        words.insert(words.begin() + ptrdiff_t(first_decorate), decorations.begin(), decorations.end());
    }
    // Both rewrites can make two types equal (two pointer types, or r8 and rg8 images both
    // rgba8), which SPIR-V forbids: SPIRV-Tools merges them.
    spvtools::Optimizer opt(SPV_ENV_UNIVERSAL_1_5);
    std::string messages;
    opt.SetMessageConsumer(
        [&](spv_message_level_t, const char*, const spv_position_t&, const char* m) { messages += std::string(m) + "; "; });
    // Specialisation constants take their defaults (the RHI sets none; the renderer's
    // ShaderLibrary freezes the ones it specialises before a shader reaches a backend), as
    // constants, so Tint reads plain constants where forward_ext.frag tests its lobes.
    opt.RegisterPass(spvtools::CreateFreezeSpecConstantValuePass());
    opt.RegisterPass(spvtools::CreateFoldSpecConstantOpAndCompositePass());
    opt.RegisterPass(spvtools::CreateRemoveDuplicatesPass());
    std::vector<uint32_t> out;
    spvtools::OptimizerOptions options;
    options.set_run_validator(false);  // the input has the duplicates this pass removes
    if (!opt.Run(words.data(), words.size(), &out, options))
        throw rhi::Error("WebGPU: SPIRV-Tools could not merge the types the bridge made equal: " + messages);
    return to_spirv_13(out);
}

}  // namespace hm::webgpu
