// Internal declarations shared by the Vulkan backend's translation units. Nothing outside
// rhi_vulkan/src includes this: the public face is vulkan_device.h.
//
// Threading: like the rest of the RHI, a device and everything made from it is used from one
// thread. Only the message list is locked, because the debug messenger may call from any thread.
#pragma once

#include <vulkan/vulkan.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "hm/rhi/device.h"
#include "hm/rhi/pipeline_cache.h"

namespace hm::vk {

class VulkanDevice;

// ---- errors and enum mapping (util.cpp) ------------------------------------------------------
[[noreturn]] void fail(const std::string& message);
// Throws rhi::Error("Vulkan: <call> failed for '<object>': <result>") unless r is a success code.
void check(VkResult r, const char* call, const std::string& object);
const char* result_string(VkResult r);

VkFormat to_vk(rhi::Format f);
VkImageAspectFlags aspect_of(rhi::Format f);
VkCompareOp to_vk(rhi::CompareOp op);
VkFormat to_vk(rhi::VertexFormat f);
VkShaderStageFlags to_vk_stages(uint32_t rhi_stages);
// Bytes of one mip of one layer, tightly packed (blocks for compressed formats).
using rhi::image_bytes;

// ---- resources (resources.cpp) ---------------------------------------------------------------

// A VkBuffer with its own allocation. Used by rhi buffers and by internal staging copies;
// destruction is deferred through the device so a drop right after submit is safe.
class RawBuffer {
public:
    RawBuffer(VulkanDevice& device, uint64_t size, VkBufferUsageFlags usage, rhi::Memory memory, const std::string& name);
    ~RawBuffer();
    RawBuffer(const RawBuffer&) = delete;
    RawBuffer& operator=(const RawBuffer&) = delete;

    VkBuffer handle() const { return buffer_; }
    std::byte* mapped() const { return mapped_; }  // null for GpuOnly
    uint64_t size() const { return size_; }

private:
    VulkanDevice& device_;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    uint64_t allocation_size_ = 0;  // reported to VulkanDevice::memory_allocated/freed
    std::byte* mapped_ = nullptr;
    uint64_t size_ = 0;
};

class VulkanBuffer final : public rhi::Buffer {
public:
    VulkanBuffer(VulkanDevice& device, const rhi::BufferDesc& desc);
    ~VulkanBuffer() override;
    VkBuffer handle() const { return raw_.handle(); }
    std::byte* mapped() const { return raw_.mapped(); }

private:
    VulkanDevice& device_;
    RawBuffer raw_;
};

class VulkanTexture final : public rhi::Texture {
public:
    // Owns a new image.
    VulkanTexture(VulkanDevice& device, const rhi::TextureDesc& desc);
    // Wraps a swapchain image (not counted as a live object, not destroyed here).
    VulkanTexture(VulkanDevice& device, const rhi::TextureDesc& desc, VkImage borrowed);
    ~VulkanTexture() override;

    VkImage image() const { return image_; }
    VkImageAspectFlags aspect() const { return aspect_; }
    // The view sampled by shaders: every mip and layer, typed by TextureType.
    VkImageView sampled_view() const { return sampled_view_; }
    // Created on first use and cached. layer_count 0 means "all layers from layer".
    VkImageView view(VkImageViewType type, uint32_t mip, uint32_t mip_count, uint32_t layer, uint32_t layer_count) const;
    VkImageView attachment_view(uint32_t mip, uint32_t layer) const { return view(VK_IMAGE_VIEW_TYPE_2D, mip, 1, layer, 1); }

    // Its layouts are rhi::Texture::state() mapped through vk_layout() (commands.cpp).

private:
    VulkanDevice& device_;
    VkImage image_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    uint64_t allocation_size_ = 0;  // reported to VulkanDevice::memory_allocated/freed
    bool owned_ = true;
    VkImageAspectFlags aspect_ = 0;
    VkImageView sampled_view_ = VK_NULL_HANDLE;
    mutable std::map<std::tuple<int, uint32_t, uint32_t, uint32_t, uint32_t>, VkImageView> views_;
};

class VulkanSampler final : public rhi::Sampler {
public:
    VulkanSampler(VulkanDevice& device, const rhi::SamplerDesc& desc);
    ~VulkanSampler() override;
    VkSampler handle() const { return sampler_; }

private:
    VulkanDevice& device_;
    VkSampler sampler_ = VK_NULL_HANDLE;
};

class VulkanShader final : public rhi::Shader {
public:
    VulkanShader(VulkanDevice& device, const rhi::ShaderDesc& desc);
    ~VulkanShader() override;
    VkShaderModule module() const { return module_; }

private:
    VulkanDevice& device_;
    VkShaderModule module_ = VK_NULL_HANDLE;
};

class VulkanBindGroupLayout final : public rhi::BindGroupLayout {
public:
    VulkanBindGroupLayout(VulkanDevice& device, const rhi::BindGroupLayoutDesc& desc);
    ~VulkanBindGroupLayout() override;
    VkDescriptorSetLayout handle() const { return layout_; }
    uint32_t array_descriptors() const { return array_descriptors_; }  // elements of its texture arrays

private:
    VulkanDevice& device_;
    VkDescriptorSetLayout layout_ = VK_NULL_HANDLE;
    uint32_t array_descriptors_ = 0;
};

class VulkanBindGroup final : public rhi::BindGroup {
public:
    VulkanBindGroup(VulkanDevice& device, const rhi::BindGroupDesc& desc);
    ~VulkanBindGroup() override;
    VkDescriptorSet handle() const { return set_; }

private:
    VulkanDevice& device_;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkDescriptorPool own_pool_ = VK_NULL_HANDLE;  // a texture-array group's own pool
    VkDescriptorSet set_ = VK_NULL_HANDLE;
};

// ---- pipelines (pipelines.cpp) ---------------------------------------------------------------
class VulkanPipeline final : public rhi::Pipeline {
public:
    VulkanPipeline(VulkanDevice& device, const rhi::GraphicsPipelineDesc& desc);
    VulkanPipeline(VulkanDevice& device, const rhi::ComputePipelineDesc& desc);
    ~VulkanPipeline() override;
    VkPipeline handle() const { return pipeline_; }
    VkPipelineLayout layout_handle() const { return layout_handle_; }
    VkShaderStageFlags push_stages() const { return push_stages_; }
    VkPipelineBindPoint bind_point() const { return compute_ ? VK_PIPELINE_BIND_POINT_COMPUTE : VK_PIPELINE_BIND_POINT_GRAPHICS; }

private:
    void create_layout(const rhi::PipelineLayoutDesc& desc);
    VulkanDevice& device_;
    VkPipelineLayout layout_handle_ = VK_NULL_HANDLE;
    VkPipeline pipeline_ = VK_NULL_HANDLE;
    VkShaderStageFlags push_stages_ = 0;
};

// The VK_EXT_debug_utils messenger's callback (`user` = the VulkanDevice); tests also call it
// to fabricate a message.
VkBool32 VKAPI_PTR debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT types,
                                  const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

// ---- commands (commands.cpp) -----------------------------------------------------------------

// The per-draw commands' device-level entry points (vkGetDeviceProcAddr): a call through them
// skips the loader's trampoline, a dispatch-table lookup per command that a loop linked against
// the loader pays (bench/results/rhi-overhead-cpu.md). With layers enabled these are the
// layers' entry points, so validation sees every call as before.
struct CommandFns {
    PFN_vkCmdBindPipeline bind_pipeline = nullptr;
    PFN_vkCmdBindDescriptorSets bind_descriptor_sets = nullptr;
    PFN_vkCmdPushConstants push_constants = nullptr;
    PFN_vkCmdBindVertexBuffers bind_vertex_buffers = nullptr;
    PFN_vkCmdBindIndexBuffer bind_index_buffer = nullptr;
    PFN_vkCmdDraw draw = nullptr;
    PFN_vkCmdDrawIndexed draw_indexed = nullptr;
    PFN_vkCmdDispatch dispatch = nullptr;
    PFN_vkCmdDrawIndirect draw_indirect = nullptr;
    PFN_vkCmdDrawIndexedIndirect draw_indexed_indirect = nullptr;
    PFN_vkCmdDrawIndexedIndirectCount draw_indexed_indirect_count = nullptr;  // null without drawIndirectCount
    PFN_vkCmdDispatchIndirect dispatch_indirect = nullptr;
    bool multi_draw_indirect = false;  // else one vkCmdDraw*Indirect per record
};

// What a recorded list hands to the device on submit; lives until its fence has passed.
struct Recording {
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    VkQueryPool queries = VK_NULL_HANDLE;               // kMaxTimersPerList * 2 timestamps, when the queue has them
    VkFence fence = VK_NULL_HANDLE;                     // unsignalled until submitted
    std::vector<std::string> timer_names;               // timer i uses queries 2i and 2i+1
    std::vector<std::unique_ptr<RawBuffer>> readbacks;  // read_texture copies, in order
};

class VulkanCommandList final : public rhi::CommandList {
public:
    explicit VulkanCommandList(VulkanDevice& device);
    ~VulkanCommandList() override;

    HM_RHI_COMMAND_LIST_OVERRIDES  // every do_ hook of rhi/include/hm/rhi/commands.h

    // Ends recording and gives the command buffer to the device (called by Device::submit).
    std::unique_ptr<Recording> finish();

private:
    VkCommandBuffer cmd() const { return cmd_; }
    void flush_bind_groups();

    VulkanDevice& device_;
    std::unique_ptr<Recording> rec_;
    VkCommandBuffer cmd_ = VK_NULL_HANDLE;  // rec_->cmd, one indirection less per command
    const CommandFns& fn_;                  // the device's
    const VulkanPipeline* pipeline_ = nullptr;
    std::array<const VulkanBindGroup*, rhi::kMaxBindGroups> groups_{};
    uint32_t dirty_groups_ = 0;  // bit i: group i must be (re)bound before the next draw
};

// Records a layout transition of the given subresources (plus nothing else) into `out`.
void add_transition(std::vector<VkImageMemoryBarrier2>& out, const VulkanTexture& texture, uint32_t mip, uint32_t mip_count, uint32_t layer,
                    uint32_t layer_count, rhi::TextureAccess to);
// The image layout a tracked state means for this texture.
VkImageLayout vk_layout(const VulkanTexture& texture, rhi::TextureAccess access);
// One vkCmdPipelineBarrier2: a global ALL_COMMANDS write -> read|write memory barrier plus the
// image barriers. Simple and always correct, which is what a CPU rasterizer wants anyway.
void emit_barriers(VkCommandBuffer cmd, const std::vector<VkImageMemoryBarrier2>& images);

// ---- swapchain (swapchain.cpp) ---------------------------------------------------------------
std::unique_ptr<rhi::Swapchain> make_swapchain(VulkanDevice& device, uint32_t width, uint32_t height, bool vsync);

// ---- the device (device.cpp) -----------------------------------------------------------------
struct DeviceCaps {
    bool depth_clamp = false;
    bool anisotropy = false;
    float max_anisotropy = 1.0f;
    uint32_t max_stage_sampled_images = 0;  // per stage and per set, the smaller
    float timestamp_period_ns = 1.0f;
    uint32_t timestamp_valid_bits = 0;
    bool debug_utils = false;  // labels and object names available
};

class VulkanDevice final : public rhi::Device {
public:
    explicit VulkanDevice(const rhi::DeviceDesc& desc);
    ~VulkanDevice() override;

    const rhi::DeviceInfo& info() const override { return info_; }
    HM_RHI_DEVICE_OVERRIDES  // every do_ hook of rhi/include/hm/rhi/commands.h
    uint64_t live_objects() const override { return live_; }
    uint64_t allocated_bytes() const override { return allocated_; }
    uint64_t peak_allocated_bytes() const override { return peak_allocated_; }

    // ---- for the other files of the backend ----
    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physical() const { return physical_; }
    VkDevice device() const { return device_; }
    const CommandFns& command_fns() const { return command_fns_; }
    VkQueue queue() const { return queue_; }
    uint32_t queue_family() const { return queue_family_; }
    VkSurfaceKHR surface() const { return surface_; }
    const DeviceCaps& caps() const { return caps_; }

    void object_created() { ++live_; }
    void object_destroyed() { --live_; }
    // Every vkAllocateMemory / vkFreeMemory of the backend reports its size here.
    void memory_allocated(uint64_t bytes) {
        allocated_ += bytes;
        peak_allocated_ = std::max(peak_allocated_, allocated_);
    }
    void memory_freed(uint64_t bytes) { allocated_ -= bytes; }
    void add_message(rhi::MessageSeverity severity, rhi::MessageType type, std::string text);

    uint32_t memory_type(uint32_t type_bits, rhi::Memory memory, const std::string& object) const;
    // Runs `destroy` once the GPU can no longer be using what it frees: after every submission
    // made so far has completed.
    void defer(std::function<void()> destroy);
    // A recording in the recording state: a recycled one (command buffer, query pool and fence
    // kept from a retired submission) or a new one. Creating a query pool and a command buffer
    // per list was most of the fixed cost of a frame.
    std::unique_ptr<Recording> begin_recording();
    // Records `record` into a one-time command buffer (with full barriers around it), submits
    // and waits for it. Used by uploads and readbacks.
    void immediate(const std::function<void(VkCommandBuffer)>& record);
    // Submits a finished command buffer; returns its serial. `wait`/`signal` are binary semaphores.
    // `id`: the RHI submission it is (0: the backend's own upload or readback).
    uint64_t submit_recording(std::unique_ptr<Recording> rec, VkSemaphore wait, VkSemaphore signal, rhi::SubmissionId id);
    void wait_serial(uint64_t serial);
    // Frees a recording that was never submitted.
    void discard_recording(std::unique_ptr<Recording> rec);
    // The swapchain hands over the acquire semaphore; the next submission waits on it.
    void set_pending_acquire(VkSemaphore s) { pending_acquire_ = s; }
    VkSemaphore take_pending_acquire() { return std::exchange(pending_acquire_, VK_NULL_HANDLE); }

    VkDescriptorSet allocate_descriptor_set(VkDescriptorSetLayout layout, VkDescriptorPool& pool, const std::string& name);
    VkDescriptorSetLayout empty_set_layout() const { return empty_set_layout_; }
    void set_object_name(VkObjectType type, uint64_t handle, const std::string& name) const;

    // The pipeline cache every pipeline is created through (pipeline_cache.cpp): loaded from
    // DeviceDesc::pipeline_cache_dir at creation, written back at destruction; VK_NULL_HANDLE
    // (no cache) when the on-disk one is off.
    VkPipelineCache pipeline_cache() const { return pipeline_cache_; }

    PFN_vkCmdBeginDebugUtilsLabelEXT cmd_begin_label = nullptr;
    PFN_vkCmdEndDebugUtilsLabelEXT cmd_end_label = nullptr;

private:
    struct InFlight {
        uint64_t serial;
        std::unique_ptr<Recording> rec;
        rhi::SubmissionId id;  // 0: internal
    };
    void free_recording(Recording& rec);
    static constexpr size_t kSpareRecordings = 4;
    void create_instance(const rhi::DeviceDesc& desc);
    void pick_physical_device(const rhi::DeviceDesc& desc);
    void create_logical_device(const rhi::DeviceDesc& desc);
    // Retires finished submissions; `block` waits for all of them.
    void retire(bool block);
    void retire_one(InFlight& f);
    void run_deferred();
    // pipeline_cache.cpp. open: never throws for a bad file (it warns and starts empty).
    void open_pipeline_cache(const rhi::DeviceDesc& desc);
    void save_pipeline_cache();

    rhi::DeviceInfo info_;
    DeviceCaps caps_;
    // SwiftShader: refresh cube-face borders after uploads with a blit (write_texture).
    bool cube_blit_refresh_ = false;
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkSurfaceKHR surface_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkPhysicalDeviceMemoryProperties memory_props_{};
    VkPhysicalDeviceProperties physical_props_{};  // the pipeline cache's device identity
    VkPipelineCache pipeline_cache_ = VK_NULL_HANDLE;
    std::optional<rhi::PipelineCacheFile> cache_file_;
    VkDevice device_ = VK_NULL_HANDLE;
    CommandFns command_fns_;
    VkQueue queue_ = VK_NULL_HANDLE;
    uint32_t queue_family_ = 0;
    VkCommandPool command_pool_ = VK_NULL_HANDLE;
    VkDescriptorSetLayout empty_set_layout_ = VK_NULL_HANDLE;
    std::vector<VkDescriptorPool> descriptor_pools_;
    PFN_vkSetDebugUtilsObjectNameEXT set_object_name_fn_ = nullptr;

    uint64_t next_serial_ = 1;
    uint64_t completed_serial_ = 0;
    rhi::SubmissionId completed_id_ = 0;  // the last RHI submission retired
    std::deque<InFlight> in_flight_;
    std::map<rhi::SubmissionId, SubmissionResults> results_;    // retired, not yet collected
    std::vector<std::unique_ptr<Recording>> spare_recordings_;  // retired, ready to record again
    std::deque<std::pair<uint64_t, std::function<void()>>> deferred_;
    VkSemaphore pending_acquire_ = VK_NULL_HANDLE;

    uint64_t live_ = 0;
    uint64_t allocated_ = 0;
    uint64_t peak_allocated_ = 0;
    std::mutex messages_mutex_;
    std::vector<rhi::Message> messages_;

    friend VkBool32 VKAPI_PTR debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT, VkDebugUtilsMessageTypeFlagsEXT,
                                             const VkDebugUtilsMessengerCallbackDataEXT*, void*);
};

}  // namespace hm::vk
