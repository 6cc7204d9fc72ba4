// The validation layer: every public Device and CommandList method checks its call here, once
// for every backend, and then calls the backend's do_ method (device.h lists the rules). Each
// message names the call, the object and, where there is one, the fix.
#include <algorithm>
#include <bit>
#include <utility>

#include "hm/rhi/device.h"
#include "hm/rhi/reflection.h"

#ifndef HM_RHI_VALIDATION
#define HM_RHI_VALIDATION 1
#endif

namespace hm::rhi {
namespace {

// CMake option HM_RHI_VALIDATION: with 0 the per-command checks below (set_viewport .. dispatch)
// and the state they keep are compiled out, so each call costs the backend's work alone.
constexpr bool kCommandChecks = HM_RHI_VALIDATION != 0;

std::string quoted(const std::string& name) { return "'" + name + "'"; }
std::string num(uint64_t v) { return std::to_string(v); }

[[noreturn]] void fail(const std::string& call, const std::string& problem) {
    throw Error(ErrorCode::Misuse, "rhi::" + call + ": " + problem);
}
// The device lacks `feature`: an Unsupported error (tests skip the case on that device).
[[noreturn]] void unsupported(const std::string& call, std::string feature, const std::string& problem) {
    throw Error::unsupported(std::move(feature), "rhi::" + call + ": " + problem);
}

bool storage_format_ok(Format f) { return f != Format::Undefined && !is_srgb(f) && !is_depth(f) && !is_compressed(f); }

// Layout compatibility, decided once: the same object, or the same entries in any order.
bool compatible(const BindGroupLayout& a, const BindGroupLayout& b) {
    if (&a == &b) return true;
    const auto& x = a.desc().entries;
    const auto& y = b.desc().entries;
    if (x.size() != y.size()) return false;
    for (const BindingLayoutEntry& e : x) {
        auto it = std::find_if(y.begin(), y.end(), [&](const BindingLayoutEntry& f) { return f.binding == e.binding; });
        if (it == y.end() || it->type != e.type || it->stages != e.stages) return false;
        const bool texture = e.type == BindingType::SampledTexture || e.type == BindingType::StorageTexture;
        if (texture && it->texture_type != e.texture_type) return false;
        if (e.type == BindingType::StorageTexture && it->storage_format != e.storage_format) return false;
    }
    return true;
}

std::string formats(const std::vector<Format>& colors, Format depth) {
    std::string s = "colour [";
    for (size_t i = 0; i < colors.size(); ++i) s += (i ? " " : "") + std::string(to_string(colors[i]));
    return s + "] depth " + to_string(depth);
}

// The sample count of a texture or pipeline: a known count and one this device has.
void check_samples(const DeviceInfo& info, uint32_t samples, bool color, bool depth, const std::string& call) {
    check_sample_count(info, samples, color, depth, "rhi::" + call);
}

bool is_integer(Format f) { return f == Format::R32UI; }

void check_texture_desc(const DeviceInfo& info, const TextureDesc& d) {
    const std::string call = "create_texture(" + quoted(d.name) + ")";
    if (d.format == Format::Undefined) fail(call, "format is Undefined");
    if (d.width == 0 || d.height == 0 || d.layers == 0 || d.mips == 0)
        fail(call, "width, height, layers and mips must each be at least 1 (got " + num(d.width) + "x" + num(d.height) + ", " +
                       num(d.layers) + " layers, " + num(d.mips) + " mips)");
    if (d.usage == 0) fail(call, "usage is 0; set kTextureSampled, kTextureRenderTarget and/or kTextureStorage");
    const uint32_t max_mips = uint32_t(std::bit_width(std::max(d.width, d.height)));
    if (d.mips > max_mips)
        fail(call, num(d.mips) + " mips requested; a " + num(d.width) + "x" + num(d.height) + " texture has at most " + num(max_mips));
    if (d.type == TextureType::Cube && (d.layers != 6 || d.width != d.height)) fail(call, "a Cube needs layers = 6 and square faces");
    if (d.type == TextureType::Tex2D && d.layers != 1) fail(call, "a Tex2D has layers = 1; use TextureType::Tex2DArray for layers");
    if ((d.usage & kTextureStorage) && !storage_format_ok(d.format))
        fail(call, std::string("format ") + to_string(d.format) + " cannot be a storage image; use a linear, uncompressed colour format");
    if ((d.usage & kTextureRenderTarget) && is_compressed(d.format)) fail(call, "a compressed format cannot be a render target");
    if (is_compressed(d.format) && !info.bc_compression)
        unsupported(call, "BC compression",
                    std::string("format ") + to_string(d.format) + " is not supported by '" + info.device_name +
                        "' (DeviceInfo::bc_compression is false)");
    check_samples(info, d.samples, !is_depth(d.format), is_depth(d.format), call);
    if (d.samples > 1) {
        if (d.type != TextureType::Tex2D || d.mips != 1 || d.layers != 1)
            fail(call, num(d.samples) + " samples: a multisampled texture is a Tex2D with one mip and one layer");
        if (d.usage != kTextureRenderTarget)
            fail(call,
                 num(d.samples) +
                     " samples: a multisampled texture has usage kTextureRenderTarget alone (it cannot be sampled or a storage image; "
                     "resolve it into a single-sample texture with ColorAttachment::resolve / DepthAttachment::resolve and sample "
                     "that)");
        if (is_integer(d.format))
            fail(call, std::string("format ") + to_string(d.format) + " is an integer format and cannot be multisampled");
    }
    if (info.max_texture_size && (d.width > info.max_texture_size || d.height > info.max_texture_size))
        unsupported(
            call, "textures larger than " + num(info.max_texture_size) + " per side",
            num(d.width) + "x" + num(d.height) + " exceeds this device's largest texture (" + num(info.max_texture_size) + " per side)");
}

void check_layout_desc(const PipelineLayoutDesc& l, const std::string& call) {
    if (l.groups.size() > kMaxBindGroups)
        fail(call, num(l.groups.size()) + " bind groups; at most kMaxBindGroups (" + num(kMaxBindGroups) + ")");
    if (l.push_constant_size > kMaxPushConstantBytes || l.push_constant_size % 4)
        fail(call, "push_constant_size " + num(l.push_constant_size) + " must be a multiple of 4 and at most kMaxPushConstantBytes (" +
                       num(kMaxPushConstantBytes) + ")");
}

void check_shader_slot(const Shader* s, ShaderStage stage, const std::string& call, const char* slot) {
    if (!s) fail(call, std::string("needs a ") + slot + " shader");
    if (s->stage() != stage)
        fail(call, "shader " + quoted(s->name()) + " is a " + to_string(s->stage()) + " shader but is used as the " + slot + " shader");
}

}  // namespace

// ---- objects ---------------------------------------------------------------------------------

void check_sample_count(const DeviceInfo& info, uint32_t samples, bool color, bool depth, const std::string& who) {
    if (samples == 0 || !std::has_single_bit(samples) || !(samples & kKnownSampleCounts))
        throw Error(ErrorCode::Misuse, who + ": samples " + num(samples) + " is not a sample count; use 1, 2, 4 or 8");
    const uint32_t have = (color ? info.color_sample_counts : kKnownSampleCounts) & (depth ? info.depth_sample_counts : kKnownSampleCounts);
    const char* kind = color && depth ? "colour and depth" : color ? "colour" : "depth";
    if (!(samples & have))
        throw Error::unsupported(num(samples) + "x MSAA " + kind + " targets",
                                 who + ": " + num(samples) + " samples are not supported by '" + info.device_name + "' for " + kind +
                                     " targets; it has " + sample_counts_string(have) +
                                     " (DeviceInfo::" + (color ? "color_sample_counts" : "depth_sample_counts") + ")");
}

BindGroup::BindGroup(const BindGroupDesc& d) : Object(d.name), layout_(d.layout) {
    for (const BindingLayoutEntry& l : d.layout->desc().entries) {
        if (l.type != BindingType::SampledTexture && l.type != BindingType::StorageTexture) continue;
        for (const BindGroupEntry& e : d.entries)
            if (e.binding == l.binding) textures_.push_back({e.texture, l.binding, l.type == BindingType::StorageTexture, e.mip});
    }
    for (const BindGroupEntry& e : d.entries)
        if (e.buffer) buffers_.push_back(e.buffer);
}

// ---- Swapchain ---------------------------------------------------------------------------------

const Texture* Swapchain::acquire() {
    if (!acquired_) acquired_ = do_acquire();
    return acquired_;
}

void Swapchain::present() {
    if (!acquired_)
        fail("Swapchain::present",
             "no image was acquired since the last present(); call acquire() first (and skip the frame if it returns null)");
    acquired_ = nullptr;
    do_present();
}

// ---- Device ------------------------------------------------------------------------------------

std::unique_ptr<Buffer> Device::create_buffer(const BufferDesc& d) {
    const std::string call = "create_buffer(" + quoted(d.name) + ")";
    if (d.size == 0) fail(call, "size is 0; give BufferDesc::size in bytes");
    if (d.usage == 0) fail(call, "usage is 0; set kBufferVertex, kBufferIndex, kBufferUniform and/or kBufferStorage");
    return do_create_buffer(d);
}

std::unique_ptr<Texture> Device::create_texture(const TextureDesc& d) {
    check_texture_desc(info(), d);
    return do_create_texture(d);
}

std::unique_ptr<Sampler> Device::create_sampler(const SamplerDesc& d) {
    const std::string call = "create_sampler(" + quoted(d.name) + ")";
    if (!(d.min_lod <= d.max_lod)) fail(call, "min_lod " + std::to_string(d.min_lod) + " is above max_lod " + std::to_string(d.max_lod));
    if (!(d.max_anisotropy >= 1.0f)) fail(call, "max_anisotropy must be at least 1 (1 = off)");
    return do_create_sampler(d);
}

std::unique_ptr<Shader> Device::create_shader(const ShaderDesc& d) {
    const std::string call = "create_shader(" + quoted(d.name) + ")";
    if (d.spirv.size() < 5 || d.spirv[0] != 0x07230203u)
        fail(call, "not SPIR-V (too short or wrong magic number); compile the GLSL with rhi::compile_glsl_* or glslangValidator -V");
    if (d.stage != kStageVertex && d.stage != kStageFragment && d.stage != kStageCompute)
        fail(call, "stage must be exactly one of vertex, fragment, compute");
    return do_create_shader(d);
}

std::unique_ptr<BindGroupLayout> Device::create_bind_group_layout(const BindGroupLayoutDesc& d) {
    const std::string call = "create_bind_group_layout(" + quoted(d.name) + ")";
    for (size_t i = 0; i < d.entries.size(); ++i) {
        const BindingLayoutEntry& e = d.entries[i];
        for (size_t j = 0; j < i; ++j)
            if (d.entries[j].binding == e.binding) fail(call, "binding " + num(e.binding) + " appears twice");
        if (e.stages == 0 || (e.stages & ~uint32_t(kStageAll))) fail(call, "binding " + num(e.binding) + " has no valid stages");
        if (e.type == BindingType::StorageTexture && !storage_format_ok(e.storage_format))
            fail(call, "binding " + num(e.binding) + ": storage_format " + to_string(e.storage_format) + " cannot be a storage image");
        if (e.array_count) {
            if (e.type != BindingType::SampledTexture)
                fail(call, "binding " + num(e.binding) + ": array_count is for SampledTexture bindings only, not " + to_string(e.type));
            if (!info().bindless)
                unsupported(call, "bindless texture arrays",
                            "binding " + num(e.binding) + " is a texture array (array_count " + num(e.array_count) +
                                "), and this device has " +
                                (info().bindless_note.empty() ? std::string("no texture arrays") : info().bindless_note) +
                                " (DeviceInfo::bindless false); use one texture per binding");
            if (e.array_count > info().max_bindless_textures)
                unsupported(call, "bindless texture arrays",
                            "binding " + num(e.binding) + ": array_count " + num(e.array_count) + " is past this device's " +
                                num(info().max_bindless_textures) + " (DeviceInfo::max_bindless_textures)");
        }
    }
    return do_create_bind_group_layout(d);
}

std::unique_ptr<BindGroup> Device::create_bind_group(const BindGroupDesc& d) {
    const std::string call = "create_bind_group(" + quoted(d.name) + ")";
    if (!d.layout) fail(call, "BindGroupDesc::layout is null");
    const BindGroupLayout& layout = *d.layout;
    for (const BindGroupEntry& e : d.entries) {
        const auto& le = layout.desc().entries;
        if (std::none_of(le.begin(), le.end(), [&](const BindingLayoutEntry& l) { return l.binding == e.binding; }))
            fail(call,
                 "binding " + num(e.binding) + " is not in layout " + quoted(layout.name()) + "; remove the entry or add it to the layout");
    }
    for (const BindingLayoutEntry& l : layout.desc().entries) {
        const std::string at = call + " binding " + num(l.binding) + " (" + to_string(l.type) + " in layout " + quoted(layout.name()) + ")";
        if (l.array_count) {
            // A texture array: one entry per element written, each element at most once; elements
            // left out stay unbound (partially bound) and must never be read.
            std::vector<bool> seen(l.array_count, false);
            for (const BindGroupEntry& x : d.entries) {
                if (x.binding != l.binding) continue;
                if (x.array_element >= l.array_count)
                    fail(at, "array_element " + num(x.array_element) + " is past the array's " + num(l.array_count) + " elements");
                if (seen[x.array_element]) fail(at, "array_element " + num(x.array_element) + " has two entries; give it one");
                seen[x.array_element] = true;
                if (!x.texture || x.buffer || !x.sampler)
                    fail(at, "array_element " + num(x.array_element) + " needs a texture and a sampler, and no buffer");
                if (!(x.texture->desc().usage & kTextureSampled))
                    fail(at, "texture " + quoted(x.texture->name()) + " lacks usage kTextureSampled; add it to TextureDesc::usage");
                if (x.texture->desc().type != l.texture_type)
                    fail(at, "texture " + quoted(x.texture->name()) + " is " + to_string(x.texture->desc().type) +
                                 " but the layout declares " + to_string(l.texture_type));
            }
            continue;
        }
        const BindGroupEntry* e = nullptr;
        for (const BindGroupEntry& x : d.entries) {
            if (x.binding != l.binding) continue;
            if (e) fail(at, "has two entries; give it one");
            e = &x;
        }
        if (!e) fail(at, "has no entry; every layout binding needs one");
        if (e->array_element) fail(at, "array_element " + num(e->array_element) + " on a binding that is not an array (array_count 0)");
        if (l.type == BindingType::UniformBuffer || l.type == BindingType::StorageBuffer) {
            const bool ubo = l.type == BindingType::UniformBuffer;
            if (!e->buffer || e->texture) fail(at, "needs a buffer (entry.buffer) and no texture");
            const Buffer& b = *e->buffer;
            if (!(b.desc().usage & (ubo ? kBufferUniform : kBufferStorage)))
                fail(at, "buffer " + quoted(b.name()) + " lacks usage " + (ubo ? "kBufferUniform" : "kBufferStorage") +
                             "; add it to BufferDesc::usage");
            if (e->offset >= b.desc().size || e->size > b.desc().size - e->offset)
                fail(at, "range [" + num(e->offset) + ", +" + num(e->size) + ") is outside buffer " + quoted(b.name()) + " (" +
                             num(b.desc().size) + " bytes)");
            if (e->offset % kBufferOffsetAlignment)
                fail(at, "offset " + num(e->offset) + " is not a multiple of kBufferOffsetAlignment (" + num(kBufferOffsetAlignment) + ")");
            continue;
        }
        const bool sampled = l.type == BindingType::SampledTexture;
        if (!e->texture || e->buffer) fail(at, "needs a texture (entry.texture) and no buffer");
        const Texture& t = *e->texture;
        if (!(t.desc().usage & (sampled ? kTextureSampled : kTextureStorage)))
            fail(at, "texture " + quoted(t.name()) + " lacks usage " + (sampled ? "kTextureSampled" : "kTextureStorage") +
                         "; add it to TextureDesc::usage");
        if (sampled) {
            if (t.desc().type != l.texture_type)
                fail(at, "texture " + quoted(t.name()) + " is " + to_string(t.desc().type) + " but the layout declares " +
                             to_string(l.texture_type));
            if (!e->sampler) fail(at, "needs a sampler (entry.sampler): textures are combined image samplers");
        } else {
            if (l.texture_type == TextureType::Cube && t.desc().type != TextureType::Cube)
                fail(at, "texture " + quoted(t.name()) + " is " + to_string(t.desc().type) + " but the layout declares a cube");
            if (l.texture_type == TextureType::Tex2DArray && t.desc().type == TextureType::Tex2D)
                fail(at, "texture " + quoted(t.name()) + " is 2D but the layout declares a 2D array");
            if (e->mip >= t.desc().mips) fail(at, "mip " + num(e->mip) + " but texture " + quoted(t.name()) + " has " + num(t.desc().mips));
            if (t.desc().format != l.storage_format)
                fail(at, "texture " + quoted(t.name()) + " is " + to_string(t.desc().format) + " but the layout declares storage_format " +
                             to_string(l.storage_format));
        }
    }
    return do_create_bind_group(d);
}

std::unique_ptr<Pipeline> Device::create_graphics_pipeline(const GraphicsPipelineDesc& d) {
    const std::string call = "create_graphics_pipeline(" + quoted(d.name) + ")";
    check_shader_slot(d.vertex, kStageVertex, call, "vertex");
    if (d.fragment) check_shader_slot(d.fragment, kStageFragment, call, "fragment");
    check_layout_desc(d.layout, call);
    if (d.color_formats.empty() && d.depth_format == Format::Undefined) fail(call, "no colour formats and no depth format");
    if (d.color_formats.size() > kMaxColorAttachments)
        fail(call, num(d.color_formats.size()) + " colour formats; at most kMaxColorAttachments (" + num(kMaxColorAttachments) + ")");
    for (Format f : d.color_formats)
        if (f == Format::Undefined || is_depth(f) || is_compressed(f))
            fail(call, std::string("colour format ") + to_string(f) + " cannot be a colour attachment; depth goes in depth_format");
    if (d.depth_format != Format::Undefined && !is_depth(d.depth_format))
        fail(call, std::string("depth_format ") + to_string(d.depth_format) + " is not a depth format");
    if (!d.blend.empty() && d.blend.size() != d.color_formats.size())
        fail(call,
             num(d.blend.size()) + " blend states for " + num(d.color_formats.size()) + " colour formats; give one per target or none");
    check_samples(info(), d.samples, !d.color_formats.empty(), d.depth_format != Format::Undefined, call);
    if (d.depth.clamp && !info().depth_clamp)
        unsupported(call, "depth clamp", "depth clamp is not supported by this device (DeviceInfo::depth_clamp)");
    if (d.vertex_buffers.size() > kMaxVertexBuffers)
        fail(call, num(d.vertex_buffers.size()) + " vertex buffers; at most kMaxVertexBuffers (" + num(kMaxVertexBuffers) + ")");
    for (const VertexAttribute& a : d.attributes)
        if (a.buffer >= d.vertex_buffers.size())
            fail(call, "attribute at location " + num(a.location) + " reads vertex buffer " + num(a.buffer) + " but only " +
                           num(d.vertex_buffers.size()) + " are described");
    validate_layout(d.vertex->name(), kStageVertex, d.vertex->spirv(), d.layout);
    if (d.fragment) validate_layout(d.fragment->name(), kStageFragment, d.fragment->spirv(), d.layout);
    if (d.topology == Topology::PointList && !reflect(d.vertex->spirv()).writes_point_size)
        fail(call, "topology PointList but vertex shader " + quoted(d.vertex->name()) +
                       " does not write gl_PointSize (Vulkan leaves the size of its points undefined); write gl_PointSize = 1.0");
    return do_create_graphics_pipeline(d);
}

std::unique_ptr<Pipeline> Device::create_compute_pipeline(const ComputePipelineDesc& d) {
    const std::string call = "create_compute_pipeline(" + quoted(d.name) + ")";
    check_shader_slot(d.compute, kStageCompute, call, "compute");
    check_layout_desc(d.layout, call);
    validate_layout(d.compute->name(), kStageCompute, d.compute->spirv(), d.layout);
    return do_create_compute_pipeline(d);
}

std::unique_ptr<Swapchain> Device::create_swapchain(uint32_t width, uint32_t height, bool vsync) {
    if (!info().presentable) fail("create_swapchain", "this device is headless; set DeviceDesc::window to render to a window");
    return do_create_swapchain(width, height, vsync);
}

void Device::write_buffer(Buffer& b, uint64_t offset, std::span<const std::byte> data) {
    if (offset > b.desc().size || data.size() > b.desc().size - offset)
        fail("write_buffer(" + quoted(b.name()) + ")",
             num(data.size()) + " bytes at offset " + num(offset) + " exceed its size " + num(b.desc().size));
    if (data.empty()) return;
    // Upload buffers are written in place: never under a submission that may still read them.
    // Decided on what the caller knows (wait, is_complete), never on a poll, so the same program
    // is refused on every device however fast its GPU.
    if (b.desc().memory == Memory::Upload && b.last_use_ > known_complete_)
        fail("write_buffer(" + quoted(b.name()) + ")", "submission " + num(b.last_use_) +
                                                           " reads this Upload buffer and is not known to have completed; write another "
                                                           "copy (one per frame in flight, rhi::FrameRing) "
                                                           "or wait(" +
                                                           num(b.last_use_) + ") first");
    do_write_buffer(b, offset, data);
}

namespace {
void check_subresource(const char* call, const Texture& t, uint32_t mip, uint32_t layer) {
    if (mip >= t.desc().mips || layer >= t.desc().layers)
        fail(std::string(call) + "(" + quoted(t.name()) + ")", "mip " + num(mip) + " layer " + num(layer) +
                                                                   " is out of range (the texture has " + num(t.desc().mips) + " mips, " +
                                                                   num(t.desc().layers) + " layers)");
}
}  // namespace

void Device::write_texture(Texture& t, uint32_t mip, uint32_t layer, std::span<const std::byte> data) {
    check_subresource("write_texture", t, mip, layer);
    if (t.desc().samples > 1)
        fail("write_texture(" + quoted(t.name()) + ")",
             "the texture has " + num(t.desc().samples) + " samples; a multisampled texture is written only by rendering into it");
    const uint64_t expected = image_bytes(t.desc().format, t.width(mip), t.height(mip));
    if (data.size() != expected)
        fail("write_texture(" + quoted(t.name()) + ", mip " + num(mip) + ")",
             "got " + num(data.size()) + " bytes; a tightly packed " + num(t.width(mip)) + "x" + num(t.height(mip)) + " " +
                 to_string(t.desc().format) + " level is " + num(expected));
    do_write_texture(t, mip, layer, data);
    t.access(mip, layer) = TextureAccess::Sampled;
}

std::vector<std::byte> Device::read_texture(const Texture& t, uint32_t mip, uint32_t layer) {
    check_subresource("read_texture", t, mip, layer);
    wait_last();
    if (t.desc().samples > 1)
        fail("read_texture(" + quoted(t.name()) + ")", "the texture has " + num(t.desc().samples) +
                                                           " samples; resolve it into a single-sample texture "
                                                           "(ColorAttachment::resolve / DepthAttachment::resolve) and read that");
    if (t.access(mip, layer) == TextureAccess::Undefined)
        messages_.push_back({MessageSeverity::Warning, "rhi::read_texture(" + quoted(t.name()) + ", mip " + num(mip) + ", layer " +
                                                           num(layer) + "): nothing was ever written there; contents are undefined"});
    return do_read_texture(t, mip, layer);
}

std::vector<std::byte> Device::read_buffer(const Buffer& b, uint64_t offset, uint64_t size) {
    const uint64_t total = b.desc().size;
    if (offset > total || (size && size > total - offset))
        fail("read_buffer(" + quoted(b.name()) + ")", "range [" + num(offset) + ", +" + num(size) + ") exceeds its size " + num(total));
    if (size == 0) size = total - offset;
    if (size == 0) return {};
    wait_last();
    return do_read_buffer(b, offset, size);
}

std::unique_ptr<CommandList> Device::begin_commands() { return do_begin_commands(); }

SubmissionId Device::submit(CommandList& list) {
    if (list.device_ != this) fail("submit", "the command list was made by another device");
    list.require_recording("submit");
    if (list.pass_ != CommandList::PassKind::None)
        fail("submit", "pass " + quoted(list.pass_name_) + " is still open; call end_render_pass() / end_compute_pass()");
    if (list.timer_open_) fail("submit", "timer " + quoted(list.open_timer_) + " is still open; call end_timer()");
    if (list.labels_) fail("submit", num(list.labels_) + " debug label(s) are still open; call pop_label()");
    list.submitted_ = true;
    const SubmissionId id = submitted_ + 1;
    try {
        do_submit(list, id);
    } catch (const Error& e) {
        throw Error(e.code(), "rhi::submit (submission " + num(id) + "): " + e.what(), e.feature());
    }
    submitted_ = id;
    for (const Buffer* b : list.used_) b->last_use_ = id;
    list.used_.clear();
    // Results are kept for kKeptResults submissions: never let more be pending.
    if (id > kKeptResults) wait(id - kKeptResults);
    return id;
}

void Device::fail_pending(const std::string& call, SubmissionId id) const {
    if (id > submitted_) fail(call, "submission " + num(id) + " was never made (the last is " + num(submitted_) + ")");
    fail(call, "submission " + num(id) + " has not completed yet; wait(" + num(id) + ") or poll is_complete(" + num(id) + ") first");
}

void Device::completed(SubmissionId id) {
    known_complete_ = std::max(known_complete_, id);
    for (; collected_ < known_complete_; ++collected_) results_.emplace(collected_ + 1, do_collect(collected_ + 1));
    while (results_.size() > kKeptResults) results_.erase(results_.begin());
}

void Device::wait(SubmissionId id, std::chrono::milliseconds timeout) {
    if (id <= known_complete_) return;
    const std::string call = "wait(" + num(id) + ")";
    if (id > submitted_) fail(call, "submission " + num(id) + " was never made (the last is " + num(submitted_) + ")");
    if (!do_wait(id, timeout))
        throw Error(ErrorCode::Timeout, "rhi::" + call + ": submission " + num(id) + " did not complete within " +
                                            num(uint64_t(timeout.count())) +
                                            " ms; the GPU may be hung, or the bound is too short for this work");
    completed(id);
}

bool Device::is_complete(SubmissionId id) {
    if (id <= known_complete_) return true;
    if (id > submitted_) fail_pending("is_complete(" + num(id) + ")", id);
    if (!do_is_complete(id)) return false;
    completed(id);
    return true;
}

void Device::wait_idle() {
    do_wait_idle();
    completed(submitted_);
}

SubmissionId Device::wait_last() {
    wait(submitted_);
    return submitted_;
}

std::vector<TimerResult> Device::timer_results(SubmissionId id) {
    if (id == 0) return {};
    if (id > known_complete_) fail_pending("timer_results(" + num(id) + ")", id);
    auto it = results_.find(id);
    if (it == results_.end())
        fail("timer_results(" + num(id) + ")", "the results of submission " + num(id) + " are no longer kept (the last " +
                                                   num(kKeptResults) + " submissions are); read them sooner");
    return it->second.timers;
}

std::vector<std::vector<std::byte>> Device::take_readbacks(SubmissionId id) {
    if (id > known_complete_ || id == 0) fail_pending("take_readbacks(" + num(id) + ")", id);
    auto it = results_.find(id);
    if (it == results_.end())
        fail("take_readbacks(" + num(id) + ")", "the results of submission " + num(id) + " are no longer kept (the last " +
                                                    num(kKeptResults) + " submissions are); take them sooner");
    return std::exchange(it->second.readbacks, {});
}

std::vector<Message> Device::take_messages() {
    std::vector<Message> out = std::move(messages_);
    messages_.clear();
    for (Message& m : do_take_messages()) out.push_back(std::move(m));
    return out;
}

// ---- CommandList: state ------------------------------------------------------------------------

void CommandList::fail(const std::string& call, const std::string& problem) const {
    const std::string where = pass_ == PassKind::None ? "" : " in pass " + quoted(pass_name_);
    throw Error(ErrorCode::Misuse, "rhi::" + call + where + ": " + problem);
}

void CommandList::require_recording(const char* call) const {
    if (submitted_)
        throw Error(ErrorCode::Misuse,
                    std::string("rhi::") + call +
                        ": the command list was already submitted; lists are one-shot, call Device::begin_commands() again");
}

void CommandList::require(PassKind kind, const char* call) const {
    require_recording(call);
    if (pass_ == kind) return;
    if (pass_ == PassKind::None)
        throw Error(ErrorCode::Misuse,
                    std::string("rhi::") + call + ": outside a pass; record it inside " +
                        (kind == PassKind::Render ? "begin_render_pass / end_render_pass" : "begin_compute_pass / end_compute_pass"));
    fail(call, std::string("belongs in a ") + (kind == PassKind::Render ? "render" : "compute") + " pass");
}

void CommandList::reset_pass_state(PassKind kind, const std::string& name) {
    pass_ = kind;
    pass_name_ = name;
    pipeline_ = nullptr;
    groups_ = {};
    groups_checked_ = 0;
    vertex_slots_ = 0;
    index_bound_ = false;
    index_offset_ = 0;
    push_words_ = 0;
}

// ---- CommandList: passes -----------------------------------------------------------------------

void CommandList::begin_render_pass(const RenderPassDesc& d) {
    require_recording("begin_render_pass");
    const std::string call = "begin_render_pass(" + quoted(d.name) + ")";
    if (pass_ != PassKind::None) fail(call, "the pass is still open; end it first");
    if (d.colors.empty() && !d.depth) fail(call, "no colour or depth attachment");
    if (d.colors.size() > kMaxColorAttachments)
        fail(call, num(d.colors.size()) + " colour attachments; at most kMaxColorAttachments (" + num(kMaxColorAttachments) + ")");
    uint32_t w = 0, h = 0, samples = 0;
    auto attachment = [&](const Texture* t, uint32_t mip, uint32_t layer, bool depth, const std::string& what) {
        if (!t) fail(call, what + " has no texture");
        if (!(t->desc().usage & kTextureRenderTarget))
            fail(call, what + " " + quoted(t->name()) + " lacks kTextureRenderTarget; add it to TextureDesc::usage");
        if (is_depth(t->desc().format) != depth)
            fail(call,
                 what + " " + quoted(t->name()) + (depth ? " is not a depth format" : " has a depth format; use RenderPassDesc::depth"));
        if (mip >= t->desc().mips || layer >= t->desc().layers)
            fail(call, what + " " + quoted(t->name()) + ": mip " + num(mip) + " / layer " + num(layer) + " is out of range");
        if (w == 0) {
            w = t->width(mip);
            h = t->height(mip);
        } else if (t->width(mip) != w || t->height(mip) != h) {
            fail(call, what + " " + quoted(t->name()) + " is " + num(t->width(mip)) + "x" + num(t->height(mip)) +
                           " but the first attachment is " + num(w) + "x" + num(h) + "; attachments must be the same size");
        }
        if (samples == 0) {
            samples = t->desc().samples;
        } else if (t->desc().samples != samples) {
            fail(call, what + " " + quoted(t->name()) + " has " + num(t->desc().samples) + " samples but the first attachment has " +
                           num(samples) + "; attachments must have the same sample count");
        }
    };
    std::vector<const Texture*> resolves;
    auto resolve = [&](const Texture* source, const Texture* target, const std::string& what) {
        if (!target) return;
        const std::string r = "the resolve target of " + what + " " + quoted(source->name());
        if (source->desc().samples == 1)
            fail(call, r + " is " + quoted(target->name()) + " but the attachment has 1 sample; only a multisampled attachment resolves");
        if (target->desc().samples != 1)
            fail(call, r + ", " + quoted(target->name()) + ", has " + num(target->desc().samples) + " samples; it must have 1");
        if (target->desc().format != source->desc().format)
            fail(call, r + ", " + quoted(target->name()) + ", is " + to_string(target->desc().format) + " but the attachment is " +
                           to_string(source->desc().format) + "; a resolve keeps the format");
        if (target->desc().type != TextureType::Tex2D || target->width() != source->width() || target->height() != source->height())
            fail(call, r + ", " + quoted(target->name()) + ", is " + num(target->width()) + "x" + num(target->height()) + " (" +
                           to_string(target->desc().type) + ") but the attachment is " + num(source->width()) + "x" +
                           num(source->height()) + "; it must be a Tex2D of the same size");
        if (!(target->desc().usage & kTextureRenderTarget))
            fail(call, r + ", " + quoted(target->name()) + ", lacks kTextureRenderTarget; add it to TextureDesc::usage");
        if (std::find(resolves.begin(), resolves.end(), target) != resolves.end() ||
            std::any_of(d.colors.begin(), d.colors.end(), [&](const ColorAttachment& c) { return c.texture == target; }) ||
            (d.depth && d.depth->texture == target) || std::find(d.sampled.begin(), d.sampled.end(), target) != d.sampled.end())
            fail(call, r + ", " + quoted(target->name()) + ", is used twice in the pass (as an attachment, sampled or another resolve)");
        resolves.push_back(target);
    };
    for (size_t i = 0; i < d.colors.size(); ++i)
        attachment(d.colors[i].texture, d.colors[i].mip, d.colors[i].layer, false, "colour attachment " + num(i));
    if (d.depth) attachment(d.depth->texture, 0, d.depth->layer, true, "the depth attachment");
    for (size_t i = 0; i < d.colors.size(); ++i) resolve(d.colors[i].texture, d.colors[i].resolve, "colour attachment " + num(i));
    if (d.depth && d.depth->resolve) {
        if (!device_->info().depth_resolve)
            unsupported(call, "depth resolve",
                        "depth resolve is not supported by '" + device_->info().device_name +
                            "' (DeviceInfo::depth_resolve is false); render depth single-sampled where it must be read");
        resolve(d.depth->texture, d.depth->resolve, "the depth attachment");
    }
    for (const Texture* s : d.sampled) {
        if (!s) fail(call, "null texture in RenderPassDesc::sampled");
        if (!(s->desc().usage & kTextureSampled)) fail(call, "sampled texture " + quoted(s->name()) + " lacks kTextureSampled");
    }
    do_begin_render_pass(d);
    // Sampled first, attachments second: a texture may be sampled at one mip and rendered at another.
    for (const Texture* s : d.sampled)
        for (uint32_t m = 0; m < s->desc().mips; ++m)
            for (uint32_t l = 0; l < s->desc().layers; ++l) s->access(m, l) = TextureAccess::Sampled;
    pass_colors_.clear();
    for (const ColorAttachment& c : d.colors) {
        c.texture->access(c.mip, c.layer) = TextureAccess::Attachment;
        pass_colors_.push_back(c.texture->desc().format);
    }
    pass_depth_ = Format::Undefined;
    if (d.depth) {
        d.depth->texture->access(0, d.depth->layer) = TextureAccess::Attachment;
        pass_depth_ = d.depth->texture->desc().format;
    }
    for (const Texture* r : resolves) r->access(0, 0) = TextureAccess::Attachment;
    pass_samples_ = samples;
    reset_pass_state(PassKind::Render, d.name);
}

void CommandList::end_render_pass() {
    require(PassKind::Render, "end_render_pass");
    do_end_render_pass();
    pass_ = PassKind::None;
}

void CommandList::begin_compute_pass(const ComputePassDesc& d) {
    require_recording("begin_compute_pass");
    const std::string call = "begin_compute_pass(" + quoted(d.name) + ")";
    if (pass_ != PassKind::None) fail(call, "the pass is still open; end it first");
    for (const Texture* s : d.sampled) {
        if (!s) fail(call, "null texture in ComputePassDesc::sampled");
        if (!(s->desc().usage & kTextureSampled)) fail(call, "sampled texture " + quoted(s->name()) + " lacks kTextureSampled");
    }
    for (const Texture* s : d.storage) {
        if (!s) fail(call, "null texture in ComputePassDesc::storage");
        if (!(s->desc().usage & kTextureStorage))
            fail(call, "storage texture " + quoted(s->name()) + " lacks kTextureStorage; add it to TextureDesc::usage");
    }
    do_begin_compute_pass(d);
    for (const Texture* s : d.sampled)
        for (uint32_t m = 0; m < s->desc().mips; ++m)
            for (uint32_t l = 0; l < s->desc().layers; ++l) s->access(m, l) = TextureAccess::Sampled;
    for (const Texture* s : d.storage)
        for (uint32_t m = 0; m < s->desc().mips; ++m)
            for (uint32_t l = 0; l < s->desc().layers; ++l) s->access(m, l) = TextureAccess::Storage;
    reset_pass_state(PassKind::Compute, d.name);
}

void CommandList::end_compute_pass() {
    require(PassKind::Compute, "end_compute_pass");
    do_end_compute_pass();
    pass_ = PassKind::None;
}

// ---- CommandList: state ------------------------------------------------------------------------

void CommandList::set_viewport(float x, float y, float width, float height) {
    if constexpr (kCommandChecks) {
        require(PassKind::Render, "set_viewport");
        if (!(width > 0.0f && height > 0.0f)) fail("set_viewport", "width and height must be positive");
    }
    do_set_viewport(x, y, width, height);
}

void CommandList::set_scissor(int32_t x, int32_t y, uint32_t width, uint32_t height) {
    if constexpr (kCommandChecks) {
        require(PassKind::Render, "set_scissor");
        if (x < 0 || y < 0) fail("set_scissor", "x and y must not be negative");
    }
    do_set_scissor(x, y, width, height);
}

void CommandList::set_pipeline(const Pipeline& p) {
    if constexpr (kCommandChecks) {
        require_recording("set_pipeline");
        auto call = [&] { return "set_pipeline(" + quoted(p.name()) + ")"; };  // built only on failure
        if (pass_ == PassKind::None) fail(call(), "outside a pass; begin a pass first");
        if (p.is_compute() != (pass_ == PassKind::Compute))
            fail(call(), std::string("a ") + (p.is_compute() ? "compute" : "graphics") + " pipeline in a " +
                             (pass_ == PassKind::Compute ? "compute" : "render") + " pass");
        if (!p.is_compute() && (p.color_formats() != pass_colors_ || p.depth_format() != pass_depth_))
            fail(call(), "the pipeline renders to " + formats(p.color_formats(), p.depth_format()) + " but the pass has " +
                             formats(pass_colors_, pass_depth_) + "; make color_formats / depth_format match the pass");
        if (!p.is_compute() && p.samples() != pass_samples_)
            fail(call(), "the pipeline has " + num(p.samples()) + " samples but the pass's attachments have " + num(pass_samples_) +
                             "; make GraphicsPipelineDesc::samples match the attachments");
    }
    do_set_pipeline(p);
    if constexpr (kCommandChecks) {
        pipeline_ = &p;
        groups_checked_ = 0;
        push_words_ = 0;
    }
}

void CommandList::check_group_access(uint32_t index, const BindGroup& g) const {
    for (const BindGroup::TextureUse& use : g.textures()) {
        const Texture& t = *use.texture;
        const TextureAccess want = use.storage ? TextureAccess::Storage : TextureAccess::Sampled;
        const uint32_t m0 = use.storage ? use.mip : 0, m1 = use.storage ? use.mip + 1 : t.desc().mips;
        for (uint32_t m = m0; m < m1; ++m)
            for (uint32_t l = 0; l < t.desc().layers; ++l) {
                if (t.access(m, l) == want) continue;
                const char* fix = use.storage                 ? "add it to ComputePassDesc::storage"
                                  : pass_ == PassKind::Render ? "add it to RenderPassDesc::sampled"
                                                              : "add it to ComputePassDesc::sampled";
                fail("set_bind_group(" + num(index) + ", " + quoted(g.name()) + ")",
                     std::string(use.storage ? "writes" : "samples") + " texture " + quoted(t.name()) + " (binding " + num(use.binding) +
                         ", mip " + num(m) + ", layer " + num(l) + ") that this pass did not declare " +
                         (use.storage ? "as storage" : "sampled") + "; " + fix);
            }
    }
}

void CommandList::set_bind_group(uint32_t index, const BindGroup& g) {
    if constexpr (kCommandChecks) {
        require_recording("set_bind_group");
        auto call = [&] { return "set_bind_group(" + num(index) + ", " + quoted(g.name()) + ")"; };
        if (pass_ == PassKind::None) fail(call(), "outside a pass; begin a pass first");
        if (index >= kMaxBindGroups) fail(call(), "index is at least kMaxBindGroups (" + num(kMaxBindGroups) + ")");
        check_group_access(index, g);
    }
    do_set_bind_group(index, g);
    if constexpr (kCommandChecks) {
        groups_[index] = &g;
        groups_checked_ &= ~(1u << index);
        for (const Buffer* b : g.buffers()) use(*b);
    }
}

void CommandList::push_constants(const void* data, uint32_t size, uint32_t offset) {
    if constexpr (kCommandChecks) {
        require_recording("push_constants");
        if (pass_ == PassKind::None) fail("push_constants", "outside a pass; begin a pass first");
        if (!pipeline_) fail("push_constants", "no pipeline is set; call set_pipeline() first");
        const uint32_t limit = pipeline_->layout().push_constant_size;
        if (size % 4 || offset % 4 || offset > limit || size > limit - offset)
            fail("push_constants", num(size) + " bytes at offset " + num(offset) + ": pipeline " + quoted(pipeline_->name()) +
                                       " declares push_constant_size " + num(limit) +
                                       " (offset and size are multiples of 4); raise PipelineLayoutDesc::push_constant_size");
    }
    if (size == 0) return;
    if constexpr (kCommandChecks) {
        if (!data) fail("push_constants", "data is null");
    }
    do_push_constants(data, size, offset);
    if constexpr (kCommandChecks) {
        const uint32_t words = size / 4, first = offset / 4;
        push_words_ |= (words >= 32 ? ~0u : ((1u << words) - 1)) << first;
    }
}

void CommandList::set_vertex_buffer(uint32_t slot, const Buffer& b, uint64_t offset) {
    if constexpr (kCommandChecks) {
        require(PassKind::Render, "set_vertex_buffer");
        auto call = [&] { return "set_vertex_buffer(" + num(slot) + ", " + quoted(b.name()) + ")"; };
        if (slot >= kMaxVertexBuffers) fail(call(), "slot is at least kMaxVertexBuffers (" + num(kMaxVertexBuffers) + ")");
        if (!(b.desc().usage & kBufferVertex)) fail(call(), "the buffer lacks kBufferVertex; add it to BufferDesc::usage");
        if (offset >= b.desc().size) fail(call(), "offset " + num(offset) + " is past the buffer's end (" + num(b.desc().size) + " bytes)");
    }
    do_set_vertex_buffer(slot, b, offset);
    if constexpr (kCommandChecks) {
        vertex_slots_ |= 1u << slot;
        use(b);
    }
}

void CommandList::set_index_buffer(const Buffer& b, IndexType type, uint64_t offset) {
    if constexpr (kCommandChecks) {
        require(PassKind::Render, "set_index_buffer");
        auto call = [&] { return "set_index_buffer(" + quoted(b.name()) + ")"; };
        if (!(b.desc().usage & kBufferIndex)) fail(call(), "the buffer lacks kBufferIndex; add it to BufferDesc::usage");
        const uint64_t size = type == IndexType::U16 ? 2 : 4;
        if (offset % size) fail(call(), "offset " + num(offset) + " is not a multiple of the index size (" + num(size) + ")");
        if (offset >= b.desc().size) fail(call(), "offset " + num(offset) + " is past the buffer's end (" + num(b.desc().size) + " bytes)");
    }
    do_set_index_buffer(b, type, offset);
    if constexpr (kCommandChecks) {
        index_bound_ = true;
        index_offset_ = offset;
        use(b);
    }
}

// ---- CommandList: work -------------------------------------------------------------------------

void CommandList::check_bindings(const char* call, bool indexed) {
    if (!pipeline_) fail(call, "no pipeline is set; call set_pipeline() first");
    const auto& want = pipeline_->layout().groups;
    for (uint32_t i = 0; i < want.size(); ++i) {
        if (!want[i] || (groups_checked_ & (1u << i))) continue;
        if (!groups_[i])
            fail(call, "pipeline " + quoted(pipeline_->name()) + " uses set " + num(i) + " (layout " + quoted(want[i]->name()) +
                           ") but no bind group is bound there; call set_bind_group(" + num(i) + ", ...)");
        if (!compatible(groups_[i]->layout(), *want[i]))
            fail(call, "bind group " + quoted(groups_[i]->name()) + " at set " + num(i) + " has layout " +
                           quoted(groups_[i]->layout().name()) + " but pipeline " + quoted(pipeline_->name()) + " expects " +
                           quoted(want[i]->name()) + "; bind a group made with a compatible layout");
        groups_checked_ |= 1u << i;
    }
    const uint32_t size = pipeline_->layout().push_constant_size;
    const uint32_t need = size >= 128 ? ~0u : (1u << (size / 4)) - 1;
    if ((push_words_ & need) != need)
        fail(call, "pipeline " + quoted(pipeline_->name()) + " has a " + num(size) +
                       "-byte push-constant block that was not wholly written since set_pipeline(); push constants do not survive "
                       "set_pipeline, call push_constants() after it");
    if (pipeline_->is_compute()) return;
    const uint32_t vb = pipeline_->vertex_buffer_count();
    const uint32_t slots = vb >= 32 ? ~0u : (1u << vb) - 1;
    if ((vertex_slots_ & slots) != slots) {
        const uint32_t missing = uint32_t(std::countr_zero(~vertex_slots_ & slots));
        fail(call, "pipeline " + quoted(pipeline_->name()) + " reads vertex buffer " + num(missing) +
                       " but none is set; call set_vertex_buffer(" + num(missing) + ", ...)");
    }
    if (indexed && !index_bound_) fail(call, "no index buffer is set; call set_index_buffer() first");
}

void CommandList::draw(uint32_t vertex_count, uint32_t instance_count, uint32_t first_vertex, uint32_t first_instance) {
    if constexpr (kCommandChecks) {
        require(PassKind::Render, "draw");
        check_bindings("draw", false);
    }
    do_draw(vertex_count, instance_count, first_vertex, first_instance);
}

void CommandList::draw_indexed(uint32_t index_count, uint32_t instance_count, uint32_t first_index, int32_t vertex_offset,
                               uint32_t first_instance) {
    if constexpr (kCommandChecks) {
        require(PassKind::Render, "draw_indexed");
        check_bindings("draw_indexed", true);
    }
    do_draw_indexed(index_count, instance_count, first_index, vertex_offset, first_instance);
}

void CommandList::dispatch(uint32_t x, uint32_t y, uint32_t z) {
    if constexpr (kCommandChecks) {
        require(PassKind::Compute, "dispatch");
        check_bindings("dispatch", false);
    }
    do_dispatch(x, y, z);
}

void CommandList::check_indirect(const char* call, const Buffer& b, uint64_t offset, uint32_t count, uint32_t stride, uint32_t size) const {
    auto where = [&] { return std::string(call) + "(" + quoted(b.name()) + ")"; };  // built only on failure
    if (!(b.desc().usage & kBufferIndirect)) fail(where(), "the buffer lacks kBufferIndirect; add it to BufferDesc::usage");
    if (offset % kIndirectOffsetAlignment)
        fail(where(), "offset " + num(offset) + " is not a multiple of kIndirectOffsetAlignment (" + num(kIndirectOffsetAlignment) + ")");
    if (count == 0) fail(where(), "the draw count is 0; record nothing instead, or pass at least 1");
    if (stride < size || stride % 4)
        fail(where(), "stride " + num(stride) + " must be a multiple of 4 and at least the record's " + num(size) + " bytes");
    const uint64_t end = offset + uint64_t(count - 1) * stride + size;
    if (end > b.desc().size)
        fail(where(), num(count) + " record(s) of " + num(size) + " bytes every " + num(stride) + " from offset " + num(offset) +
                          " end at byte " + num(end) + ", past the buffer's " + num(b.desc().size) + " bytes");
}

void CommandList::check_indirect_index_offset(const char* call) const {
    if (index_offset_ != 0)
        fail(call, "the index buffer is bound at offset " + num(index_offset_) +
                       "; indirect draws read first_index from the start of the index buffer on every backend: bind it at offset 0 "
                       "and add the offset (in indices) to first_index");
}

void CommandList::draw_indirect(const Buffer& args, uint64_t offset, uint32_t draw_count, uint32_t stride) {
    if constexpr (kCommandChecks) {
        require(PassKind::Render, "draw_indirect");
        check_bindings("draw_indirect", false);
        check_indirect("draw_indirect", args, offset, draw_count, stride, sizeof(DrawIndirectArgs));
        use(args);
    }
    do_draw_indirect(args, offset, draw_count, stride);
}

void CommandList::draw_indexed_indirect(const Buffer& args, uint64_t offset, uint32_t draw_count, uint32_t stride) {
    if constexpr (kCommandChecks) {
        require(PassKind::Render, "draw_indexed_indirect");
        check_bindings("draw_indexed_indirect", true);
        check_indirect_index_offset("draw_indexed_indirect");
        check_indirect("draw_indexed_indirect", args, offset, draw_count, stride, sizeof(DrawIndexedIndirectArgs));
        use(args);
    }
    do_draw_indexed_indirect(args, offset, draw_count, stride);
}

void CommandList::draw_indexed_indirect_count(const Buffer& args, uint64_t offset, const Buffer& count, uint64_t count_offset,
                                              uint32_t max_draws, uint32_t stride) {
    if constexpr (kCommandChecks) {
        require(PassKind::Render, "draw_indexed_indirect_count");
        if (!device_->info().draw_indirect_count)
            unsupported("draw_indexed_indirect_count", "indirect draw count",
                        "device '" + device_->info().device_name +
                            "' cannot read the draw count from a buffer (DeviceInfo::draw_indirect_count is false); use "
                            "draw_indexed_indirect with a fixed number of records whose unused ones have instance_count 0");
        check_bindings("draw_indexed_indirect_count", true);
        check_indirect_index_offset("draw_indexed_indirect_count");
        check_indirect("draw_indexed_indirect_count", args, offset, max_draws, stride, sizeof(DrawIndexedIndirectArgs));
        check_indirect("draw_indexed_indirect_count", count, count_offset, 1, 4, 4);  // the count word
        use(args);
        use(count);
    }
    do_draw_indexed_indirect_count(args, offset, count, count_offset, max_draws, stride);
}

void CommandList::dispatch_indirect(const Buffer& args, uint64_t offset) {
    if constexpr (kCommandChecks) {
        require(PassKind::Compute, "dispatch_indirect");
        check_bindings("dispatch_indirect", false);
        check_indirect("dispatch_indirect", args, offset, 1, sizeof(DispatchIndirectArgs), sizeof(DispatchIndirectArgs));
        use(args);
    }
    do_dispatch_indirect(args, offset);
}

// ---- CommandList: timers and labels ------------------------------------------------------------

void CommandList::begin_timer(const std::string& name) {
    require_recording("begin_timer");
    const std::string call = "begin_timer(" + quoted(name) + ")";
    if (timer_open_) fail(call, "timer " + quoted(open_timer_) + " is still open; timers do not nest");
    if (timers_ >= kMaxTimersPerList) fail(call, "more than kMaxTimersPerList (" + num(kMaxTimersPerList) + ") timers in one command list");
    do_begin_timer(name);
    timer_open_ = true;
    open_timer_ = name;
    ++timers_;
}

void CommandList::end_timer() {
    require_recording("end_timer");
    if (!timer_open_) fail("end_timer", "no timer is open; call begin_timer() first");
    do_end_timer();
    timer_open_ = false;
}

void CommandList::read_texture(const Texture& t, uint32_t mip, uint32_t layer) {
    require_recording("read_texture");
    const std::string call = "read_texture(" + quoted(t.name()) + ")";
    if (pass_ != PassKind::None) fail(call, "inside pass " + quoted(pass_name_) + "; read textures between passes");
    if (mip >= t.desc().mips || layer >= t.desc().layers)
        fail(call, "mip " + num(mip) + " layer " + num(layer) + " is out of range (the texture has " + num(t.desc().mips) + " mips, " +
                       num(t.desc().layers) + " layers)");
    if (t.desc().samples > 1)
        fail(call, "the texture has " + num(t.desc().samples) + " samples; resolve it into a single-sample texture and read that");
    if (readbacks_ >= kMaxReadbacksPerList)
        fail(call, "more than kMaxReadbacksPerList (" + num(kMaxReadbacksPerList) + ") readbacks in one command list");
    do_read_texture(t, mip, layer);
    ++readbacks_;
}

void CommandList::push_label(const std::string& name) {
    require_recording("push_label");
    do_push_label(name);
    ++labels_;
}

void CommandList::pop_label() {
    require_recording("pop_label");
    if (labels_ == 0) fail("pop_label", "no label is open; call push_label() first");
    do_pop_label();
    --labels_;
}

}  // namespace hm::rhi
