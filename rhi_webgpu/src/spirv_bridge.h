// The one shader pipeline's WebGPU step: the same glslang SPIR-V every backend gets, rewritten
// for Tint's SPIR-V reader (docs/porting.md, "Porting to WebGPU"):
// - combined image samplers: Tint splits `sampler2D` at binding B into a texture at B and a
//   sampler at B + 1, so every binding is first doubled (RHI binding B -> 2B, its sampler 2B + 1);
// - push constants (a storage class Tint does not read): the block becomes a uniform block (or a
//   read-only storage block where its std430 layout is no valid uniform layout) at
//   (push_set, kPushBinding), fed from a per-device ring at a dynamic offset.
#pragma once

#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "hm/rhi/types.h"

namespace hm::webgpu {

// Where the RHI's binding B of a set lands in WebGPU, and its sampler.
inline constexpr uint32_t texture_binding(uint32_t b) { return 2 * b; }
inline constexpr uint32_t sampler_binding(uint32_t b) { return 2 * b + 1; }
// The push-constant block's uniform binding (below WebGPU's 1000 bindings per group).
inline constexpr uint32_t kPushBinding = 998;
// How a layout key marks the push entry: a uniform or a read-only storage block.
inline constexpr char kPushUniform = 'P', kPushStorage = 'S';

// Access the shader declares for each resource variable, by RHI (set, binding).
struct ResourceAccess {
    bool non_readable = false;  // GLSL writeonly
    bool non_writable = false;  // GLSL readonly
    bool integer = false;       // an integer image (usampler2D, uimage2D)
    // Some function of the module reads or writes it (glslang also declares resources of an
    // included file that no code uses): WebGPU layouts need only these, and count every entry
    // against per-stage limits (10 storage buffers under Dawn), so the backend leaves out
    // storage buffers no stage uses.
    bool used = false;
};
std::map<std::pair<uint32_t, uint32_t>, ResourceAccess> resource_access(const std::vector<uint32_t>& spirv);

// The format a storage texture of `f` gets in WebGPU, whose core storage formats lack R8, RG8,
// R16F and RG16F (the backend allocates the wider format and converts uploads and readbacks).
rhi::Format storage_format(rhi::Format f);

// Whether the push-constant block breaks Vulkan's uniform layout rules (std430 arrays of
// stride 4, arrays or structs at offsets that are not multiples of 16), which Dawn's SPIR-V
// validation refuses for a uniform block ("Produced invalid SPIRV", NVIDIA): such a block
// becomes a read-only storage block instead, where std430 is valid.
bool push_block_needs_storage(const std::vector<uint32_t>& spirv);

// The rewritten module; push_set < 0: the shader has no push-constant block to move;
// push_storage: the block becomes a read-only storage block rather than a uniform block.
std::vector<uint32_t> bridge_spirv(const std::vector<uint32_t>& spirv, int push_set, bool push_storage = false);

}  // namespace hm::webgpu
