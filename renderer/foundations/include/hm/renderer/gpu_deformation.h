// Skinned and morphed instances on the GPU side of a scene (docs/animation.md). A scene uploaded
// before scene::deform_instances keeps its rest meshes, skins and morph targets; GpuScene then
// lays out the vertex buffer as deform_instances would (each deformed instance draws a range of
// its own, after the scene's meshes) and this object says what fills those ranges:
// - Skinning::Gpu: the skinning pass (renderer/passes/skinning_pass.h) reads the rest vertices
//   from the same buffer and writes the posed ones, from the influence and morph-delta buffers
//   made once (create_gpu_buffers) and the joint matrices and morph weights written per pose;
// - Skinning::Cpu: scene::deformed_vertices of every job, uploaded (cpu_vertices).
// The CPU never sees posed vertices on the GPU path, so bounds come from scene::posed_bounds.
// A static scene has no GpuDeformation at all.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hm/renderer/skin_data.h"
#include "hm/rhi/device.h"
#include "hm/scene/animation.h"
#include "hm/scene/scene.h"

namespace hm::renderer {

class GpuDeformation {
public:
    // One deformed (instance, primitive).
    struct Job {
        uint32_t instance = 0;             // scene.instances
        uint32_t mesh = 0, primitive = 0;  // the rest mesh and primitive
        uint32_t posed_mesh = 0;           // the layout's mesh the instance draws
        uint32_t src_vertex = 0, dst_vertex = 0, vertex_count = 0;
        uint32_t source = 0;  // index into sources (one per distinct rest primitive)
    };

    // Which instances of `s` deform and the layout they draw (nothing posed yet).
    explicit GpuDeformation(const scene::Scene& s);

    // The mesh index of each posed mesh's source, in the order the posed meshes follow the
    // scene's own meshes in the vertex buffer.
    const std::vector<uint32_t>& posed_sources() const { return posed_sources_; }
    // Where each (mesh, primitive) of the layout starts in the vertex buffer: makes the jobs.
    void set_vertex_offsets(const std::vector<std::vector<int32_t>>& first_vertex);
    // The scene the batches are built from: the instances (deformed ones on their posed
    // meshes, skinned ones with the identity) and meshes reduced to their primitives' bounds
    // and materials. Its bounds are the posed bounds of the last pose().
    const scene::Scene& layout() const { return layout_; }
    // Takes a pose of the same scene (scene::evaluate on a copy of it, not deformed): instance
    // worlds, posed bounds. Throws rhi::Error naming the scene when it is another scene.
    void pose(const scene::Scene& posed);

    const std::vector<Job>& jobs() const { return jobs_; }
    uint32_t posed_first() const { return posed_first_; }  // first vertex of the posed ranges
    uint32_t posed_count() const { return posed_count_; }  // vertices of all posed ranges (contiguous)

    // Skinning::Cpu: the posed vertices of every job, in posed_first.. order.
    std::vector<scene::Vertex> cpu_vertices(const scene::Scene& posed) const;

    // Skinning::Gpu: the influence, morph-delta, job and group-table buffers (made once, from the rest scene)
    // and the per-pose joint-matrix and morph-weight buffers. Until then nothing is allocated.
    void create_gpu_buffers(rhi::Device& device, const scene::Scene& rest);
    bool has_gpu_buffers() const { return jobs_buffer_ != nullptr; }
    void upload_pose(rhi::Device& device, const scene::Scene& posed);
    const rhi::Buffer& jobs_buffer() const { return *jobs_buffer_; }
    const rhi::Buffer& influence_buffer() const { return *influences_; }
    const rhi::Buffer& delta_buffer() const { return *deltas_; }
    const rhi::Buffer& joint_buffer() const { return *joints_; }
    const rhi::Buffer& weight_buffer() const { return *weights_; }
    uint32_t group_count() const { return group_count_; }  // workgroups of the skinning dispatch (the group table)
    uint64_t gpu_bytes() const;                            // the buffers above and the group table
    // The skinning pass's group over `vertices` and the buffers above, made on first use.
    const rhi::BindGroup& bind_group(rhi::Device& device, const rhi::BindGroupLayout& layout, const rhi::Buffer& vertices) const;

private:
    struct Source {
        uint32_t mesh = 0, primitive = 0;
        uint32_t influence_offset = 0, influences = 0;
        uint32_t target_offset = 0, target_count = 0;
        scene::DeformBoundsData bounds;
    };
    std::string name_;
    scene::Scene layout_;
    std::vector<uint32_t> posed_sources_;
    std::vector<int> posed_mesh_of_;  // per scene instance: the layout mesh it draws, -1 when not deformed
    std::vector<Job> jobs_;
    std::vector<Source> sources_;
    std::vector<uint32_t> joint_offset_;    // per skin: its first joint matrix
    std::vector<uint32_t> weight_offset_;   // per scene instance: its first morph weight
    std::vector<uint32_t> weight_targets_;  // and how many (its mesh's most targets)
    uint32_t joint_count_ = 0, weight_count_ = 0;
    uint32_t posed_first_ = 0, posed_count_ = 0;
    std::unique_ptr<rhi::Buffer> jobs_buffer_, influences_, deltas_, joints_, weights_, groups_;
    uint32_t group_count_ = 0;
    mutable std::unique_ptr<rhi::BindGroup> group_;
};

}  // namespace hm::renderer
