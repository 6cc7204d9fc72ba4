// Buffers, textures, samplers, shaders, bind group layouts and bind groups.
#include <algorithm>

#include "vk_internal.h"

namespace hm::vk {

// ---- buffers -----------------------------------------------------------------------------------

RawBuffer::RawBuffer(VulkanDevice& device, uint64_t size, VkBufferUsageFlags usage, rhi::Memory memory, const std::string& name)
    : device_(device), size_(size) {
    VkDevice dev = device.device();
    VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    ci.size = std::max<uint64_t>(size, 4);  // zero-sized buffers are invalid in Vulkan
    ci.usage = usage;
    ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    check(vkCreateBuffer(dev, &ci, nullptr, &buffer_), "vkCreateBuffer", name);
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(dev, buffer_, &req);
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    try {
        ai.memoryTypeIndex = device.memory_type(req.memoryTypeBits, memory, name);
        check(vkAllocateMemory(dev, &ai, nullptr, &memory_), "vkAllocateMemory", name);
        allocation_size_ = ai.allocationSize;
        device.memory_allocated(allocation_size_);
        check(vkBindBufferMemory(dev, buffer_, memory_, 0), "vkBindBufferMemory", name);
        if (memory != rhi::Memory::GpuOnly) {
            void* p = nullptr;
            check(vkMapMemory(dev, memory_, 0, VK_WHOLE_SIZE, 0, &p), "vkMapMemory", name);
            mapped_ = static_cast<std::byte*>(p);
        }
    } catch (...) {
        if (memory_) vkFreeMemory(dev, memory_, nullptr);
        device.memory_freed(allocation_size_);
        vkDestroyBuffer(dev, buffer_, nullptr);
        throw;
    }
    device.set_object_name(VK_OBJECT_TYPE_BUFFER, reinterpret_cast<uint64_t>(buffer_), name);
}

RawBuffer::~RawBuffer() {
    device_.defer([d = &device_, dev = device_.device(), b = buffer_, m = memory_, bytes = allocation_size_] {
        vkDestroyBuffer(dev, b, nullptr);
        vkFreeMemory(dev, m, nullptr);  // unmaps implicitly
        d->memory_freed(bytes);
    });
}

namespace {
VkBufferUsageFlags buffer_usage(uint32_t u) {
    // Transfers are always allowed: write_buffer/read_buffer stage through copies.
    VkBufferUsageFlags out = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    if (u & rhi::kBufferVertex) out |= VK_BUFFER_USAGE_VERTEX_BUFFER_BIT;
    if (u & rhi::kBufferIndex) out |= VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
    if (u & rhi::kBufferUniform) out |= VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT;
    if (u & rhi::kBufferStorage) out |= VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    if (u & rhi::kBufferIndirect) out |= VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
    return out;
}

}  // namespace

VulkanBuffer::VulkanBuffer(VulkanDevice& device, const rhi::BufferDesc& desc)
    : rhi::Buffer(desc), device_(device), raw_(device, desc.size, buffer_usage(desc.usage), desc.memory, desc.name) {
    device_.object_created();
}

VulkanBuffer::~VulkanBuffer() { device_.object_destroyed(); }

// ---- textures ----------------------------------------------------------------------------------

namespace {
VkImageUsageFlags image_usage(const rhi::TextureDesc& d) {
    VkImageUsageFlags out = VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    if (d.usage & rhi::kTextureSampled) out |= VK_IMAGE_USAGE_SAMPLED_BIT;
    if (d.usage & rhi::kTextureStorage) out |= VK_IMAGE_USAGE_STORAGE_BIT;
    if (d.usage & rhi::kTextureRenderTarget) {
        out |= rhi::is_depth(d.format) ? VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT : VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    }
    return out;
}

VkImageViewType full_view_type(rhi::TextureType t) {
    switch (t) {
        case rhi::TextureType::Tex2D: return VK_IMAGE_VIEW_TYPE_2D;
        case rhi::TextureType::Tex2DArray: return VK_IMAGE_VIEW_TYPE_2D_ARRAY;
        case rhi::TextureType::Cube: return VK_IMAGE_VIEW_TYPE_CUBE;
    }
    return VK_IMAGE_VIEW_TYPE_2D;
}
}  // namespace

VulkanTexture::VulkanTexture(VulkanDevice& device, const rhi::TextureDesc& desc)
    : rhi::Texture(desc), device_(device), aspect_(aspect_of(desc.format)) {
    VkDevice dev = device.device();
    VkImageCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    ci.flags = desc.type == rhi::TextureType::Cube ? VK_IMAGE_CREATE_CUBE_COMPATIBLE_BIT : 0;
    ci.imageType = VK_IMAGE_TYPE_2D;
    ci.format = to_vk(desc.format);
    ci.extent = {desc.width, desc.height, 1};
    ci.mipLevels = desc.mips;
    ci.arrayLayers = desc.layers;
    ci.samples = VkSampleCountFlagBits(desc.samples);  // the bits are the counts
    ci.tiling = VK_IMAGE_TILING_OPTIMAL;
    ci.usage = image_usage(desc);
    ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ci.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;

    VkImageFormatProperties fp;
    if (vkGetPhysicalDeviceImageFormatProperties(device.physical(), ci.format, ci.imageType, ci.tiling, ci.usage, ci.flags, &fp) !=
        VK_SUCCESS) {
        throw rhi::Error::unsupported(std::string("format ") + rhi::to_string(desc.format) + " with this usage",
                                      "Vulkan: create_texture('" + desc.name + "'): format " + rhi::to_string(desc.format) +
                                          " does not support this usage on '" + device.info().device_name + "'" +
                                          (desc.format == rhi::Format::BC5 ? " (check DeviceInfo::bc_compression)" : ""));
    }
    check(vkCreateImage(dev, &ci, nullptr, &image_), "vkCreateImage", desc.name);
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(dev, image_, &req);
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    try {
        ai.memoryTypeIndex = device.memory_type(req.memoryTypeBits, rhi::Memory::GpuOnly, desc.name);
        check(vkAllocateMemory(dev, &ai, nullptr, &memory_), "vkAllocateMemory", desc.name);
        allocation_size_ = ai.allocationSize;
        device.memory_allocated(allocation_size_);
        check(vkBindImageMemory(dev, image_, memory_, 0), "vkBindImageMemory", desc.name);
        sampled_view_ = view(full_view_type(desc.type), 0, desc.mips, 0, desc.layers);
    } catch (...) {
        for (auto& [key, v] : views_) vkDestroyImageView(dev, v, nullptr);
        if (memory_) vkFreeMemory(dev, memory_, nullptr);
        device.memory_freed(allocation_size_);
        vkDestroyImage(dev, image_, nullptr);
        throw;
    }
    device.set_object_name(VK_OBJECT_TYPE_IMAGE, reinterpret_cast<uint64_t>(image_), desc.name);
    device_.object_created();
}

VulkanTexture::VulkanTexture(VulkanDevice& device, const rhi::TextureDesc& desc, VkImage borrowed)
    : rhi::Texture(desc), device_(device), image_(borrowed), owned_(false), aspect_(aspect_of(desc.format)) {
    sampled_view_ = view(VK_IMAGE_VIEW_TYPE_2D, 0, 1, 0, 1);
}

VulkanTexture::~VulkanTexture() {
    std::vector<VkImageView> views;
    for (auto& [key, v] : views_) views.push_back(v);
    device_.defer([d = &device_, dev = device_.device(), views = std::move(views), image = owned_ ? image_ : VK_NULL_HANDLE,
                   memory = memory_, bytes = allocation_size_] {
        for (VkImageView v : views) vkDestroyImageView(dev, v, nullptr);
        if (image) vkDestroyImage(dev, image, nullptr);
        if (memory) vkFreeMemory(dev, memory, nullptr);
        d->memory_freed(bytes);
    });
    if (owned_) device_.object_destroyed();
}

VkImageView VulkanTexture::view(VkImageViewType type, uint32_t mip, uint32_t mip_count, uint32_t layer, uint32_t layer_count) const {
    if (layer_count == 0) layer_count = desc_.layers - layer;
    auto key = std::make_tuple(int(type), mip, mip_count, layer, layer_count);
    if (auto it = views_.find(key); it != views_.end()) return it->second;
    VkImageViewCreateInfo ci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    ci.image = image_;
    ci.viewType = type;
    ci.format = to_vk(desc_.format);
    ci.subresourceRange = {aspect_, mip, mip_count, layer, layer_count};
    VkImageView v = VK_NULL_HANDLE;
    check(vkCreateImageView(device_.device(), &ci, nullptr, &v), "vkCreateImageView", name());
    views_.emplace(key, v);
    return v;
}

// ---- samplers ----------------------------------------------------------------------------------

namespace {
VkSamplerAddressMode to_vk(rhi::Wrap w) {
    switch (w) {
        case rhi::Wrap::Repeat: return VK_SAMPLER_ADDRESS_MODE_REPEAT;
        case rhi::Wrap::MirroredRepeat: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
        case rhi::Wrap::ClampToEdge: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
        case rhi::Wrap::ClampToBorder: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER;
    }
    return VK_SAMPLER_ADDRESS_MODE_REPEAT;
}
VkFilter to_vk(rhi::Filter f) { return f == rhi::Filter::Nearest ? VK_FILTER_NEAREST : VK_FILTER_LINEAR; }
}  // namespace

VulkanSampler::VulkanSampler(VulkanDevice& device, const rhi::SamplerDesc& desc) : rhi::Sampler(desc), device_(device) {
    VkSamplerCreateInfo ci{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    ci.magFilter = to_vk(desc.mag_filter);
    ci.minFilter = to_vk(desc.min_filter);
    ci.mipmapMode = desc.mip_filter == rhi::Filter::Nearest ? VK_SAMPLER_MIPMAP_MODE_NEAREST : VK_SAMPLER_MIPMAP_MODE_LINEAR;
    ci.addressModeU = to_vk(desc.wrap_u);
    ci.addressModeV = to_vk(desc.wrap_v);
    ci.addressModeW = to_vk(desc.wrap_w);
    ci.minLod = desc.min_lod;
    ci.maxLod = desc.max_lod;
    if (desc.max_anisotropy > 1.0f && device.info().max_anisotropy > 1.0f) {
        ci.anisotropyEnable = VK_TRUE;
        ci.maxAnisotropy = std::min(desc.max_anisotropy, device.info().max_anisotropy);
    }
    if (desc.compare) {
        ci.compareEnable = VK_TRUE;
        ci.compareOp = vk::to_vk(*desc.compare);
    }
    ci.borderColor = desc.border_white ? VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE : VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK;
    check(vkCreateSampler(device.device(), &ci, nullptr, &sampler_), "vkCreateSampler", desc.name);
    device_.object_created();
}

VulkanSampler::~VulkanSampler() {
    device_.defer([dev = device_.device(), s = sampler_] { vkDestroySampler(dev, s, nullptr); });
    device_.object_destroyed();
}

// ---- shaders -----------------------------------------------------------------------------------

VulkanShader::VulkanShader(VulkanDevice& device, const rhi::ShaderDesc& desc) : rhi::Shader(desc), device_(device) {
    VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    ci.codeSize = desc.spirv.size() * sizeof(uint32_t);
    ci.pCode = desc.spirv.data();
    check(vkCreateShaderModule(device.device(), &ci, nullptr, &module_), "vkCreateShaderModule", desc.name);
    device.set_object_name(VK_OBJECT_TYPE_SHADER_MODULE, reinterpret_cast<uint64_t>(module_), desc.name);
    device_.object_created();
}

VulkanShader::~VulkanShader() {
    device_.defer([dev = device_.device(), m = module_] { vkDestroyShaderModule(dev, m, nullptr); });
    device_.object_destroyed();
}

// ---- bind group layouts ------------------------------------------------------------------------

namespace {
VkDescriptorType descriptor_type(rhi::BindingType t) {
    switch (t) {
        case rhi::BindingType::UniformBuffer: return VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
        case rhi::BindingType::StorageBuffer: return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        case rhi::BindingType::SampledTexture: return VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        case rhi::BindingType::StorageTexture: return VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    }
    return VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
}
}  // namespace

VulkanBindGroupLayout::VulkanBindGroupLayout(VulkanDevice& device, const rhi::BindGroupLayoutDesc& desc)
    : rhi::BindGroupLayout(desc), device_(device) {
    std::vector<VkDescriptorSetLayoutBinding> bindings;
    std::vector<VkDescriptorBindingFlags> flags;
    for (const auto& e : desc.entries) {
        VkDescriptorSetLayoutBinding b{};
        b.binding = e.binding;
        b.descriptorType = descriptor_type(e.type);
        b.descriptorCount = e.array_count ? e.array_count : 1;
        b.stageFlags = to_vk_stages(e.stages);
        bindings.push_back(b);
        // A texture array: elements no group writes are never read (descriptor indexing), and
        // update-after-bind, whose limits are the large ones (SwiftShader: 64 samplers per
        // stage without it); the group is written once, before any use, all the same.
        flags.push_back(e.array_count ? VK_DESCRIPTOR_BINDING_PARTIALLY_BOUND_BIT | VK_DESCRIPTOR_BINDING_UPDATE_AFTER_BIND_BIT : 0);
        array_descriptors_ += e.array_count;
    }
    VkDescriptorSetLayoutBindingFlagsCreateInfo fci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_BINDING_FLAGS_CREATE_INFO};
    fci.bindingCount = uint32_t(flags.size());
    fci.pBindingFlags = flags.data();
    VkDescriptorSetLayoutCreateInfo ci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    if (array_descriptors_) {
        ci.pNext = &fci;
        ci.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_UPDATE_AFTER_BIND_POOL_BIT;
    }
    ci.bindingCount = uint32_t(bindings.size());
    ci.pBindings = bindings.data();
    check(vkCreateDescriptorSetLayout(device.device(), &ci, nullptr, &layout_), "vkCreateDescriptorSetLayout", desc.name);
    device_.object_created();
}

VulkanBindGroupLayout::~VulkanBindGroupLayout() {
    device_.defer([dev = device_.device(), l = layout_] { vkDestroyDescriptorSetLayout(dev, l, nullptr); });
    device_.object_destroyed();
}

// ---- bind groups -------------------------------------------------------------------------------

VulkanBindGroup::VulkanBindGroup(VulkanDevice& device, const rhi::BindGroupDesc& desc) : rhi::BindGroup(desc), device_(device) {
    const auto& layout = static_cast<const VulkanBindGroupLayout&>(*desc.layout);
    const auto& lentries = layout.desc().entries;

    // Descriptor infos must stay at fixed addresses until vkUpdateDescriptorSets.
    std::vector<VkDescriptorBufferInfo> buffer_infos;
    std::vector<VkDescriptorImageInfo> image_infos;
    std::vector<VkWriteDescriptorSet> writes;

    // An array binding has one entry per element written (the others stay unbound).
    std::vector<std::pair<const rhi::BindingLayoutEntry*, const rhi::BindGroupEntry*>> items;
    for (const auto& l : lentries)
        for (const rhi::BindGroupEntry& x : desc.entries)
            if (x.binding == l.binding) items.emplace_back(&l, &x);
    buffer_infos.reserve(items.size());
    image_infos.reserve(items.size());
    for (const auto& [lp, ep] : items) {
        const rhi::BindingLayoutEntry& l = *lp;
        const rhi::BindGroupEntry& e = *ep;
        VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.dstBinding = l.binding;
        w.dstArrayElement = l.array_count ? e.array_element : 0;
        w.descriptorCount = 1;
        w.descriptorType = descriptor_type(l.type);

        if (l.type == rhi::BindingType::UniformBuffer || l.type == rhi::BindingType::StorageBuffer) {
            const auto& b = static_cast<const VulkanBuffer&>(*e.buffer);
            buffer_infos.push_back({b.handle(), e.offset, e.size ? e.size : VK_WHOLE_SIZE});
            w.pBufferInfo = &buffer_infos.back();
        } else if (l.type == rhi::BindingType::StorageTexture) {
            const auto& t = static_cast<const VulkanTexture&>(*e.texture);
            // The image view matches the shader's image type; Tex2D of an array binds layer 0.
            VkImageView v = VK_NULL_HANDLE;
            switch (l.texture_type) {
                case rhi::TextureType::Tex2D: v = t.view(VK_IMAGE_VIEW_TYPE_2D, e.mip, 1, 0, 1); break;
                case rhi::TextureType::Tex2DArray: v = t.view(VK_IMAGE_VIEW_TYPE_2D_ARRAY, e.mip, 1, 0, 0); break;
                case rhi::TextureType::Cube: v = t.view(VK_IMAGE_VIEW_TYPE_CUBE, e.mip, 1, 0, 6); break;
            }
            image_infos.push_back({VK_NULL_HANDLE, v, VK_IMAGE_LAYOUT_GENERAL});
            w.pImageInfo = &image_infos.back();
        } else {
            const auto& t = static_cast<const VulkanTexture&>(*e.texture);
            const auto& s = static_cast<const VulkanSampler&>(*e.sampler);
            // Depth textures are sampled in SHADER_READ_ONLY_OPTIMAL too (valid for the depth
            // aspect), which keeps one sampled layout for every format.
            image_infos.push_back({s.handle(), t.sampled_view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
            w.pImageInfo = &image_infos.back();
        }
        writes.push_back(w);
    }

    if (layout.array_descriptors()) {
        // A texture array may exceed the shared pools' sizes: it gets a pool of its own.
        const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, uint32_t(lentries.size()) + layout.array_descriptors()};
        const VkDescriptorPoolSize sizes[] = {size,
                                              {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, uint32_t(lentries.size())},
                                              {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, uint32_t(lentries.size())},
                                              {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, uint32_t(lentries.size())}};
        VkDescriptorPoolCreateInfo ci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        ci.flags = VK_DESCRIPTOR_POOL_CREATE_UPDATE_AFTER_BIND_BIT;
        ci.maxSets = 1;
        ci.poolSizeCount = uint32_t(std::size(sizes));
        ci.pPoolSizes = sizes;
        check(vkCreateDescriptorPool(device.device(), &ci, nullptr, &own_pool_), "vkCreateDescriptorPool", desc.name);
        VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        ai.descriptorPool = own_pool_;
        ai.descriptorSetCount = 1;
        const VkDescriptorSetLayout lh = layout.handle();
        ai.pSetLayouts = &lh;
        check(vkAllocateDescriptorSets(device.device(), &ai, &set_), "vkAllocateDescriptorSets", desc.name);
    } else {
        set_ = device.allocate_descriptor_set(layout.handle(), pool_, desc.name);
    }
    for (auto& w : writes) w.dstSet = set_;
    vkUpdateDescriptorSets(device.device(), uint32_t(writes.size()), writes.data(), 0, nullptr);
    device_.object_created();
}

VulkanBindGroup::~VulkanBindGroup() {
    if (own_pool_)
        device_.defer([dev = device_.device(), p = own_pool_] { vkDestroyDescriptorPool(dev, p, nullptr); });
    else
        device_.defer([dev = device_.device(), p = pool_, s = set_] { vkFreeDescriptorSets(dev, p, 1, &s); });
    device_.object_destroyed();
}

}  // namespace hm::vk
