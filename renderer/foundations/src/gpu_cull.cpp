#include "hm/renderer/gpu_cull.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <string>

#include "hm/renderer/gpu_scene.h"

namespace hm::renderer {
namespace {

// instance_cull.comp's structs and push block, declared once per side.
struct GpuBox {
    glm::vec4 lo, hi;
};
struct GpuCluster {
    uint32_t first_instance, instance_count, index_count, first_index;
    int32_t vertex_offset;
    uint32_t sample_test;  // 1: the sub-pixel test may drop its instances (triangles)
    uint32_t pad[2];
};
struct CullPush {
    glm::mat4 view_projection;
    glm::vec4 sphere;
    glm::vec4 viewport;              // pixels (0: no sub-pixel test), 1 = near plane, CullVolume::snap
    std::array<uint32_t, 4> counts;  // capacity per view, clusters, view | parity << 16, 0
};
static_assert(sizeof(GpuBox) == 32 && sizeof(GpuCluster) == 32 && sizeof(CullPush) == 112);
// The memory budget's figures (scene.h render_cost).
static_assert(sizeof(GpuBox) == scene::render_cost::kCullBox && sizeof(GpuCluster) == scene::render_cost::kCullCluster &&
              sizeof(rhi::DrawIndexedIndirectArgs) == scene::render_cost::kDrawRecord && sizeof(uint32_t) == scene::render_cost::kCullSlot);
constexpr uint32_t kWorkgroup = 64;     // local_size_x of instance_cull.comp: clusters per workgroup
static_assert(kCullClusterSize <= 64);  // a cluster's visibility is the shader's 64-bit mask

template <typename T>
std::span<const std::byte> bytes_of(const std::vector<T>& v) {
    return std::as_bytes(std::span(v));
}

}  // namespace

bool gpu_cull_supported(const rhi::DeviceInfo& info) { return info.indirect_first_instance; }

GpuCuller::GpuCuller(rhi::Device& device, const rhi::Shader& shader, std::span<const Bounds> boxes, std::span<const DrawBatch> batches,
                     uint32_t views, uint32_t capacity, uint32_t guard_slots)
    : device_(device), instances_(boxes.size()), views_(std::max(views, 1u)) {
    if (!gpu_cull_supported(device.info()))
        throw rhi::Error::unsupported("indirect first instance", "GPU culling: device '" + device.info().device_name +
                                                                     "' does not read first_instance from indirect records");
    std::vector<GpuCluster> clusters;
    batch_first_.push_back(0);
    for (const DrawBatch& batch : batches) {
        const uint32_t samples = batch.topology == scene::Topology::Triangles ? 1u : 0u;
        for (const DrawCall& d : batch.draws)
            for (uint32_t i = 0; i < d.instance_count; i += kCullClusterSize)
                clusters.push_back({d.first_instance + i,
                                    std::min(kCullClusterSize, d.instance_count - i),
                                    d.index_count,
                                    d.first_index,
                                    d.vertex_offset,
                                    samples,
                                    {}});
        batch_first_.push_back(uint32_t(clusters.size()));
    }
    clusters_ = clusters.size();
    capacity_ = capacity ? capacity : uint32_t(std::max<size_t>(boxes.size(), 1));
    std::vector<GpuBox> gpu_boxes(std::max<size_t>(boxes.size(), 1));
    for (size_t i = 0; i < boxes.size(); ++i) gpu_boxes[i] = {glm::vec4(boxes[i].lo, 0.0f), glm::vec4(boxes[i].hi, 0.0f)};
    // Each cluster's union box: the shader culls a cluster whose union is outside whole.
    std::vector<GpuBox> union_boxes(std::max<size_t>(clusters.size(), 1));
    for (size_t c = 0; c < clusters.size(); ++c) {
        GpuBox u = gpu_boxes[clusters[c].first_instance];
        for (uint32_t i = 1; i < clusters[c].instance_count; ++i) {
            u.lo = glm::min(u.lo, gpu_boxes[clusters[c].first_instance + i].lo);
            u.hi = glm::max(u.hi, gpu_boxes[clusters[c].first_instance + i].hi);
        }
        union_boxes[c] = u;
    }
    if (clusters.empty()) clusters.push_back({});  // a buffer is never empty

    using rhi::BindingType;
    auto entry = [](uint32_t binding) {
        return rhi::BindingLayoutEntry{.binding = binding, .type = BindingType::StorageBuffer, .stages = rhi::kStageCompute};
    };
    layout_ =
        device.create_bind_group_layout({.entries = {entry(0), entry(1), entry(2), entry(3), entry(4), entry(5)}, .name = "instance cull"});
    pipeline_ = device.create_compute_pipeline(
        {.compute = &shader, .layout = {.groups = {layout_.get()}, .push_constant_size = sizeof(CullPush)}, .name = "instance cull"});
    boxes_ = device.create_buffer({.size = gpu_boxes.size() * sizeof(GpuBox), .usage = rhi::kBufferStorage, .name = "cull boxes"});
    device.write_buffer(*boxes_, 0, bytes_of(gpu_boxes));
    cluster_buffer_ =
        device.create_buffer({.size = clusters.size() * sizeof(GpuCluster), .usage = rhi::kBufferStorage, .name = "cull clusters"});
    device.write_buffer(*cluster_buffer_, 0, bytes_of(clusters));
    cluster_boxes_ =
        device.create_buffer({.size = union_boxes.size() * sizeof(GpuBox), .usage = rhi::kBufferStorage, .name = "cull cluster boxes"});
    device.write_buffer(*cluster_boxes_, 0, bytes_of(union_boxes));
    const std::vector<uint32_t> unwritten(size_t(capacity_) * views_ + guard_slots, kUnwrittenSlot);
    visible_ = device.create_buffer({.size = unwritten.size() * 4, .usage = rhi::kBufferStorage, .name = "cull visible instances"});
    device.write_buffer(*visible_, 0, bytes_of(unwritten));
    args_ = device.create_buffer({.size = clusters.size() * views_ * sizeof(rhi::DrawIndexedIndirectArgs),
                                  .usage = rhi::kBufferStorage | rhi::kBufferIndirect,
                                  .name = "cull draw records"});
    const std::vector<uint32_t> zero(size_t(2) * views_, 0u);
    counter_ = device.create_buffer({.size = zero.size() * 4, .usage = rhi::kBufferStorage, .name = "cull slot counters"});
    device.write_buffer(*counter_, 0, bytes_of(zero));
    group_ = device.create_bind_group({.layout = layout_.get(),
                                       .entries = {{.binding = 0, .buffer = boxes_.get()},
                                                   {.binding = 1, .buffer = cluster_buffer_.get()},
                                                   {.binding = 2, .buffer = visible_.get()},
                                                   {.binding = 3, .buffer = args_.get()},
                                                   {.binding = 4, .buffer = counter_.get()},
                                                   {.binding = 5, .buffer = cluster_boxes_.get()}},
                                       .name = "instance cull"});
}

void GpuCuller::record(rhi::CommandList& cmd, std::span<const CullVolume> volumes) {
    if (volumes.size() > views_)
        throw rhi::Error("GpuCuller::record: " + std::to_string(volumes.size()) + " views, but the culler was made for " +
                         std::to_string(views_));
    last_views_ = uint32_t(volumes.size());
    if (volumes.empty() || clusters_ == 0) return;
    cmd.set_pipeline(*pipeline_);
    cmd.set_bind_group(0, *group_);
    // One invocation per cluster, kWorkgroup clusters per workgroup; past the per-dimension
    // limit the rest of the workgroups go to y.
    constexpr uint32_t kMaxGroupsX = 65535;
    const uint32_t n = uint32_t(clusters_), groups = (n + kWorkgroup - 1) / kWorkgroup;
    for (uint32_t v = 0; v < volumes.size(); ++v) {
        const CullVolume& view = volumes[v];
        // The shader derives the planes from the view-projection as camera_volume and
        // caster_volume do (view.planes are those, normalised on the CPU).
        const CullPush push{.view_projection = view.view_projection,
                            .sphere = view.sphere,
                            .viewport = glm::vec4(view.viewport, view.near_plane ? 1.0f : 0.0f, view.snap),
                            .counts = {capacity_, n, v | parity_ << 16, 0}};
        cmd.push_constants(&push, sizeof(push));
        cmd.dispatch(std::min(groups, kMaxGroupsX), (groups + kMaxGroupsX - 1) / kMaxGroupsX);
    }
    parity_ ^= 1u;
}

std::vector<uint32_t> GpuCuller::last_counts() const {
    const auto bytes = device_.read_buffer(*counter_);
    std::vector<uint32_t> words(bytes.size() / 4), out;
    std::memcpy(words.data(), bytes.data(), words.size() * 4);
    const uint32_t used = parity_ ^ 1u;  // record() flipped it after the dispatches
    for (uint32_t v = 0; v < last_views_; ++v) out.push_back(clusters_ ? words[2 * v + used] : 0u);
    return out;
}

uint64_t GpuCuller::bytes() const {
    return boxes_->desc().size + cluster_buffer_->desc().size + cluster_boxes_->desc().size + visible_->desc().size + args_->desc().size +
           counter_->desc().size;
}

}  // namespace hm::renderer
