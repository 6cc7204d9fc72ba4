// GPU culling of instanced draws (issue 31): a compute pass tests every instance's world box
// against each view's volume (the camera, each shadow cascade, each punctual shadow layer) and
// writes, per view and per cluster of at most kCullClusterSize consecutive instances of one
// draw, a DrawIndexedIndirectArgs record whose instances are the cluster's visible ones,
// compacted in instance order into the view's part of a shared visible list (slot -> instance
// index). A vertex shader then reads instance visible[gl_InstanceIndex]; the record's
// first_instance is the slice's first slot, so the device must report
// DeviceInfo::indirect_first_instance.
//
// Each view's part has a fixed capacity: the shader clamps (no slot at or past it is written;
// the view's records add up to min(visible, capacity)). The records keep the clusters' order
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
struct DrawBatch;

// Scenes with at least this many instances cull on the GPU where the device can (smaller ones
// cull on the CPU, and the GPU path allocates nothing): below it CPU culling costs under a
// millisecond (0.3 ms for 10^3 boxes on the 2-core CI machine, 3.4 ms for 10^4).
inline constexpr uint64_t kGpuCullThreshold = 4096;
// Scenes of many small draws (10^4 instances of 10^4 materials: one instance per cluster)
// cull on the GPU too: a cluster is one invocation of instance_cull, and the passes draw
// consecutive batches of one pipeline and the same groups as one multi-draw (draw_batches), so
// the GPU path records no more calls than CPU culling records draws. Before, a rule kept a
// scene of under 16 instances per cluster on the CPU (each cluster was a workgroup then).

// Whether the device can run the GPU path (indirect draws whose first_instance is read).
bool gpu_cull_supported(const rhi::DeviceInfo& info);

class GpuCuller {
public:
    // `boxes`: every instance's world bounds (GpuScene's instance order). `batches`: the
    // scene's batches (GpuScene::batches()); clusters never straddle two draws, and a view's
    // sub-pixel test (CullVolume::covers_no_sample) may drop the instances of triangle batches
    // only, never of points and lines. `views`: how many views one record() may cull.
    // `capacity`: slots of each view's part of the visible list (0: one per instance). `shader`:
    // instance_cull.comp. `guard_slots`: slots allocated past the views' parts, which the shader
    // must never write (the clamp test reads them). Every slot starts as kUnwrittenSlot.
    GpuCuller(rhi::Device& device, const rhi::Shader& shader, std::span<const Bounds> boxes, std::span<const DrawBatch> batches,
              uint32_t views = 1, uint32_t capacity = 0, uint32_t guard_slots = 0);
    static constexpr uint32_t kUnwrittenSlot = 0xffffffffu;

    // Records one dispatch per view (view v = volumes[v]) into the open compute pass.
    // volumes.size() <= views(). Each call uses the other set of counters (see
    // instance_cull.comp), so calls must follow each other in submission order.
    void record(rhi::CommandList& cmd, std::span<const CullVolume> volumes);

    // The records of batch b in view v: draw_indexed_indirect(args(), args_offset(v, b), records(b)).
    const rhi::Buffer& args() const { return *args_; }
    uint64_t args_offset(uint32_t view, size_t batch) const {
        return (uint64_t(view) * clusters_ + batch_first_[batch]) * sizeof(rhi::DrawIndexedIndirectArgs);
    }
    uint32_t records(size_t batch) const { return batch_first_[batch + 1] - batch_first_[batch]; }
    // Slot -> instance index (storage buffer, views() * capacity() + guard_slots uints; view v's
    // part starts at slot v * capacity()).
    const rhi::Buffer& visible() const { return *visible_; }
    uint32_t views() const { return views_; }
    uint32_t capacity() const { return capacity_; }
    uint32_t clusters() const { return uint32_t(clusters_); }
    uint64_t instances() const { return instances_; }
    // The visible instances each view of the last record() found (before the clamp: a count
    // above capacity() means the view drew only capacity() of them). Reads the counters back:
    // call only once that frame has completed.
    std::vector<uint32_t> last_counts() const;
    // GPU memory this culler holds, in bytes.
    uint64_t bytes() const;

private:
    rhi::Device& device_;
    std::unique_ptr<rhi::BindGroupLayout> layout_;
    std::unique_ptr<rhi::Pipeline> pipeline_;
    std::unique_ptr<rhi::Buffer> boxes_, cluster_buffer_, cluster_boxes_, visible_, args_, counter_;
    std::unique_ptr<rhi::BindGroup> group_;
    std::vector<uint32_t> batch_first_;  // first record of each batch, plus the end
    size_t clusters_ = 0;
    uint64_t instances_ = 0;
    uint32_t views_ = 1, capacity_ = 0;
    uint32_t parity_ = 0;      // the counter set the next record() adds to
    uint32_t last_views_ = 0;  // views the last record() culled
};

}  // namespace hm::renderer
