// SPIR-V rewrites for Tint's reader (spirv_bridge.h). Works on the instruction stream: a word
// count and opcode per instruction (SPIR-V 1.x, section 2.3), then SPIRV-Tools' duplicate
// removal, since a pointer type moved from PushConstant to Uniform may now repeat one.
#include "spirv_bridge.h"

#include <spirv-tools/optimizer.hpp>

#include "hm/rhi/types.h"

namespace hm::webgpu {
namespace {

constexpr uint32_t kOpTypePointer = 32, kOpVariable = 59, kOpDecorate = 71;
constexpr uint32_t kDecorationBinding = 33, kDecorationDescriptorSet = 34, kDecorationNonWritable = 24, kDecorationNonReadable = 25;
constexpr uint32_t kStoragePushConstant = 9, kStorageUniform = 2;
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

}  // namespace

std::map<std::pair<uint32_t, uint32_t>, ResourceAccess> resource_access(const std::vector<uint32_t>& spirv) {
    std::vector<uint32_t> words = spirv;
    std::map<uint32_t, uint32_t> set, binding;
    std::map<uint32_t, ResourceAccess> access;
    for_each_instruction(words, [&](size_t i, uint32_t op, uint32_t count) {
        if (op != kOpDecorate || count < 3) return;
        uint32_t id = words[i + 1], deco = words[i + 2];
        if (deco == kDecorationDescriptorSet && count > 3) set[id] = words[i + 3];
        if (deco == kDecorationBinding && count > 3) binding[id] = words[i + 3];
        if (deco == kDecorationNonReadable) access[id].non_readable = true;
        if (deco == kDecorationNonWritable) access[id].non_writable = true;
    });
    std::map<std::pair<uint32_t, uint32_t>, ResourceAccess> out;
    for (const auto& [id, b] : binding) out[{set.count(id) ? set[id] : 0, b}] = access[id];
    return out;
}

std::vector<uint32_t> bridge_spirv(const std::vector<uint32_t>& spirv, int push_set) {
    std::vector<uint32_t> words = spirv;
    uint32_t push_var = 0;
    size_t first_decorate = 0;
    for_each_instruction(words, [&](size_t i, uint32_t op, uint32_t count) {
        if (op == kOpDecorate && count > 3 && words[i + 2] == kDecorationBinding) words[i + 3] = texture_binding(words[i + 3]);
        if (op == kOpDecorate && !first_decorate) first_decorate = i;
        if (push_set < 0) return;
        if (op == kOpTypePointer && count == 4 && words[i + 2] == kStoragePushConstant) words[i + 2] = kStorageUniform;
        if (op == kOpVariable && count >= 4 && words[i + 3] == kStoragePushConstant) {
            words[i + 3] = kStorageUniform;
            push_var = words[i + 2];
        }
    });
    if (!push_var) return words;
    if (!first_decorate) throw rhi::Error("WebGPU: push-constant block without decorations in SPIR-V");
    const uint32_t decorations[] = {(4u << 16) | kOpDecorate, push_var, kDecorationDescriptorSet, uint32_t(push_set),
                                    (4u << 16) | kOpDecorate, push_var, kDecorationBinding,       kPushBinding};
    words.insert(words.begin() + ptrdiff_t(first_decorate), std::begin(decorations), std::end(decorations));
    spvtools::Optimizer opt(SPV_ENV_UNIVERSAL_1_5);
    opt.RegisterPass(spvtools::CreateRemoveDuplicatesPass());
    std::vector<uint32_t> out;
    if (!opt.Run(words.data(), words.size(), &out)) throw rhi::Error("WebGPU: SPIRV-Tools could not rewrite the push-constant block");
    return out;
}

}  // namespace hm::webgpu
