// GPU culling of instanced draws (issue 31): a compute pass tests every instance's world box
// against one view's volume and writes, per cluster of at most kCullClusterSize consecutive
// instances of one draw, a DrawIndexedIndirectArgs record whose instances are the cluster's
// visible ones, compacted in instance order into a shared visible list (slot -> instance index).
// A vertex shader then reads instance visible[gl_InstanceIndex]; the record's first_instance is
// the slice's first slot, so the device must report DeviceInfo::indirect_first_instance.
//
// The list has a fixed capacity: the shader clamps (no slot at or past it is written; the
// records' counts add up to min(visible, capacity)). The records keep the clusters' order
// whatever order the workgroups ran in, so the draws are those of CPU culling, in the same order.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "hm/renderer/culling.h"
#include "hm/rhi/device.h"

namespace hm::renderer {

struct DrawCall;

// Scenes with at least this many instances cull on the GPU where the device can (smaller ones
// cull on the CPU, and the GPU path allocates nothing).
inline constexpr uint64_t kGpuCullThreshold = 4096;

// Whether the device can run the GPU path (indirect draws whose first_instance is read).
bool gpu_cull_supported(const rhi::DeviceInfo& info);

class GpuCuller {
public:
    // `boxes`: every instance's world bounds (GpuScene's instance order). `batches`: the draws of
    // each batch (GpuScene::batches()[b].draws); clusters never straddle two draws. `capacity`:
    // slots of the visible list (0: one per instance). `shader`: instance_cull.comp.
    // `guard_slots`: slots allocated past the capacity, which the shader must never write (the
    // clamp test reads them). Every slot starts as kUnwrittenSlot.
    GpuCuller(rhi::Device& device, const rhi::Shader& shader, std::span<const Bounds> boxes,
              const std::vector<std::vector<DrawCall>>& batches, uint32_t capacity = 0, uint32_t guard_slots = 0);
    static constexpr uint32_t kUnwrittenSlot = 0xffffffffu;

    // Records the two compute passes (reset the slot counter; cull) for `view`. Outside passes.
    void record(rhi::CommandList& cmd, const CullVolume& view) const;

    // The records of batch b: draw_indexed_indirect(args(), first_record(b) * 20, records(b)).
    const rhi::Buffer& args() const { return *args_; }
    uint64_t args_offset(size_t batch) const { return uint64_t(batch_first_[batch]) * sizeof(rhi::DrawIndexedIndirectArgs); }
    uint32_t records(size_t batch) const { return batch_first_[batch + 1] - batch_first_[batch]; }
    // Slot -> instance index (storage buffer, capacity() + guard_slots uints).
    const rhi::Buffer& visible() const { return *visible_; }
    uint32_t capacity() const { return capacity_; }
    uint32_t clusters() const { return uint32_t(clusters_); }
    // GPU memory this culler holds, in bytes.
    uint64_t bytes() const;

private:
    rhi::Device& device_;
    std::unique_ptr<rhi::BindGroupLayout> layout_;
    std::unique_ptr<rhi::Pipeline> pipeline_;
    std::unique_ptr<rhi::Buffer> boxes_, cluster_buffer_, visible_, args_, counter_;
    std::unique_ptr<rhi::BindGroup> group_;
    std::vector<uint32_t> batch_first_;  // first record of each batch, plus the end
    size_t clusters_ = 0;
    uint32_t capacity_ = 0;
};

}  // namespace hm::renderer
