// C++ mirror of the GPU struct of shaders/skinning.comp (the GPU skinning and morph pass,
// renderer/passes/skinning_pass.h), checked like gpu_data.h: static_asserts here and a SPIR-V
// reflection test (tests/renderer/layout_test.cpp).
#pragma once

#include <cstddef>
#include <cstdint>

namespace hm::renderer {

// Invocations per workgroup of skinning.comp (one per posed vertex).
inline constexpr uint32_t kSkinGroupSize = 64;
// 32-bit words per vertex of the influence buffer: 8 joint indices as 16-bit pairs (4 words),
// then 8 weights (as floats). Primitives with 4 influences leave the second four at 0.
inline constexpr uint32_t kSkinInfluenceWords = 12;
// Floats per vertex and morph target of the delta buffer: position, normal, tangent deltas
// (zero for an attribute the target does not move).
inline constexpr uint32_t kMorphDeltaFloats = 9;
// The largest vertex buffer the skinning pass binds as storage: the 128 MiB every backend
// binds (the path tracer's limit too); a larger scene is posed on the CPU, and says so.
inline constexpr uint64_t kMaxSkinnedVertexBufferBytes = uint64_t(1) << 27;
// Floats per scene::Vertex in the vertex buffer (72 bytes).
inline constexpr uint32_t kVertexFloats = 18;

// One deformed (instance, primitive): its rest vertices are read from the vertex buffer at
// src_vertex, its posed ones written at dst_vertex (the range deform_instances' layout gives
// the instance's own mesh).
struct GPUSkinJob {
    uint32_t vertex_count;      //
    uint32_t src_vertex;        // first rest vertex (vertex buffer, in vertices)
    uint32_t dst_vertex;        // first posed vertex
    uint32_t influence_offset;  // first vertex record in the influence buffer
    uint32_t influences;        // 0 (not skinned), 4 or 8
    uint32_t joint_offset;      // first joint matrix of the instance's skin
    uint32_t target_offset;     // first float of target 0 in the delta buffer
    uint32_t target_count;      //
    uint32_t weight_offset;     // first morph weight of the instance
    uint32_t pad0, pad1, pad2;
};
static_assert(sizeof(GPUSkinJob) == 48);
static_assert(offsetof(GPUSkinJob, influences) == 16);
static_assert(offsetof(GPUSkinJob, weight_offset) == 32);

// The group table (binding 6) holds one glm::uvec2 per workgroup: its job and its first vertex
// in that job, so no group straddles two jobs.
struct GPUSkinPush {
    uint32_t groups;  // entries of the group table
    uint32_t pad0, pad1, pad2;
};
static_assert(sizeof(GPUSkinPush) == 16);

}  // namespace hm::renderer
