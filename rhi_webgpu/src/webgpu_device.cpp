// The WebGPU device: Dawn's instance, adapter and device; buffers, textures, samplers, shaders,
// bind groups and pipelines; uploads, readbacks and submissions. Commands: webgpu_commands.cpp.
#include <cstring>
#include <thread>

#include "hm/rhi/reflection.h"
#include "hm/rhi_webgpu/webgpu_device.h"
#include "spirv_bridge.h"
#include "webgpu_internal.h"
#include "wgpu_enums.h"

namespace hm::webgpu {

WGPUTextureFormat to_wgpu(rhi::Format f) {
    using F = rhi::Format;
    switch (f) {
        case F::RGBA8: return lib::RGBA8Unorm;
        case F::RGBA8_SRGB: return lib::RGBA8UnormSrgb;
        case F::BGRA8: return lib::BGRA8Unorm;
        case F::BGRA8_SRGB: return lib::BGRA8UnormSrgb;
        case F::RGBA16F: return lib::RGBA16Float;
        case F::RGBA32F: return lib::RGBA32Float;
        case F::R11G11B10F: return lib::RG11B10Ufloat;
        case F::RGB10A2: return lib::RGB10A2Unorm;
        case F::R8: return lib::R8Unorm;
        case F::RG8: return lib::RG8Unorm;
        case F::RG16F: return lib::RG16Float;
        case F::R16F: return lib::R16Float;
        case F::R32F: return lib::R32Float;
        case F::RG32F: return lib::RG32Float;
        case F::R32UI: return lib::R32Uint;
        case F::BC5: return lib::BC5RGUnorm;
        case F::D32F: return lib::Depth32Float;
        case F::Undefined: break;
    }
    return WGPUTextureFormat_Undefined;
}

namespace {

bool is_32f(rhi::Format f) { return f == rhi::Format::RGBA32F || f == rhi::Format::R32F || f == rhi::Format::RG32F; }

WGPUTextureViewDimension view_dimension(rhi::TextureType t) {
    switch (t) {
        case rhi::TextureType::Tex2D: return WGPUTextureViewDimension_2D;
        case rhi::TextureType::Tex2DArray: return WGPUTextureViewDimension_2DArray;
        case rhi::TextureType::Cube: return WGPUTextureViewDimension_Cube;
    }
    return WGPUTextureViewDimension_2D;
}

WGPUAddressMode address(rhi::Wrap w) {
    switch (w) {
        case rhi::Wrap::Repeat: return WGPUAddressMode_Repeat;
        case rhi::Wrap::MirroredRepeat: return WGPUAddressMode_MirrorRepeat;
        // WebGPU has no border colour: clamp to edge (docs/porting.md lists the gap).
        case rhi::Wrap::ClampToEdge:
        case rhi::Wrap::ClampToBorder: return WGPUAddressMode_ClampToEdge;
    }
    return WGPUAddressMode_Repeat;
}

WGPUCompareFunction compare(rhi::CompareOp op) {
    switch (op) {
        case rhi::CompareOp::Never: return WGPUCompareFunction_Never;
        case rhi::CompareOp::Less: return WGPUCompareFunction_Less;
        case rhi::CompareOp::Equal: return WGPUCompareFunction_Equal;
        case rhi::CompareOp::LessOrEqual: return WGPUCompareFunction_LessEqual;
        case rhi::CompareOp::Greater: return WGPUCompareFunction_Greater;
        case rhi::CompareOp::NotEqual: return WGPUCompareFunction_NotEqual;
        case rhi::CompareOp::GreaterOrEqual: return WGPUCompareFunction_GreaterEqual;
        case rhi::CompareOp::Always: return WGPUCompareFunction_Always;
    }
    return WGPUCompareFunction_Always;
}

WGPUBlendFactor blend_factor(rhi::BlendFactor f) {
    using B = rhi::BlendFactor;
    switch (f) {
        case B::Zero: return WGPUBlendFactor_Zero;
        case B::One: return WGPUBlendFactor_One;
        case B::SrcColor: return WGPUBlendFactor_Src;
        case B::OneMinusSrcColor: return WGPUBlendFactor_OneMinusSrc;
        case B::SrcAlpha: return WGPUBlendFactor_SrcAlpha;
        case B::OneMinusSrcAlpha: return WGPUBlendFactor_OneMinusSrcAlpha;
        case B::DstColor: return WGPUBlendFactor_Dst;
        case B::OneMinusDstColor: return WGPUBlendFactor_OneMinusDst;
        case B::DstAlpha: return WGPUBlendFactor_DstAlpha;
        case B::OneMinusDstAlpha: return WGPUBlendFactor_OneMinusDstAlpha;
    }
    return WGPUBlendFactor_One;
}

WGPUBlendOperation blend_op(rhi::BlendOp op) {
    switch (op) {
        case rhi::BlendOp::Add: return WGPUBlendOperation_Add;
        case rhi::BlendOp::Subtract: return WGPUBlendOperation_Subtract;
        case rhi::BlendOp::ReverseSubtract: return WGPUBlendOperation_ReverseSubtract;
        case rhi::BlendOp::Min: return WGPUBlendOperation_Min;
        case rhi::BlendOp::Max: return WGPUBlendOperation_Max;
    }
    return WGPUBlendOperation_Add;
}

WGPUVertexFormat vertex_format(rhi::VertexFormat f) {
    switch (f) {
        case rhi::VertexFormat::Float: return WGPUVertexFormat_Float32;
        case rhi::VertexFormat::Float2: return WGPUVertexFormat_Float32x2;
        case rhi::VertexFormat::Float3: return WGPUVertexFormat_Float32x3;
        case rhi::VertexFormat::Float4: return WGPUVertexFormat_Float32x4;
        case rhi::VertexFormat::UByte4Norm: return WGPUVertexFormat_Unorm8x4;
        case rhi::VertexFormat::UShort2Norm: return WGPUVertexFormat_Unorm16x2;
        case rhi::VertexFormat::Uint: return WGPUVertexFormat_Uint32;
    }
    return WGPUVertexFormat_Float32;
}

WGPUShaderStage stages(uint32_t s) {
    WGPUShaderStage out = WGPUShaderStage_None;
    if (s & rhi::kStageVertex) out |= WGPUShaderStage_Vertex;
    if (s & rhi::kStageFragment) out |= WGPUShaderStage_Fragment;
    if (s & rhi::kStageCompute) out |= WGPUShaderStage_Compute;
    return out;
}

uint32_t align_up(uint32_t v, uint32_t a) { return (v + a - 1) / a * a; }

// Row layout of a texel copy (bytesPerRow must be a multiple of 256 for buffer copies).
struct CopyRows {
    uint32_t row_bytes, padded, rows;
};
CopyRows copy_rows(rhi::Format f, uint32_t w, uint32_t h) {
    if (rhi::is_compressed(f)) return {((w + 3) / 4) * rhi::texel_size(f), align_up(((w + 3) / 4) * rhi::texel_size(f), 256), (h + 3) / 4};
    return {w * rhi::texel_size(f), align_up(w * rhi::texel_size(f), 256), h};
}

}  // namespace

// ---- Objects ------------------------------------------------------------------------------------
WgBuffer::WgBuffer(WebGpuDevice& d, const rhi::BufferDesc& desc) : rhi::Buffer(desc), device_(d), live_(d.live()) {
    size_ = (desc.size + 3) & ~uint64_t(3);  // WebGPU copies and writes work in 4-byte units
    WGPUBufferDescriptor bd = WGPU_BUFFER_DESCRIPTOR_INIT;
    bd.label = view(desc.name);
    bd.size = size_;
    bd.usage = WGPUBufferUsage_CopySrc | WGPUBufferUsage_CopyDst;
    if (desc.usage & rhi::kBufferVertex) bd.usage |= WGPUBufferUsage_Vertex;
    if (desc.usage & rhi::kBufferIndex) bd.usage |= WGPUBufferUsage_Index;
    if (desc.usage & rhi::kBufferUniform) bd.usage |= WGPUBufferUsage_Uniform;
    if (desc.usage & rhi::kBufferStorage) bd.usage |= WGPUBufferUsage_Storage;
    if (desc.usage & rhi::kBufferIndirect) bd.usage |= WGPUBufferUsage_Indirect;
    buffer_ = BufferH(d.checked("create_buffer '" + desc.name + "'", [&] { return api().DeviceCreateBuffer(d.device(), &bd); }));
    d.charge(int64_t(size_));
}
WgBuffer::~WgBuffer() { device_.charge(-int64_t(size_)); }

WgTexture::WgTexture(WebGpuDevice& d, const rhi::TextureDesc& desc)
    : rhi::Texture(desc),
      device_(d),
      live_(d.live()),
      wgpu_format_(desc.usage & rhi::kTextureStorage ? storage_format(desc.format) : desc.format) {
    WGPUTextureDescriptor td = WGPU_TEXTURE_DESCRIPTOR_INIT;
    td.label = view(desc.name);
    td.size = {desc.width, desc.height, desc.layers};
    td.format = to_wgpu(wgpu_format_);
    td.mipLevelCount = desc.mips;
    td.sampleCount = desc.samples;
    td.dimension = WGPUTextureDimension_2D;
    if (desc.samples > 1) {
        td.usage = WGPUTextureUsage_RenderAttachment;
    } else {
        td.usage = WGPUTextureUsage_CopySrc | WGPUTextureUsage_CopyDst;
        if (desc.usage & rhi::kTextureSampled) td.usage |= WGPUTextureUsage_TextureBinding;
        if (desc.usage & rhi::kTextureRenderTarget) td.usage |= WGPUTextureUsage_RenderAttachment;
        if (desc.usage & rhi::kTextureStorage) td.usage |= WGPUTextureUsage_StorageBinding;
    }
    texture_ = TextureH(d.checked("create_texture '" + desc.name + "' (" + rhi::to_string(desc.format) + ")",
                                  [&] { return api().DeviceCreateTexture(d.device(), &td); }));
    for (uint32_t m = 0; m < desc.mips; ++m) bytes_ += rhi::image_bytes(wgpu_format_, width(m), height(m)) * desc.layers;
    bytes_ *= desc.samples;
    d.charge(int64_t(bytes_));
    if (desc.type == rhi::TextureType::Cube) faces_written_.assign(desc.mips, 0);
}
WgTexture::~WgTexture() { device_.charge(-int64_t(bytes_)); }

bool WgTexture::note_cube_write(uint32_t mip, uint32_t layer) {
    if (mip >= faces_written_.size() || layer >= 6) return false;
    faces_written_[mip] |= uint8_t(1u << layer);
    return faces_written_[mip] == 0x3F;
}

WGPUTextureView WgTexture::view_2d(uint32_t mip, uint32_t layer) const {
    std::string key = "2d:" + std::to_string(mip) + ":" + std::to_string(layer);
    auto& v = views_[key];
    if (!v) {
        WGPUTextureViewDescriptor vd = WGPU_TEXTURE_VIEW_DESCRIPTOR_INIT;
        vd.dimension = WGPUTextureViewDimension_2D;
        vd.baseMipLevel = mip;
        vd.mipLevelCount = 1;
        vd.baseArrayLayer = layer;
        vd.arrayLayerCount = 1;
        v = ViewH(api().TextureCreateView(texture_.get(), &vd));
    }
    return v.get();
}

WGPUTextureView WgTexture::sampled_view() const {
    auto& v = views_["sampled"];
    if (!v) {
        WGPUTextureViewDescriptor vd = WGPU_TEXTURE_VIEW_DESCRIPTOR_INIT;
        vd.dimension = view_dimension(desc_.type);
        vd.mipLevelCount = desc_.mips;
        vd.arrayLayerCount = desc_.layers;
        v = ViewH(api().TextureCreateView(texture_.get(), &vd));
    }
    return v.get();
}

WGPUTextureView WgTexture::storage_view(uint32_t mip, rhi::TextureType type) const {
    std::string key = "storage:" + std::to_string(mip) + ":" + std::to_string(int(type));
    auto& v = views_[key];
    if (!v) {
        WGPUTextureViewDescriptor vd = WGPU_TEXTURE_VIEW_DESCRIPTOR_INIT;
        // A Tex2D storage binding of an array texture binds layer 0 (device.h).
        vd.dimension = type == rhi::TextureType::Tex2D ? WGPUTextureViewDimension_2D : WGPUTextureViewDimension_2DArray;
        vd.baseMipLevel = mip;
        vd.mipLevelCount = 1;
        vd.arrayLayerCount = type == rhi::TextureType::Tex2D ? 1 : desc_.layers;
        v = ViewH(api().TextureCreateView(texture_.get(), &vd));
    }
    return v.get();
}

WgSampler::WgSampler(WebGpuDevice& d, const rhi::SamplerDesc& desc) : rhi::Sampler(desc), live_(d.live()) {
    WGPUSamplerDescriptor sd = WGPU_SAMPLER_DESCRIPTOR_INIT;
    sd.label = view(desc.name);
    sd.addressModeU = address(desc.wrap_u);
    sd.addressModeV = address(desc.wrap_v);
    sd.addressModeW = address(desc.wrap_w);
    sd.magFilter = desc.mag_filter == rhi::Filter::Linear ? WGPUFilterMode_Linear : WGPUFilterMode_Nearest;
    sd.minFilter = desc.min_filter == rhi::Filter::Linear ? WGPUFilterMode_Linear : WGPUFilterMode_Nearest;
    sd.mipmapFilter = desc.mip_filter == rhi::Filter::Linear ? WGPUMipmapFilterMode_Linear : WGPUMipmapFilterMode_Nearest;
    sd.lodMinClamp = desc.min_lod;
    sd.lodMaxClamp = std::min(desc.max_lod, 32.0f);
    if (desc.compare) sd.compare = compare(*desc.compare);
    float aniso = std::min(desc.max_anisotropy, d.info().max_anisotropy);
    // WebGPU allows anisotropy only with linear filters everywhere.
    bool all_linear =
        sd.magFilter == WGPUFilterMode_Linear && sd.minFilter == WGPUFilterMode_Linear && sd.mipmapFilter == WGPUMipmapFilterMode_Linear;
    sd.maxAnisotropy = all_linear ? uint16_t(std::max(1.0f, aniso)) : 1;
    sampler_ = SamplerH(d.checked("create_sampler '" + desc.name + "'", [&] { return api().DeviceCreateSampler(d.device(), &sd); }));
    sd.magFilter = sd.minFilter = WGPUFilterMode_Nearest;
    sd.mipmapFilter = WGPUMipmapFilterMode_Nearest;
    sd.maxAnisotropy = 1;
    sd.compare = WGPUCompareFunction_Undefined;
    nearest_ = SamplerH(api().DeviceCreateSampler(d.device(), &sd));
}

WgShader::WgShader(WebGpuDevice& d, const rhi::ShaderDesc& desc)
    : rhi::Shader(desc),
      device_(d),
      live_(d.live()),
      access_(resource_access(desc.spirv)),
      push_needs_storage_(push_block_needs_storage(desc.spirv)) {
    module(rhi::reflect(desc.spirv).push_constant_size ? 0 : -1, push_needs_storage_);  // Tint's errors surface here
}

WGPUShaderModule WgShader::module(int push_set, bool push_storage) const {
    auto& m = modules_[{push_set, push_storage}];
    if (!m) {
        std::vector<uint32_t> words = bridge_spirv(spirv_, push_set, push_storage);
        WGPUShaderSourceSPIRV src = WGPU_SHADER_SOURCE_SPIRV_INIT;
        src.codeSize = uint32_t(words.size());
        src.code = words.data();
        // WGSL's uniformity rule for derivatives (implicit-LOD and compare sampling) is stricter
        // than GLSL's: Dawn's SPIR-V option relaxes it, as GLSL drivers behave.
        WGPUDawnShaderModuleSPIRVOptionsDescriptor options = WGPU_DAWN_SHADER_MODULE_SPIRV_OPTIONS_DESCRIPTOR_INIT;
        options.allowNonUniformDerivatives = true;
        src.chain.next = &options.chain;
        WGPUShaderModuleDescriptor md = WGPU_SHADER_MODULE_DESCRIPTOR_INIT;
        md.nextInChain = &src.chain;
        md.label = view(name());
        m = ModuleH(device_.checked("create_shader '" + name() + "' (Tint's SPIR-V reader)",
                                    [&] { return api().DeviceCreateShaderModule(device_.device(), &md); }));
    }
    return m.get();
}

uint64_t* WgBindGroupLayout::live_counter(WebGpuDevice& d) { return &d.live(); }

SampleKind sample_kind(const WebGpuDevice& d, const rhi::Texture& t, const rhi::Sampler* s) {
    rhi::Format f = t.desc().format;
    if (f == rhi::Format::D32F) return s && s->desc().compare ? SampleKind::Depth : SampleKind::Unfilterable;
    if (f == rhi::Format::R32UI) return SampleKind::Uint;
    if (is_32f(f) && !d.float32_filterable()) return SampleKind::Unfilterable;
    return SampleKind::Float;
}

WgBindGroup::WgBindGroup(WebGpuDevice& d, const rhi::BindGroupDesc& desc) : rhi::BindGroup(desc), device_(d), live_(d.live()), desc_(desc) {
    for (const rhi::BindingLayoutEntry& e : desc.layout->desc().entries) {
        char k = '-';
        if (e.type == rhi::BindingType::SampledTexture)
            for (const rhi::BindGroupEntry& be : desc.entries)
                if (be.binding == e.binding) k = char(sample_kind(d, *be.texture, be.sampler));
        kinds_ += k;
    }
}

WGPUBindGroup WgBindGroup::group(const std::string& key, WGPUBindGroupLayout layout, bool push) const {
    auto& g = groups_[key];
    if (g) return g.get();
    std::vector<WGPUBindGroupEntry> entries;
    const auto& layout_entries = desc_.layout->desc().entries;
    size_t pos = 0;  // the key's entries, one ';' each (WebGpuDevice::layout_key)
    for (size_t i = 0; i < layout_entries.size(); ++i) {
        const rhi::BindingLayoutEntry& le = layout_entries[i];
        const size_t end = key.find(';', pos);
        const bool unused = end != std::string::npos && key[end - 1] == kUnusedEntry;
        pos = end == std::string::npos ? pos : end + 1;
        if (unused) continue;
        const rhi::BindGroupEntry* be = nullptr;
        for (const rhi::BindGroupEntry& e : desc_.entries)
            if (e.binding == le.binding) be = &e;
        WGPUBindGroupEntry w = WGPU_BIND_GROUP_ENTRY_INIT;
        w.binding = texture_binding(le.binding);
        switch (le.type) {
            case rhi::BindingType::UniformBuffer:
            case rhi::BindingType::StorageBuffer: {
                const auto& b = static_cast<const WgBuffer&>(*be->buffer);
                w.buffer = b.handle();
                w.offset = be->offset;
                uint64_t size = be->size ? be->size : b.desc().size - be->offset;
                w.size = size;
                break;
            }
            case rhi::BindingType::SampledTexture: {
                w.textureView = static_cast<const WgTexture&>(*be->texture).sampled_view();
                entries.push_back(w);
                WGPUBindGroupEntry s = WGPU_BIND_GROUP_ENTRY_INIT;
                s.binding = sampler_binding(le.binding);
                const auto& smp = static_cast<const WgSampler&>(*be->sampler);
                SampleKind kind = SampleKind(kinds_[i]);
                s.sampler = kind == SampleKind::Unfilterable || kind == SampleKind::Uint ? smp.nearest() : smp.handle();
                w = s;
                break;
            }
            case rhi::BindingType::StorageTexture:
                w.textureView = static_cast<const WgTexture&>(*be->texture).storage_view(be->mip, le.texture_type);
                break;
        }
        entries.push_back(w);
    }
    if (push) {
        WGPUBindGroupEntry w = WGPU_BIND_GROUP_ENTRY_INIT;
        w.binding = kPushBinding;
        w.buffer = device_.push_ring();
        w.size = rhi::kMaxPushConstantBytes;
        entries.push_back(w);
    }
    WGPUBindGroupDescriptor gd = WGPU_BIND_GROUP_DESCRIPTOR_INIT;
    gd.label = view(name());
    gd.layout = layout;
    gd.entryCount = entries.size();
    gd.entries = entries.data();
    g = GroupH(device_.checked("bind group '" + name() + "'", [&] { return api().DeviceCreateBindGroup(device_.device(), &gd); }));
    return g.get();
}

std::string WebGpuDevice::layout_key(const rhi::BindGroupLayoutDesc& desc, const std::string& kinds, const std::string& access, char push) {
    std::string key;
    for (size_t i = 0; i < desc.entries.size(); ++i) {
        const auto& e = desc.entries[i];
        key += std::to_string(e.binding) + ":" + std::to_string(int(e.type)) + ":" + std::to_string(e.stages) + ":" +
               std::to_string(int(e.texture_type)) + ":" + std::to_string(int(e.storage_format)) + ":" + kinds[i] + access[i] + ";";
    }
    if (push) key += push;
    return key;
}

WGPUBindGroupLayout WebGpuDevice::bind_group_layout(const rhi::BindGroupLayoutDesc* desc, const std::string& key) {
    auto& l = layouts_[key];
    if (l) return l.get();
    std::vector<WGPUBindGroupLayoutEntry> entries;
    // Parse the kinds and access back from the key's entries (one ';' each).
    size_t pos = 0;
    if (desc) {
        for (const rhi::BindingLayoutEntry& e : desc->entries) {
            size_t end = key.find(';', pos);
            char kind = key[end - 2], acc = key[end - 1];
            pos = end + 1;
            if (acc == kUnusedEntry) continue;
            WGPUBindGroupLayoutEntry w = WGPU_BIND_GROUP_LAYOUT_ENTRY_INIT;
            w.binding = texture_binding(e.binding);
            w.visibility = stages(e.stages);
            switch (e.type) {
                case rhi::BindingType::UniformBuffer: w.buffer.type = WGPUBufferBindingType_Uniform; break;
                case rhi::BindingType::StorageBuffer:
                    w.buffer.type = acc == 'r' ? WGPUBufferBindingType_ReadOnlyStorage : WGPUBufferBindingType_Storage;
                    // WebGPU forbids writable storage in vertex shaders: a read-only view there.
                    if (acc != 'r') w.visibility &= ~WGPUShaderStage_Vertex;
                    break;
                case rhi::BindingType::SampledTexture: {
                    w.texture.viewDimension = view_dimension(e.texture_type);
                    SampleKind k = SampleKind(kind == '-' ? 'f' : kind);
                    w.texture.sampleType = k == SampleKind::Float          ? WGPUTextureSampleType_Float
                                           : k == SampleKind::Unfilterable ? WGPUTextureSampleType_UnfilterableFloat
                                           : k == SampleKind::Depth        ? WGPUTextureSampleType_Depth
                                                                           : WGPUTextureSampleType_Uint;
                    entries.push_back(w);
                    WGPUBindGroupLayoutEntry s = WGPU_BIND_GROUP_LAYOUT_ENTRY_INIT;
                    s.binding = sampler_binding(e.binding);
                    s.visibility = w.visibility;
                    s.sampler.type = k == SampleKind::Float   ? WGPUSamplerBindingType_Filtering
                                     : k == SampleKind::Depth ? WGPUSamplerBindingType_Comparison
                                                              : WGPUSamplerBindingType_NonFiltering;
                    w = s;
                    break;
                }
                case rhi::BindingType::StorageTexture:
                    w.storageTexture.format = to_wgpu(storage_format(e.storage_format));
                    w.storageTexture.viewDimension =
                        e.texture_type == rhi::TextureType::Tex2D ? WGPUTextureViewDimension_2D : WGPUTextureViewDimension_2DArray;
                    w.storageTexture.access = acc == 'w'   ? WGPUStorageTextureAccess_WriteOnly
                                              : acc == 'r' ? WGPUStorageTextureAccess_ReadOnly
                                                           : WGPUStorageTextureAccess_ReadWrite;
                    break;
            }
            entries.push_back(w);
        }
    }
    if (!key.empty() && (key.back() == kPushUniform || key.back() == kPushStorage)) {
        WGPUBindGroupLayoutEntry w = WGPU_BIND_GROUP_LAYOUT_ENTRY_INIT;
        w.binding = kPushBinding;
        w.visibility = WGPUShaderStage_Vertex | WGPUShaderStage_Fragment | WGPUShaderStage_Compute;
        w.buffer.type = key.back() == kPushStorage ? WGPUBufferBindingType_ReadOnlyStorage : WGPUBufferBindingType_Uniform;
        w.buffer.hasDynamicOffset = true;
        entries.push_back(w);
    }
    WGPUBindGroupLayoutDescriptor ld = WGPU_BIND_GROUP_LAYOUT_DESCRIPTOR_INIT;
    ld.entryCount = entries.size();
    ld.entries = entries.data();
    l = LayoutH(checked("bind group layout " + (desc ? "'" + desc->name + "'" : std::string("(push constants)")),
                        [&] { return api().DeviceCreateBindGroupLayout(device_, &ld); }));
    return l.get();
}

// ---- Pipelines --------------------------------------------------------------------------------
WgPipeline::WgPipeline(WebGpuDevice& d, const rhi::GraphicsPipelineDesc& desc)
    : rhi::Pipeline(desc), device_(d), live_(d.live()), gdesc_(desc) {
    for (const rhi::Shader* s : {desc.vertex, desc.fragment})
        if (s)
            for (const auto& [k, a] : static_cast<const WgShader&>(*s).access()) {
                auto& acc = access_[k];
                acc.non_readable |= a.non_readable;
                acc.non_writable |= a.non_writable;
                acc.integer |= a.integer;
                acc.used |= a.used;
            }
    for (const rhi::Shader* s : {desc.vertex, desc.fragment})
        if (s) push_storage_ |= static_cast<const WgShader&>(*s).push_needs_storage();
    init_layout();
    std::array<std::string, rhi::kMaxBindGroups> keys;
    for (uint32_t s = 0; s < set_count_; ++s) keys[s] = set_key(s, nullptr);
    render(keys);  // the default variant: shader and state errors surface at creation
}

WgPipeline::WgPipeline(WebGpuDevice& d, const rhi::ComputePipelineDesc& desc)
    : rhi::Pipeline(desc), device_(d), live_(d.live()), cdesc_(desc) {
    access_ = static_cast<const WgShader&>(*desc.compute).access();
    push_storage_ = static_cast<const WgShader&>(*desc.compute).push_needs_storage();
    init_layout();
    std::array<std::string, rhi::kMaxBindGroups> keys;
    for (uint32_t s = 0; s < set_count_; ++s) keys[s] = set_key(s, nullptr);
    compute(keys);
}

void WgPipeline::init_layout() {
    const rhi::PipelineLayoutDesc& l = layout();
    check_webgpu_limits();
    set_count_ = uint32_t(l.groups.size());
    if (l.push_constant_size) {
        // A group of its own after the RHI's sets, or, with all four in use, the last one.
        if (set_count_ < rhi::kMaxBindGroups) {
            push_set_ = int(set_count_);
            push_dedicated_ = true;
            set_count_ += 1;
        } else {
            push_set_ = int(rhi::kMaxBindGroups - 1);
            push_dedicated_ = l.groups[size_t(push_set_)] == nullptr;
        }
    }
}

// What WebGPU core cannot bind, refused as Unsupported (a named skip for a test, a clear error
// for a program) before Dawn's validation would fail the pipeline with its own words.
void WgPipeline::check_webgpu_limits() const {
    const std::string call = std::string(is_compute() ? "create_compute_pipeline" : "create_graphics_pipeline") + " '" + name() + "'";
    const rhi::PipelineLayoutDesc& l = layout();
    std::map<uint32_t, uint32_t> sampled_per_stage, buffers_per_stage;
    for (uint32_t s = 0; s < l.groups.size(); ++s) {
        if (!l.groups[s]) continue;
        for (const rhi::BindingLayoutEntry& e : l.groups[s]->desc().entries) {
            if (e.type == rhi::BindingType::SampledTexture)
                for (uint32_t bit : {rhi::kStageVertex, rhi::kStageFragment, rhi::kStageCompute})
                    if (e.stages & bit) ++sampled_per_stage[bit];
            // Storage buffers no stage uses are left out of the WebGPU layout (set_key).
            if (auto it = access_.find({s, e.binding}); e.type == rhi::BindingType::StorageBuffer && it != access_.end() && it->second.used)
                for (uint32_t bit : {rhi::kStageVertex, rhi::kStageFragment, rhi::kStageCompute})
                    if (e.stages & bit) ++buffers_per_stage[bit];
            if (e.type != rhi::BindingType::StorageTexture) continue;
            auto it = access_.find({s, e.binding});
            const bool read_write = it != access_.end() && !it->second.non_readable && !it->second.non_writable;
            const bool r32 = e.storage_format == rhi::Format::R32F || e.storage_format == rhi::Format::R32UI;
            if (read_write && !r32)
                throw rhi::Error::unsupported(std::string("read-write storage texture ") + rhi::to_string(e.storage_format),
                                              "WebGPU: " + call + ": set " + std::to_string(s) + " binding " + std::to_string(e.binding) +
                                                  " is a read-write storage image of " + rhi::to_string(e.storage_format) +
                                                  "; WebGPU core reads and writes one storage image only in r32float, r32uint "
                                                  "or r32sint");
        }
    }
    const auto stage_name = [](uint32_t stage) {
        return stage == rhi::kStageVertex ? "vertex" : stage == rhi::kStageFragment ? "fragment" : "compute";
    };
    const uint32_t buffer_limit = device_.max_storage_buffers_per_stage();
    for (const auto& [stage, count] : buffers_per_stage)
        if (count > buffer_limit)
            throw rhi::Error::unsupported("more than " + std::to_string(buffer_limit) + " storage buffers per shader stage",
                                          "WebGPU: " + call + ": the shaders use " + std::to_string(count) + " storage buffers in the " +
                                              stage_name(stage) + " stage; this device allows " + std::to_string(buffer_limit) +
                                              " (maxStorageBuffersPerShaderStage)");
    const uint32_t limit = device_.info().max_texture_units;
    for (const auto& [stage, count] : sampled_per_stage)
        if (count > limit)
            throw rhi::Error::unsupported("more than " + std::to_string(limit) + " sampled textures per shader stage",
                                          "WebGPU: " + call + ": the layout binds " + std::to_string(count) + " sampled textures to the " +
                                              (stage == rhi::kStageVertex     ? "vertex"
                                               : stage == rhi::kStageFragment ? "fragment"
                                                                              : "compute") +
                                              " stage; this device allows " + std::to_string(limit) +
                                              " (maxSampledTexturesPerShaderStage)");
}

std::string WgPipeline::set_key(uint32_t s, const WgBindGroup* group) const {
    bool push = int(s) == push_set_;
    const char push_kind = push_storage_ ? kPushStorage : kPushUniform;
    if (push && push_dedicated_) return std::string(1, push_kind);
    const rhi::BindGroupLayout* bgl = s < layout().groups.size() ? layout().groups[s] : nullptr;
    if (!bgl) return push ? std::string(1, push_kind) : "";
    std::string kinds, access;
    const auto& entries = bgl->desc().entries;
    for (size_t i = 0; i < entries.size(); ++i) {
        const auto& e = entries[i];
        char k = '-';
        if (e.type == rhi::BindingType::SampledTexture) {
            if (group) {
                k = group->kinds()[i];
            } else {
                // Before any group is known: the shader's shadow samplers are depth, integer
                // samplers uint, the rest float.
                k = 'f';
                if (auto it = access_.find({s, e.binding}); it != access_.end() && it->second.integer) k = 'i';
                for (const rhi::Shader* sh : {gdesc_.vertex, gdesc_.fragment, cdesc_.compute})
                    if (sh)
                        for (const auto& b : rhi::reflect(sh->spirv()).bindings)
                            if (b.set == s && b.binding == e.binding && b.shadow) k = 'd';
            }
        }
        char a = '-';
        if (e.type == rhi::BindingType::StorageBuffer || e.type == rhi::BindingType::StorageTexture) {
            auto it = access_.find({s, e.binding});
            a = it == access_.end() ? 'n' : it->second.non_writable ? 'r' : it->second.non_readable ? 'w' : 'b';
            // A storage buffer no stage uses is left out ('x'): WebGPU counts layout entries,
            // not uses, against maxStorageBuffersPerShaderStage (spirv_bridge.h, `used`).
            if (e.type == rhi::BindingType::StorageBuffer && (it == access_.end() || !it->second.used)) a = kUnusedEntry;
        }
        kinds += k;
        access += a;
    }
    return WebGpuDevice::layout_key(bgl->desc(), kinds, access, push ? push_kind : '\0');
}

WGPUPipelineLayout WgPipeline::pipeline_layout(const std::array<std::string, rhi::kMaxBindGroups>& keys) const {
    std::string all;
    for (uint32_t s = 0; s < set_count_; ++s) all += keys[s] + "|";
    auto& pl = layouts_[all];
    if (pl) return pl.get();
    std::vector<WGPUBindGroupLayout> bgls;
    for (uint32_t s = 0; s < set_count_; ++s) {
        const rhi::BindGroupLayout* bgl = s < layout().groups.size() ? layout().groups[s] : nullptr;
        bool dedicated_push = int(s) == push_set_ && push_dedicated_;
        bgls.push_back(device_.bind_group_layout(bgl && !dedicated_push ? &bgl->desc() : nullptr, keys[s]));
    }
    WGPUPipelineLayoutDescriptor pd = WGPU_PIPELINE_LAYOUT_DESCRIPTOR_INIT;
    pd.bindGroupLayoutCount = bgls.size();
    pd.bindGroupLayouts = bgls.data();
    pl = PipelineLayoutH(
        device_.checked("pipeline layout of '" + name() + "'", [&] { return api().DeviceCreatePipelineLayout(device_.device(), &pd); }));
    return pl.get();
}

WGPURenderPipeline WgPipeline::render(const std::array<std::string, rhi::kMaxBindGroups>& keys) const {
    std::string all;
    for (uint32_t s = 0; s < set_count_; ++s) all += keys[s] + "|";
    auto& p = render_[all];
    if (p) return p.get();
    const rhi::GraphicsPipelineDesc& d = gdesc_;
    std::vector<WGPUVertexBufferLayout> buffers(d.vertex_buffers.size(), WGPU_VERTEX_BUFFER_LAYOUT_INIT);
    std::vector<std::vector<WGPUVertexAttribute>> attrs(d.vertex_buffers.size());
    for (const rhi::VertexAttribute& a : d.attributes) {
        WGPUVertexAttribute w = WGPU_VERTEX_ATTRIBUTE_INIT;
        w.format = vertex_format(a.format);
        w.offset = a.offset;
        w.shaderLocation = a.location;
        attrs[a.buffer].push_back(w);
    }
    for (size_t i = 0; i < buffers.size(); ++i) {
        buffers[i].arrayStride = d.vertex_buffers[i].stride;
        buffers[i].stepMode = d.vertex_buffers[i].per_instance ? WGPUVertexStepMode_Instance : WGPUVertexStepMode_Vertex;
        buffers[i].attributeCount = attrs[i].size();
        buffers[i].attributes = attrs[i].data();
        // A buffer the shader does not read still needs a layout entry in WebGPU (slots are dense).
        if (attrs[i].empty() && buffers[i].arrayStride == 0) buffers[i].stepMode = WGPUVertexStepMode_Vertex;
    }
    WGPURenderPipelineDescriptor rd = WGPU_RENDER_PIPELINE_DESCRIPTOR_INIT;
    rd.label = view(name());
    rd.layout = pipeline_layout(keys);
    rd.vertex.module = static_cast<const WgShader&>(*d.vertex).module(push_set_, push_storage_);
    rd.vertex.entryPoint = {"main", 4};
    rd.vertex.bufferCount = buffers.size();
    rd.vertex.buffers = buffers.data();
    switch (d.topology) {
        case rhi::Topology::TriangleList: rd.primitive.topology = WGPUPrimitiveTopology_TriangleList; break;
        case rhi::Topology::TriangleStrip: rd.primitive.topology = WGPUPrimitiveTopology_TriangleStrip; break;
        case rhi::Topology::LineList: rd.primitive.topology = WGPUPrimitiveTopology_LineList; break;
        case rhi::Topology::PointList: rd.primitive.topology = WGPUPrimitiveTopology_PointList; break;
        case rhi::Topology::LineStrip: rd.primitive.topology = WGPUPrimitiveTopology_LineStrip; break;
    }
    rd.primitive.frontFace = d.front_face == rhi::FrontFace::CounterClockwise ? WGPUFrontFace_CCW : WGPUFrontFace_CW;
    rd.primitive.cullMode = d.cull == rhi::CullMode::None    ? WGPUCullMode_None
                            : d.cull == rhi::CullMode::Front ? WGPUCullMode_Front
                                                             : WGPUCullMode_Back;
    rd.primitive.unclippedDepth = d.depth.clamp;
    WGPUDepthStencilState ds = WGPU_DEPTH_STENCIL_STATE_INIT;
    if (d.depth_format != rhi::Format::Undefined) {
        ds.format = to_wgpu(d.depth_format);
        ds.depthWriteEnabled = d.depth.write ? WGPUOptionalBool_True : WGPUOptionalBool_False;
        ds.depthCompare = d.depth.test ? compare(d.depth.compare) : WGPUCompareFunction_Always;
        if (!d.depth.test) ds.depthWriteEnabled = d.depth.write ? WGPUOptionalBool_True : WGPUOptionalBool_False;
        ds.depthBias = int32_t(d.depth.bias_constant);
        ds.depthBiasSlopeScale = d.depth.bias_slope;
        rd.depthStencil = &ds;
    }
    rd.multisample.count = d.samples;
    std::vector<WGPUColorTargetState> targets;
    std::vector<WGPUBlendState> blends(d.color_formats.size());
    for (size_t i = 0; i < d.color_formats.size(); ++i) {
        WGPUColorTargetState t = WGPU_COLOR_TARGET_STATE_INIT;
        t.format = to_wgpu(d.color_formats[i]);
        rhi::BlendState b = i < d.blend.size() ? d.blend[i] : rhi::BlendState{};
        t.writeMask = WGPUColorWriteMask(b.write_mask & 0xF);
        if (b.enable) {
            blends[i].color = {blend_op(b.color_op), blend_factor(b.src_color), blend_factor(b.dst_color)};
            blends[i].alpha = {blend_op(b.alpha_op), blend_factor(b.src_alpha), blend_factor(b.dst_alpha)};
            // WebGPU requires factors One for Min and Max.
            for (WGPUBlendComponent* c : {&blends[i].color, &blends[i].alpha})
                if (c->operation == WGPUBlendOperation_Min || c->operation == WGPUBlendOperation_Max)
                    c->srcFactor = c->dstFactor = WGPUBlendFactor_One;
            t.blend = &blends[i];
        }
        targets.push_back(t);
    }
    WGPUFragmentState fs = WGPU_FRAGMENT_STATE_INIT;
    if (d.fragment) {
        fs.module = static_cast<const WgShader&>(*d.fragment).module(push_set_, push_storage_);
        fs.entryPoint = {"main", 4};
        fs.targetCount = targets.size();
        fs.targets = targets.data();
        rd.fragment = &fs;
    }
    p = RenderPipelineH(device_.checked("create_graphics_pipeline '" + name() + "'",
                                        [&] { return api().DeviceCreateRenderPipeline(device_.device(), &rd); }));
    return p.get();
}

WGPUComputePipeline WgPipeline::compute(const std::array<std::string, rhi::kMaxBindGroups>& keys) const {
    std::string all;
    for (uint32_t s = 0; s < set_count_; ++s) all += keys[s] + "|";
    auto& p = compute_[all];
    if (p) return p.get();
    WGPUComputePipelineDescriptor cd = WGPU_COMPUTE_PIPELINE_DESCRIPTOR_INIT;
    cd.label = view(name());
    cd.layout = pipeline_layout(keys);
    cd.compute.module = static_cast<const WgShader&>(*cdesc_.compute).module(push_set_, push_storage_);
    cd.compute.entryPoint = {"main", 4};
    p = ComputePipelineH(device_.checked("create_compute_pipeline '" + name() + "'",
                                         [&] { return api().DeviceCreateComputePipeline(device_.device(), &cd); }));
    return p.get();
}

// ---- The device ---------------------------------------------------------------------------------
namespace {

struct AdapterChoice {
    WGPUAdapter adapter = nullptr;
    std::string name, description;
    WGPUBackendType backend = WGPUBackendType_Undefined;
};

const char* backend_name(WGPUBackendType b) {
    switch (b) {
        case WGPUBackendType_Vulkan: return "Vulkan";
        case WGPUBackendType_Null: return "Null";
        case WGPUBackendType_OpenGL: return "OpenGL";
        case WGPUBackendType_OpenGLES: return "OpenGLES";
        default: return "other";
    }
}

void uncaptured(WGPUDevice const*, WGPUErrorType type, WGPUStringView message, void* self, void*) {
    static_cast<WebGpuDevice*>(self)->error("Dawn: " + str(message));
}

}  // namespace

WebGpuDevice::WebGpuDevice(const rhi::DeviceDesc& desc) : ring_cpu_(size_t(kRingSlots) * kRingSlot) {
    const Api& a = api();
    WGPUInstanceDescriptor id = WGPU_INSTANCE_DESCRIPTOR_INIT;
    instance_ = a.CreateInstance(&id);
    if (!instance_) throw rhi::Error("WebGPU backend unavailable: wgpuCreateInstance failed (" + a.path + ")");

    if (desc.window && desc.window->native) {
        const rhi::NativeWindow& w = *desc.window->native;
        if (!w.x11_display || !w.x11_window)
            throw rhi::Error("WebGPU: the window system gave no X11 display and window to make a surface from (only X11 is wired)");
        WGPUSurfaceSourceXlibWindow x = WGPU_SURFACE_SOURCE_XLIB_WINDOW_INIT;
        x.display = w.x11_display;
        x.window = w.x11_window;
        WGPUSurfaceDescriptor sd = WGPU_SURFACE_DESCRIPTOR_INIT;
        sd.nextInChain = &x.chain;
        surface_ = a.InstanceCreateSurface(instance_, &sd);
        if (!surface_) throw rhi::Error("WebGPU: wgpuInstanceCreateSurface refused the X11 window (" + a.path + ")");
    } else if (desc.window) {
        throw rhi::Error("WebGPU: DeviceDesc::window has no NativeWindow (x11_display, x11_window) to make a surface from");
    }

    // Dawn has no adapter list in its C API: ask per backend, Vulkan first, then the Null backend.
    std::vector<AdapterChoice> found;
    std::string refusals;
    for (WGPUBackendType bt : {WGPUBackendType_Vulkan, WGPUBackendType_Null}) {
        WGPURequestAdapterOptions o = WGPU_REQUEST_ADAPTER_OPTIONS_INIT;
        o.backendType = bt;
        if (bt != WGPUBackendType_Null) o.compatibleSurface = surface_;  // an adapter that can present to it
        struct Result {
            WGPUAdapter adapter = nullptr;
            std::string message;
            bool done = false;
        } r;
        WGPURequestAdapterCallbackInfo cb = WGPU_REQUEST_ADAPTER_CALLBACK_INFO_INIT;
        cb.mode = WGPUCallbackMode_AllowProcessEvents;
        cb.callback = [](WGPURequestAdapterStatus status, WGPUAdapter adapter, WGPUStringView message, void* u, void*) {
            auto* res = static_cast<Result*>(u);
            res->adapter = status == WGPURequestAdapterStatus_Success ? adapter : nullptr;
            res->message = str(message);
            res->done = true;
        };
        cb.userdata1 = &r;
        a.InstanceRequestAdapter(instance_, &o, cb);
        wait_for(r.done, "wgpuInstanceRequestAdapter");
        if (!r.adapter) {
            refusals += std::string(" ") + backend_name(bt) + ": " + (r.message.empty() ? "none" : r.message) + ";";
            continue;
        }
        WGPUAdapterInfo info = WGPU_ADAPTER_INFO_INIT;
        a.AdapterGetInfo(r.adapter, &info);
        AdapterChoice c{r.adapter, str(info.device), str(info.description), info.backendType};
        a.AdapterInfoFreeMembers(info);
        // Dawn falls back to its Null backend for a Vulkan request it cannot serve: keep one copy.
        bool duplicate = false;
        for (const auto& f : found) duplicate |= f.name == c.name;
        if (duplicate) {
            a.AdapterRelease(c.adapter);
            continue;
        }
        found.push_back(c);
    }
    // Empty DeviceDesc::adapter: the first real adapter (never the Null backend, which draws nothing).
    const AdapterChoice* pick = nullptr;
    for (const auto& f : found)
        if (desc.adapter.empty() ? f.backend != WGPUBackendType_Null : f.name.find(desc.adapter) != std::string::npos) {
            pick = &f;
            break;
        }
    if (!pick) {
        std::string names;
        for (const auto& f : found) names += (names.empty() ? "" : ", ") + ("'" + f.name + "' (" + backend_name(f.backend) + ")");
        for (const auto& f : found) a.AdapterRelease(f.adapter);
        throw rhi::Error("WebGPU backend unavailable: no Dawn adapter " +
                         (desc.adapter.empty() ? std::string("other than the Null backend") : "matches '" + desc.adapter + "'") +
                         "; Dawn offers " + (names.empty() ? "none" : names) + "." + refusals +
                         " (Dawn needs shaderUniform*ArrayDynamicIndexing, which lavapipe lacks: use SwiftShader's ICD "
                         "VK_ICD_FILENAMES=/usr/lib/chromium/vk_swiftshader_icd.json, or --adapter Null)");
    }
    adapter_ = pick->adapter;
    for (const auto& f : found)
        if (f.adapter != adapter_) a.AdapterRelease(f.adapter);

    std::vector<WGPUFeatureName> features;
    auto want = [&](WGPUFeatureName f) {
        bool has = a.AdapterHasFeature(adapter_, f);
        if (has) features.push_back(f);
        return has;
    };
    bool bc = want(lib::TextureCompressionBC);
    float32_filterable_ = want(lib::Float32Filterable);
    want(lib::Float32Blendable);
    want(lib::RG11B10UfloatRenderable);
    bool clamp = want(lib::DepthClipControl);
    timestamps_ = want(lib::TimestampQuery);
    WGPULimits limits = WGPU_LIMITS_INIT;
    a.AdapterGetLimits(adapter_, &limits);
    max_storage_buffers_ = limits.maxStorageBuffersPerShaderStage;

    WGPUDeviceDescriptor dd = WGPU_DEVICE_DESCRIPTOR_INIT;
    // Dawn rounds timestamps to 100 us for the web's privacy rules unless told otherwise: a
    // profiler wants them exact (the GPU passes here are often shorter than that).
    const char* disabled[] = {"timestamp_quantization"};
    WGPUDawnTogglesDescriptor toggles = WGPU_DAWN_TOGGLES_DESCRIPTOR_INIT;
    toggles.disabledToggleCount = 1;
    toggles.disabledToggles = disabled;
    dd.nextInChain = &toggles.chain;
    // The pipeline cache: Dawn's blob cache (webgpu_pipeline_cache.h), named for this adapter and library.
    std::string cache_warning;
    blob_cache_.open(
        desc.pipeline_cache_dir,
        std::string("WebGPU | ") + pick->name + " | " + pick->description + " | " + backend_name(pick->backend) + " | " + a.path,
        info_.pipeline_cache, cache_warning);
    if (!cache_warning.empty()) messages_.push_back({rhi::MessageSeverity::Warning, cache_warning, rhi::MessageType::Other});
    if (blob_cache_.enabled()) toggles.chain.next = blob_cache_.chain(nullptr);
    dd.requiredFeatureCount = features.size();
    dd.requiredFeatures = features.data();
    dd.requiredLimits = &limits;  // everything the adapter has (WebGPU's defaults are lower)
    dd.uncapturedErrorCallbackInfo.callback = uncaptured;
    dd.uncapturedErrorCallbackInfo.userdata1 = this;
    dd.deviceLostCallbackInfo.mode = WGPUCallbackMode_AllowProcessEvents;
    dd.deviceLostCallbackInfo.callback = [](WGPUDevice const*, WGPUDeviceLostReason reason, WGPUStringView message, void* self, void*) {
        if (reason == WGPUDeviceLostReason_Destroyed || reason == WGPUDeviceLostReason_CallbackCancelled) return;
        auto* d = static_cast<WebGpuDevice*>(self);
        d->lost_ = true;
        d->lost_message_ = str(message);
        d->error("Dawn: device lost: " + d->lost_message_);
    };
    dd.deviceLostCallbackInfo.userdata1 = this;
    struct Result {
        WGPUDevice device = nullptr;
        std::string message;
        bool done = false;
    } r;
    WGPURequestDeviceCallbackInfo cb = WGPU_REQUEST_DEVICE_CALLBACK_INFO_INIT;
    cb.mode = WGPUCallbackMode_AllowProcessEvents;
    cb.callback = [](WGPURequestDeviceStatus status, WGPUDevice device, WGPUStringView message, void* u, void*) {
        auto* res = static_cast<Result*>(u);
        res->device = status == WGPURequestDeviceStatus_Success ? device : nullptr;
        res->message = str(message);
        res->done = true;
    };
    cb.userdata1 = &r;
    a.AdapterRequestDevice(adapter_, &dd, cb);
    wait_for(r.done, "wgpuAdapterRequestDevice");
    if (!r.device) throw rhi::Error("WebGPU backend unavailable: Dawn refused a device on '" + pick->name + "': " + r.message);
    device_ = r.device;
    queue_ = a.DeviceGetQueue(device_);

    info_.backend = rhi::Backend::WebGPU;
    info_.api_version = std::string("WebGPU (Dawn, ") + backend_name(pick->backend) + " backend)";
    info_.device_name = pick->name;
    info_.driver = (pick->description.empty() ? std::string("Dawn") : pick->description) + " via " + a.path;
    info_.context = desc.window ? "window" : "headless";
    info_.software = pick->name.find("SwiftShader") != std::string::npos || pick->backend == WGPUBackendType_Null;
    info_.presentable = surface_ != nullptr;
    info_.depth_clamp = clamp;
    info_.bc_compression = bc;
    info_.max_texture_units = limits.maxSampledTexturesPerShaderStage;
    info_.max_texture_size = limits.maxTextureDimension2D;
    info_.max_anisotropy = 16.0f;
    // WebGPU guarantees 1 and 4 samples for render targets; nothing else.
    info_.color_sample_counts = 1 | 4;
    info_.depth_sample_counts = 1 | 4;
    info_.depth_resolve = false;  // WebGPU resolves colour only
    // No count form in WebGPU; "indirect-first-instance" is not requested (its value in the
    // library's enum is unverified), so indirect records keep first_instance 0 here.
    info_.draw_indirect_count = false;
    info_.indirect_first_instance = false;
    rhi::apply_known_driver_defects(info_, desc);
    cube_border_refresh_ = pick->backend == WGPUBackendType_Vulkan && pick->name.find("SwiftShader") != std::string::npos;
    if (cube_border_refresh_)
        info_.driver_notes.push_back(
            "SwiftShader prepares cube-map face borders only for draws and blits, not compute: each uploaded cube level gets "
            "a 1x1 draw that samples it (rhi_webgpu do_write_texture)");

    WGPUBufferDescriptor rb = WGPU_BUFFER_DESCRIPTOR_INIT;
    rb.label = view(std::string("push-constant ring"));
    rb.size = uint64_t(kRingSlots) * kRingSlot;
    rb.usage = WGPUBufferUsage_Uniform | WGPUBufferUsage_Storage | WGPUBufferUsage_CopyDst;
    ring_ = BufferH(a.DeviceCreateBuffer(device_, &rb));
}

WebGpuDevice::~WebGpuDevice() {
    try {
        if (device_) wait_all();
    } catch (...) {}
    cube_refresh_ = CubeRefresh{};
    layouts_.clear();
    for (GroupH& g : push_groups_) g.reset();
    empty_group_.reset();
    ring_.reset();
    pending_.clear();
    const Api& a = api();
    if (queue_) a.QueueRelease(queue_);
    if (surface_) a.SurfaceRelease(surface_);
    if (device_) a.DeviceRelease(device_);
    if (adapter_) a.AdapterRelease(adapter_);
    if (instance_) {
        a.InstanceProcessEvents(instance_);
        a.InstanceRelease(instance_);
    }
    blob_cache_.save();
}

void WebGpuDevice::process_events() { api().InstanceProcessEvents(instance_); }

void WebGpuDevice::wait_for(const bool& done, const char* what) {
    auto start = std::chrono::steady_clock::now();
    while (!done) {
        process_events();
        if (done) break;
        if (std::chrono::steady_clock::now() - start > rhi::kDefaultWaitTimeout)
            throw rhi::Error(std::string("WebGPU: ") + what + " did not complete within " +
                             std::to_string(rhi::kDefaultWaitTimeout.count()) + " ms");
        std::this_thread::yield();
    }
}

void WebGpuDevice::push_scope() { api().DevicePushErrorScope(device_, WGPUErrorFilter_Validation); }

void WebGpuDevice::pop_scope(const std::string& what) {
    struct Result {
        std::string message;
        bool error = false, done = false;
    } r;
    WGPUPopErrorScopeCallbackInfo cb = WGPU_POP_ERROR_SCOPE_CALLBACK_INFO_INIT;
    cb.mode = WGPUCallbackMode_AllowProcessEvents;
    cb.callback = [](WGPUPopErrorScopeStatus, WGPUErrorType type, WGPUStringView message, void* u, void*) {
        auto* res = static_cast<Result*>(u);
        res->error = type != WGPUErrorType_NoError;
        res->message = str(message);
        res->done = true;
    };
    cb.userdata1 = &r;
    api().DevicePopErrorScope(device_, cb);
    wait_for(r.done, "wgpuDevicePopErrorScope");
    if (r.error) throw rhi::Error("WebGPU: " + what + ": " + r.message);
}

void WebGpuDevice::throw_if_lost(const std::string& call) const {
    if (lost_) throw rhi::Error("WebGPU: " + call + ": the device was lost (" + lost_message_ + ")");
}

WGPUBindGroup WebGpuDevice::push_group(bool storage) {
    GroupH& group = push_groups_[storage ? 1 : 0];
    if (!group) {
        WGPUBindGroupEntry e = WGPU_BIND_GROUP_ENTRY_INIT;
        e.binding = kPushBinding;
        e.buffer = ring_.get();
        e.size = rhi::kMaxPushConstantBytes;
        WGPUBindGroupDescriptor gd = WGPU_BIND_GROUP_DESCRIPTOR_INIT;
        gd.layout = bind_group_layout(nullptr, std::string(1, storage ? kPushStorage : kPushUniform));
        gd.entryCount = 1;
        gd.entries = &e;
        group = GroupH(api().DeviceCreateBindGroup(device_, &gd));
    }
    return group.get();
}

WGPUBindGroup WebGpuDevice::empty_group() {
    if (!empty_group_) {
        WGPUBindGroupDescriptor gd = WGPU_BIND_GROUP_DESCRIPTOR_INIT;
        gd.layout = bind_group_layout(nullptr, "");
        empty_group_ = GroupH(api().DeviceCreateBindGroup(device_, &gd));
    }
    return empty_group_.get();
}

uint32_t WebGpuDevice::push_slot() {
    if (ring_head_ == kRingSlots) {
        // Wrapping: every slot behind was used by submissions made so far; wait for them.
        flush_ring();
        wait_all();
        ring_head_ = 0;
    }
    return ring_head_++ * kRingSlot;
}

std::byte* WebGpuDevice::ring_bytes(uint32_t offset) {
    dirty_lo_ = std::min(dirty_lo_, offset);
    dirty_hi_ = std::max(dirty_hi_, offset + rhi::kMaxPushConstantBytes);
    return ring_cpu_.data() + offset;
}

void WebGpuDevice::flush_ring() {
    if (dirty_lo_ >= dirty_hi_) return;
    api().QueueWriteBuffer(queue_, ring_.get(), dirty_lo_, ring_cpu_.data() + dirty_lo_, dirty_hi_ - dirty_lo_);
    dirty_lo_ = UINT32_MAX;
    dirty_hi_ = 0;
}

std::unique_ptr<rhi::Buffer> WebGpuDevice::do_create_buffer(const rhi::BufferDesc& d) { return std::make_unique<WgBuffer>(*this, d); }
std::unique_ptr<rhi::Texture> WebGpuDevice::do_create_texture(const rhi::TextureDesc& d) { return std::make_unique<WgTexture>(*this, d); }
std::unique_ptr<rhi::Sampler> WebGpuDevice::do_create_sampler(const rhi::SamplerDesc& d) { return std::make_unique<WgSampler>(*this, d); }
std::unique_ptr<rhi::Shader> WebGpuDevice::do_create_shader(const rhi::ShaderDesc& d) { return std::make_unique<WgShader>(*this, d); }
std::unique_ptr<rhi::BindGroupLayout> WebGpuDevice::do_create_bind_group_layout(const rhi::BindGroupLayoutDesc& d) {
    return std::make_unique<WgBindGroupLayout>(*this, d);
}
std::unique_ptr<rhi::BindGroup> WebGpuDevice::do_create_bind_group(const rhi::BindGroupDesc& d) {
    return std::make_unique<WgBindGroup>(*this, d);
}
std::unique_ptr<rhi::Pipeline> WebGpuDevice::do_create_graphics_pipeline(const rhi::GraphicsPipelineDesc& d) {
    return std::make_unique<WgPipeline>(*this, d);
}
std::unique_ptr<rhi::Pipeline> WebGpuDevice::do_create_compute_pipeline(const rhi::ComputePipelineDesc& d) {
    return std::make_unique<WgPipeline>(*this, d);
}
std::unique_ptr<rhi::Swapchain> WebGpuDevice::do_create_swapchain(uint32_t w, uint32_t h, bool vsync) {
    return std::make_unique<WgSwapchain>(*this, w, h, vsync);
}

WgSwapchain::WgSwapchain(WebGpuDevice& d, uint32_t width, uint32_t height, bool vsync) : device_(d) {
    const Api& a = api();
    WGPUSurfaceCapabilities caps = WGPU_SURFACE_CAPABILITIES_INIT;
    a.SurfaceGetCapabilities(d.surface(), d.adapter(), &caps);
    // An 8-bit BGRA or RGBA surface; the frame is sRGB-encoded already, so the copy keeps its bytes.
    std::string offered;
    for (size_t i = 0; i < caps.formatCount; ++i) {
        offered += (offered.empty() ? "" : ", ") + std::to_string(uint32_t(caps.formats[i]));
        if (surface_format_ != WGPUTextureFormat_Undefined) continue;
        if (caps.formats[i] == lib::BGRA8Unorm || caps.formats[i] == lib::BGRA8UnormSrgb) {
            surface_format_ = caps.formats[i];
            format_ = rhi::Format::BGRA8_SRGB;
        } else if (caps.formats[i] == lib::RGBA8Unorm || caps.formats[i] == lib::RGBA8UnormSrgb) {
            surface_format_ = caps.formats[i];
            format_ = rhi::Format::RGBA8_SRGB;
        }
    }
    bool copy_dst = (caps.usages & WGPUTextureUsage_CopyDst) != 0;
    bool immediate = false, mailbox = false;
    for (size_t i = 0; i < caps.presentModeCount; ++i) {
        immediate |= caps.presentModes[i] == WGPUPresentMode_Immediate;
        mailbox |= caps.presentModes[i] == WGPUPresentMode_Mailbox;
    }
    if (caps.alphaModeCount) alpha_ = caps.alphaModes[0];
    a.SurfaceCapabilitiesFreeMembers(caps);
    if (surface_format_ == WGPUTextureFormat_Undefined)
        throw rhi::Error("WebGPU: create_swapchain: the surface offers no 8-bit BGRA or RGBA format (library values: " + offered + ")");
    if (!copy_dst) throw rhi::Error("WebGPU: create_swapchain: the surface's textures cannot be copied into (no CopyDst usage)");
    // Fifo is always there; without vsync the first that does not wait.
    present_mode_ = vsync       ? WGPUPresentMode_Fifo
                    : immediate ? WGPUPresentMode_Immediate
                    : mailbox   ? WGPUPresentMode_Mailbox
                                : WGPUPresentMode_Fifo;
    do_resize(width, height);
}

WgSwapchain::~WgSwapchain() {
    if (width_ && height_) api().SurfaceUnconfigure(device_.surface());
}

void WgSwapchain::do_resize(uint32_t width, uint32_t height) {
    width_ = width;
    height_ = height;
    texture_.reset();
    if (width == 0 || height == 0) {
        api().SurfaceUnconfigure(device_.surface());
        return;
    }
    WGPUSurfaceConfiguration sc = WGPU_SURFACE_CONFIGURATION_INIT;
    sc.device = device_.device();
    sc.format = surface_format_;
    sc.usage = WGPUTextureUsage_RenderAttachment | WGPUTextureUsage_CopyDst;
    sc.width = width;
    sc.height = height;
    sc.alphaMode = alpha_;
    sc.presentMode = present_mode_;
    device_.checked("Swapchain::resize (wgpuSurfaceConfigure)", [&] {
        api().SurfaceConfigure(device_.surface(), &sc);
        return 0;
    });
    texture_ = device_.create_texture({.format = format_,
                                       .width = width,
                                       .height = height,
                                       .usage = rhi::kTextureRenderTarget | rhi::kTextureSampled,
                                       .name = "swapchain image"});
}

void WgSwapchain::do_present() {
    if (!texture_) return;
    const Api& a = api();
    WGPUSurfaceTexture st = WGPU_SURFACE_TEXTURE_INIT;
    a.SurfaceGetCurrentTexture(device_.surface(), &st);
    if (!st.texture)
        throw rhi::Error("WebGPU: Swapchain::present: wgpuSurfaceGetCurrentTexture gave no texture (status " +
                         std::to_string(int(st.status)) + ")");
    TextureH surface_texture(st.texture);
    EncoderH enc(a.DeviceCreateCommandEncoder(device_.device(), nullptr));
    WGPUTexelCopyTextureInfo src = WGPU_TEXEL_COPY_TEXTURE_INFO_INIT;
    src.texture = static_cast<const WgTexture&>(*texture_).handle();
    WGPUTexelCopyTextureInfo dst = WGPU_TEXEL_COPY_TEXTURE_INFO_INIT;
    dst.texture = st.texture;
    WGPUExtent3D size{width_, height_, 1};
    a.CommandEncoderCopyTextureToTexture(enc.get(), &src, &dst, &size);
    CommandBufferH cb(a.CommandEncoderFinish(enc.get(), nullptr));
    WGPUCommandBuffer raw = cb.get();
    a.QueueSubmit(device_.queue(), 1, &raw);
    a.SurfacePresent(device_.surface());
}

void WebGpuDevice::do_write_buffer(rhi::Buffer& b, uint64_t offset, std::span<const std::byte> data) {
    auto& buf = static_cast<WgBuffer&>(b);
    // WebGPU writes whole 4-byte words: widen an unaligned range with the bytes already there.
    uint64_t lo = offset & ~uint64_t(3), hi = (offset + data.size() + 3) & ~uint64_t(3);
    if (lo == offset && hi == offset + data.size()) {
        api().QueueWriteBuffer(queue_, buf.handle(), offset, data.data(), data.size());
        return;
    }
    std::vector<std::byte> words = do_read_buffer(b, lo, std::min<uint64_t>(hi, buf.wgpu_size()) - lo);
    words.resize(hi - lo);
    std::memcpy(words.data() + (offset - lo), data.data(), data.size());
    api().QueueWriteBuffer(queue_, buf.handle(), lo, words.data(), words.size());
}

void WebGpuDevice::do_write_texture(rhi::Texture& t, uint32_t mip, uint32_t layer, std::span<const std::byte> data) {
    auto& tex = static_cast<WgTexture&>(t);
    CopyRows r = copy_rows(tex.wgpu_format(), t.width(mip), t.height(mip));
    std::vector<std::byte> wide;
    if (tex.wgpu_format() != t.desc().format) {
        // Widen each texel: the RHI's channels first, the rest zero.
        uint32_t from = rhi::texel_size(t.desc().format), to = rhi::texel_size(tex.wgpu_format());
        size_t texels = data.size() / from;
        wide.assign(texels * to, std::byte{0});
        for (size_t i = 0; i < texels; ++i) std::memcpy(wide.data() + i * to, data.data() + i * from, from);
        data = wide;
    }
    WGPUTexelCopyTextureInfo dst = WGPU_TEXEL_COPY_TEXTURE_INFO_INIT;
    dst.texture = tex.handle();
    dst.mipLevel = mip;
    dst.origin = {0, 0, layer};
    WGPUTexelCopyBufferLayout layout = WGPU_TEXEL_COPY_BUFFER_LAYOUT_INIT;
    layout.bytesPerRow = r.row_bytes;
    layout.rowsPerImage = r.rows;
    WGPUExtent3D size{t.width(mip), t.height(mip), 1};
    if (rhi::is_compressed(t.desc().format)) size = {align_up(size.width, 4), align_up(size.height, 4), 1};
    // A compressed mip smaller than a block covers the whole block in WebGPU's copy size rules,
    // which Dawn accepts only at the mip's physical size: clamp to what the level holds.
    api().QueueWriteTexture(queue_, &dst, data.data(), data.size(), &layout, &size);
    if (cube_border_refresh_ && tex.note_cube_write(mip, layer)) refresh_cube_borders(tex, mip);
}

namespace {
// The cube-border refresh's shaders: a full-target triangle whose fragments read the cube level.
constexpr const char* kCubeRefreshWgsl = R"(
@group(0) @binding(0) var cube: texture_cube<f32>;
@group(0) @binding(1) var smp: sampler;
@vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    return vec4f(f32((i << 1u) & 2u) * 2.0 - 1.0, f32(i & 2u) * 2.0 - 1.0, 0.0, 1.0);
}
@fragment fn fs() -> @location(0) vec4f {
    return textureSampleLevel(cube, smp, vec3f(1.0, 0.0, 0.0), 0.0);
}
)";
}  // namespace

void WebGpuDevice::refresh_cube_borders(const WgTexture& t, uint32_t mip) {
    const rhi::Format f = t.wgpu_format();
    // Depth and integer cubes cannot bind as float textures (and nothing here uploads them).
    if (f == rhi::Format::D32F || f == rhi::Format::R32UI) return;
    const Api& a = api();
    CubeRefresh& c = cube_refresh_;
    if (!c.pipeline) {
        WGPUShaderSourceWGSL src = WGPU_SHADER_SOURCE_WGSL_INIT;
        src.code = {kCubeRefreshWgsl, WGPU_STRLEN};
        WGPUShaderModuleDescriptor md = WGPU_SHADER_MODULE_DESCRIPTOR_INIT;
        md.nextInChain = &src.chain;
        c.module = ModuleH(checked("cube border refresh shader", [&] { return a.DeviceCreateShaderModule(device_, &md); }));
        WGPUBindGroupLayoutEntry e[2] = {WGPU_BIND_GROUP_LAYOUT_ENTRY_INIT, WGPU_BIND_GROUP_LAYOUT_ENTRY_INIT};
        e[0].binding = 0;
        e[0].visibility = WGPUShaderStage_Fragment;
        // Unfilterable float takes every float format, filterable or not (RGBA32F is not, here).
        e[0].texture.sampleType = WGPUTextureSampleType_UnfilterableFloat;
        e[0].texture.viewDimension = WGPUTextureViewDimension_Cube;
        e[1].binding = 1;
        e[1].visibility = WGPUShaderStage_Fragment;
        e[1].sampler.type = WGPUSamplerBindingType_NonFiltering;
        WGPUBindGroupLayoutDescriptor ld = WGPU_BIND_GROUP_LAYOUT_DESCRIPTOR_INIT;
        ld.entryCount = 2;
        ld.entries = e;
        c.layout = LayoutH(a.DeviceCreateBindGroupLayout(device_, &ld));
        WGPUBindGroupLayout l = c.layout.get();
        WGPUPipelineLayoutDescriptor pd = WGPU_PIPELINE_LAYOUT_DESCRIPTOR_INIT;
        pd.bindGroupLayoutCount = 1;
        pd.bindGroupLayouts = &l;
        c.pipeline_layout = PipelineLayoutH(a.DeviceCreatePipelineLayout(device_, &pd));
        WGPUColorTargetState target = WGPU_COLOR_TARGET_STATE_INIT;
        target.format = lib::RGBA8Unorm;
        WGPUFragmentState fs = WGPU_FRAGMENT_STATE_INIT;
        fs.module = c.module.get();
        fs.entryPoint = {"fs", 2};
        fs.targetCount = 1;
        fs.targets = &target;
        WGPURenderPipelineDescriptor rd = WGPU_RENDER_PIPELINE_DESCRIPTOR_INIT;
        rd.layout = c.pipeline_layout.get();
        rd.vertex.module = c.module.get();
        rd.vertex.entryPoint = {"vs", 2};
        rd.fragment = &fs;
        c.pipeline = RenderPipelineH(checked("cube border refresh pipeline", [&] { return a.DeviceCreateRenderPipeline(device_, &rd); }));
        WGPUTextureDescriptor td = WGPU_TEXTURE_DESCRIPTOR_INIT;
        td.size = {1, 1, 1};
        td.format = lib::RGBA8Unorm;
        td.usage = WGPUTextureUsage_RenderAttachment;
        c.target = TextureH(a.DeviceCreateTexture(device_, &td));
        c.target_view = ViewH(a.TextureCreateView(c.target.get(), nullptr));
        WGPUSamplerDescriptor sd = WGPU_SAMPLER_DESCRIPTOR_INIT;
        c.sampler = SamplerH(a.DeviceCreateSampler(device_, &sd));
    }
    WGPUTextureViewDescriptor vd = WGPU_TEXTURE_VIEW_DESCRIPTOR_INIT;
    vd.dimension = WGPUTextureViewDimension_Cube;
    vd.baseMipLevel = mip;
    vd.mipLevelCount = 1;
    vd.arrayLayerCount = 6;
    ViewH level(a.TextureCreateView(t.handle(), &vd));
    WGPUBindGroupEntry be[2] = {WGPU_BIND_GROUP_ENTRY_INIT, WGPU_BIND_GROUP_ENTRY_INIT};
    be[0].binding = 0;
    be[0].textureView = level.get();
    be[1].binding = 1;
    be[1].sampler = c.sampler.get();
    WGPUBindGroupDescriptor gd = WGPU_BIND_GROUP_DESCRIPTOR_INIT;
    gd.layout = c.layout.get();
    gd.entryCount = 2;
    gd.entries = be;
    GroupH group(a.DeviceCreateBindGroup(device_, &gd));
    EncoderH enc(a.DeviceCreateCommandEncoder(device_, nullptr));
    WGPURenderPassColorAttachment ca = WGPU_RENDER_PASS_COLOR_ATTACHMENT_INIT;
    ca.view = c.target_view.get();
    ca.loadOp = WGPULoadOp_Clear;
    ca.storeOp = WGPUStoreOp_Discard;
    WGPURenderPassDescriptor rp = WGPU_RENDER_PASS_DESCRIPTOR_INIT;
    rp.colorAttachmentCount = 1;
    rp.colorAttachments = &ca;
    WGPURenderPassEncoder pass = a.CommandEncoderBeginRenderPass(enc.get(), &rp);
    a.RenderPassEncoderSetPipeline(pass, c.pipeline.get());
    a.RenderPassEncoderSetBindGroup(pass, 0, group.get(), 0, nullptr);
    a.RenderPassEncoderDraw(pass, 3, 1, 0, 0);
    a.RenderPassEncoderEnd(pass);
    a.RenderPassEncoderRelease(pass);
    CommandBufferH cb(a.CommandEncoderFinish(enc.get(), nullptr));
    WGPUCommandBuffer raw = cb.get();
    // Queue order puts it after the upload and before any later submission that samples the cube.
    a.QueueSubmit(queue_, 1, &raw);
}

void WebGpuDevice::record_readback(WGPUCommandEncoder enc, const rhi::Texture& t, uint32_t mip, uint32_t layer, Readback& out) {
    const rhi::Format wf = static_cast<const WgTexture&>(t).wgpu_format();
    CopyRows r = copy_rows(wf, t.width(mip), t.height(mip));
    out.texel = rhi::texel_size(wf);
    out.rhi_texel = rhi::texel_size(t.desc().format);
    out.width = t.width(mip);
    out.height = t.height(mip);
    out.row_bytes = r.row_bytes;
    out.padded_row = r.padded;
    out.rows = r.rows;
    WGPUBufferDescriptor bd = WGPU_BUFFER_DESCRIPTOR_INIT;
    bd.size = uint64_t(r.padded) * r.rows;
    bd.usage = WGPUBufferUsage_MapRead | WGPUBufferUsage_CopyDst;
    out.buffer = BufferH(api().DeviceCreateBuffer(device_, &bd));
    WGPUTexelCopyTextureInfo src = WGPU_TEXEL_COPY_TEXTURE_INFO_INIT;
    src.texture = static_cast<const WgTexture&>(t).handle();
    src.mipLevel = mip;
    src.origin = {0, 0, layer};
    WGPUTexelCopyBufferInfo dst = WGPU_TEXEL_COPY_BUFFER_INFO_INIT;
    dst.buffer = out.buffer.get();
    dst.layout.bytesPerRow = r.padded;
    dst.layout.rowsPerImage = r.rows;
    WGPUExtent3D size{t.width(mip), t.height(mip), 1};
    api().CommandEncoderCopyTextureToBuffer(enc, &src, &dst, &size);
}

namespace {
// Maps a MapRead buffer and copies [offset, offset + size) out (waits for the map).
std::vector<std::byte> map_read(WebGpuDevice& d, WGPUBuffer buffer, uint64_t offset, uint64_t size) {
    struct Result {
        bool ok = false, done = false;
        std::string message;
    } r;
    WGPUBufferMapCallbackInfo cb = WGPU_BUFFER_MAP_CALLBACK_INFO_INIT;
    cb.mode = WGPUCallbackMode_AllowProcessEvents;
    cb.callback = [](WGPUMapAsyncStatus status, WGPUStringView message, void* u, void*) {
        auto* res = static_cast<Result*>(u);
        res->ok = status == WGPUMapAsyncStatus_Success;
        res->message = str(message);
        res->done = true;
    };
    cb.userdata1 = &r;
    api().BufferMapAsync(buffer, WGPUMapMode_Read, size_t(offset), size_t(size), cb);
    d.wait_for(r.done, "wgpuBufferMapAsync");
    if (!r.ok) throw rhi::Error("WebGPU: wgpuBufferMapAsync failed: " + r.message);
    const auto* p = static_cast<const std::byte*>(api().BufferGetConstMappedRange(buffer, size_t(offset), size_t(size)));
    std::vector<std::byte> out(p, p + size);
    api().BufferUnmap(buffer);
    return out;
}
}  // namespace

std::vector<std::byte> WebGpuDevice::finish_readback(Readback& rb) {
    std::vector<std::byte> padded = map_read(*this, rb.buffer.get(), 0, uint64_t(rb.padded_row) * rb.rows);
    std::vector<std::byte> out(size_t(rb.row_bytes) * rb.rows);
    for (uint32_t y = 0; y < rb.rows; ++y)
        std::memcpy(out.data() + size_t(y) * rb.row_bytes, padded.data() + size_t(y) * rb.padded_row, rb.row_bytes);
    rb.buffer.reset();
    if (rb.texel == rb.rhi_texel) return out;
    // A widened storage format (storage_format in spirv_bridge.h): keep each texel's first
    // rhi_texel bytes, the RHI format's channels.
    std::vector<std::byte> narrow(size_t(rb.width) * rb.rows * rb.rhi_texel);
    for (size_t i = 0; i < size_t(rb.width) * rb.rows; ++i)
        std::memcpy(narrow.data() + i * rb.rhi_texel, out.data() + i * rb.texel, rb.rhi_texel);
    return narrow;
    return out;
}

std::vector<std::byte> WebGpuDevice::read_subresource_now(const rhi::Texture& t, uint32_t mip, uint32_t layer) {
    EncoderH enc(api().DeviceCreateCommandEncoder(device_, nullptr));
    Readback rb;
    record_readback(enc.get(), t, mip, layer, rb);
    CommandBufferH cb(api().CommandEncoderFinish(enc.get(), nullptr));
    flush_ring();
    WGPUCommandBuffer b = cb.get();
    api().QueueSubmit(queue_, 1, &b);
    return finish_readback(rb);
}

std::vector<std::byte> WebGpuDevice::do_read_texture(const rhi::Texture& t, uint32_t mip, uint32_t layer) {
    throw_if_lost("read_texture");
    return read_subresource_now(t, mip, layer);
}

std::vector<std::byte> WebGpuDevice::do_read_buffer(const rhi::Buffer& b, uint64_t offset, uint64_t size) {
    throw_if_lost("read_buffer");
    const auto& buf = static_cast<const WgBuffer&>(b);
    uint64_t lo = offset & ~uint64_t(3), hi = std::min((offset + size + 3) & ~uint64_t(3), buf.wgpu_size());
    WGPUBufferDescriptor bd = WGPU_BUFFER_DESCRIPTOR_INIT;
    bd.size = hi - lo;
    bd.usage = WGPUBufferUsage_MapRead | WGPUBufferUsage_CopyDst;
    BufferH staging(api().DeviceCreateBuffer(device_, &bd));
    EncoderH enc(api().DeviceCreateCommandEncoder(device_, nullptr));
    api().CommandEncoderCopyBufferToBuffer(enc.get(), buf.handle(), lo, staging.get(), 0, hi - lo);
    CommandBufferH cb(api().CommandEncoderFinish(enc.get(), nullptr));
    flush_ring();
    WGPUCommandBuffer c = cb.get();
    api().QueueSubmit(queue_, 1, &c);
    std::vector<std::byte> words = map_read(*this, staging.get(), 0, hi - lo);
    return std::vector<std::byte>(words.begin() + ptrdiff_t(offset - lo), words.begin() + ptrdiff_t(offset - lo + size));
}

std::unique_ptr<rhi::CommandList> WebGpuDevice::do_begin_commands() { return make_command_list(*this); }

void WebGpuDevice::submit_buffer(WGPUCommandBuffer cb, rhi::SubmissionId id) {
    flush_ring();
    api().QueueSubmit(queue_, 1, &cb);
    submitted_ = id;
    WGPUQueueWorkDoneCallbackInfo done = WGPU_QUEUE_WORK_DONE_CALLBACK_INFO_INIT;
    done.mode = WGPUCallbackMode_AllowProcessEvents;
    done.callback = [](WGPUQueueWorkDoneStatus, WGPUStringView, void* self, void* sub) {
        auto* d = static_cast<WebGpuDevice*>(self);
        d->completed_ = std::max(d->completed_, rhi::SubmissionId(reinterpret_cast<uintptr_t>(sub)));
    };
    done.userdata1 = this;
    done.userdata2 = reinterpret_cast<void*>(uintptr_t(id));
    api().QueueOnSubmittedWorkDone(queue_, done);
}

bool WebGpuDevice::do_wait(rhi::SubmissionId id, std::chrono::nanoseconds timeout) {
    auto start = std::chrono::steady_clock::now();
    while (completed_ < id) {
        throw_if_lost("wait(" + std::to_string(id) + ")");
        process_events();
        if (completed_ >= id) break;
        if (std::chrono::steady_clock::now() - start > timeout) return false;
        std::this_thread::yield();
    }
    throw_if_lost("wait(" + std::to_string(id) + ")");
    return true;
}

bool WebGpuDevice::do_is_complete(rhi::SubmissionId id) {
    process_events();
    return completed_ >= id;
}

void WebGpuDevice::wait_all() {
    if (submitted_ && !do_wait(submitted_, rhi::kDefaultWaitTimeout))
        throw rhi::Error("WebGPU: submission " + std::to_string(submitted_) + " did not complete within " +
                         std::to_string(rhi::kDefaultWaitTimeout.count()) + " ms");
}

void WebGpuDevice::do_wait_idle() { wait_all(); }

std::vector<rhi::Message> WebGpuDevice::do_take_messages() {
    process_events();
    return std::exchange(messages_, {});
}

std::unique_ptr<rhi::Device> create_device(const rhi::DeviceDesc& desc) { return std::make_unique<WebGpuDevice>(desc); }

}  // namespace hm::webgpu
