// The GL objects behind each RHI object. Each owns its GL name(s) and frees them in its
// destructor; GL itself defers the free until queued commands that use the object are done,
// which is the RHI's lifetime rule, so no deferred-deletion queue is needed.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "gl_api.h"
#include "gl_formats.h"
#include "gl_translate.h"
#include "hm/rhi/device.h"

namespace hm::gl {

class GlDevice;

// Keeps Device::live_objects() exact: one per live RHI object, as a member so every
// constructor path (including a throwing one after it) counts correctly.
class LiveToken {
public:
    explicit LiveToken(GlDevice& device);
    ~LiveToken();
    LiveToken(const LiveToken&) = delete;
    LiveToken& operator=(const LiveToken&) = delete;

private:
    GlDevice& device_;
};

class GlBuffer final : public rhi::Buffer {
public:
    GlBuffer(GlDevice& device, const rhi::BufferDesc& desc);
    ~GlBuffer() override;
    GLuint id() const { return id_; }
    // Persistent coherent mapping of Upload buffers (null otherwise).
    std::byte* mapped() const { return mapped_; }

private:
    GlDevice& device_;
    LiveToken live_;
    GLuint id_ = 0;
    std::byte* mapped_ = nullptr;
};

class GlTexture final : public rhi::Texture {
public:
    GlTexture(GlDevice& device, const rhi::TextureDesc& desc);
    ~GlTexture() override;
    GLuint id() const { return id_; }
    GLenum target() const { return target_; }
    const GlFormat& format() const { return format_; }
    // Byte size of one (mip, layer) image, tightly packed.
    size_t image_size(uint32_t mip) const;
    // Estimated bytes of its storage (every mip and layer), for Device::allocated_bytes.
    uint64_t storage_bytes() const;

private:
    GlDevice& device_;
    LiveToken live_;
    GLuint id_ = 0;
    GLenum target_ = 0;
    GlFormat format_;
};

class GlSampler final : public rhi::Sampler {
public:
    GlSampler(GlDevice& device, const rhi::SamplerDesc& desc);
    ~GlSampler() override;
    GLuint id() const { return id_; }

private:
    GlDevice& device_;
    LiveToken live_;
    GLuint id_ = 0;
};

// SPIR-V is kept as is: the GLSL depends on the pipeline layout (slot flattening), so it is
// generated when a pipeline is created.
class GlShader final : public rhi::Shader {
public:
    GlShader(GlDevice& device, const rhi::ShaderDesc& desc);

private:
    LiveToken live_;
};

class GlBindGroupLayout final : public rhi::BindGroupLayout {
public:
    GlBindGroupLayout(GlDevice& device, const rhi::BindGroupLayoutDesc& desc);
    // Entries in binding order: the order slots are assigned in (gl_translate.h).
    const std::vector<rhi::BindingLayoutEntry>& sorted() const { return sorted_; }

private:
    LiveToken live_;
    std::vector<rhi::BindingLayoutEntry> sorted_;
};

class GlBindGroup final : public rhi::BindGroup {
public:
    // One resolved entry per layout entry, in the layout's binding order.
    struct Resolved {
        rhi::BindingType type = rhi::BindingType::UniformBuffer;
        GLuint buffer = 0;
        GLintptr offset = 0;
        GLsizeiptr size = 0;
        GLuint texture = 0;
        GLuint sampler = 0;
        GLint mip = 0;
        GLboolean layered = GL_FALSE;
        GLenum image_format = 0;
        // A texture array: `buffer` is the storage buffer of its elements' texture handles.
        bool handles = false;
    };
    GlBindGroup(GlDevice& device, const rhi::BindGroupDesc& desc);
    ~GlBindGroup() override;
    const std::vector<Resolved>& resolved() const { return resolved_; }
    bool has_storage() const { return has_storage_; }

private:
    Resolved texture_handles(const rhi::BindGroupDesc& desc, const rhi::BindingLayoutEntry& l);

    GlDevice& device_;
    LiveToken live_;
    std::vector<Resolved> resolved_;
    bool has_storage_ = false;
    // Texture arrays (GL_ARB_bindless_texture): the handles this group made resident and the
    // storage buffers that hold them.
    std::vector<GLuint64> handles_;
    std::vector<std::pair<GLuint, uint64_t>> handle_buffers_;  // GL name, bytes
};

class GlPipeline final : public rhi::Pipeline {
public:
    GlPipeline(GlDevice& device, const rhi::GraphicsPipelineDesc& desc);
    GlPipeline(GlDevice& device, const rhi::ComputePipelineDesc& desc);
    ~GlPipeline() override;

    GLuint program() const { return program_; }
    GLuint vao() const { return vao_; }
    const SlotTable& slots() const { return slots_; }
    // GL slot of each entry of set `set`, in the set layout's binding order.
    const std::vector<uint32_t>& set_slots(uint32_t set) const { return set_slots_[set]; }
    // Whether a stage of the pipeline uses entry `index` (binding order) of set `set`: a layout
    // may declare more than a pipeline's shaders read (the depth prepass and the material
    // textures), and binding those costs GL calls and driver state changes for nothing.
    bool slot_used(uint32_t set, size_t index) const { return set_used_[set][index]; }
    const rhi::GraphicsPipelineDesc& graphics() const { return graphics_; }
    GLenum topology() const { return topology_; }
    // >= 0 when the driver lacks ARB_shader_draw_parameters and SPIRV-Cross fell back to a
    // plain uniform for the base instance, which must then be set per draw.
    GLint base_instance_location() const { return base_instance_location_; }
    // Its shaders may store to a storage buffer or image (one not declared readonly), so a later
    // command that reads storage needs a glMemoryBarrier first.
    bool writes_storage() const { return writes_storage_; }
    bool has_push_constants() const { return !push_uniforms_.empty(); }
    // Makes the program's push-constant uniforms hold `push` (rhi::kMaxPushConstantBytes bytes):
    // one glProgramUniform* for each member whose bytes differ from what the program holds. Only
    // members that overlap [first, end) can have changed since the last sync (the replay tracks
    // the bytes push_constants wrote); the rest are not compared.
    void sync_push_constants(const GlApi& gl, const std::byte* push, uint32_t first = 0, uint32_t end = rhi::kMaxPushConstantBytes) const;

private:
    struct PushUniform {
        GLint location = -1;
        uint32_t offset = 0, extent = 0;  // member.offset, member.extent(), computed once
        PushMember member;
    };
    void build_slots(GlDevice& device);
    // Locations of the stages' push-constant members (those the GL compiler kept).
    void find_push_uniforms(const GlApi& gl, const std::vector<const TranslatedShader*>& stages);
    void mark_used(const std::vector<const TranslatedShader*>& stages);

    GlDevice& device_;
    LiveToken live_;
    GLuint program_ = 0;
    GLuint vao_ = 0;
    SlotTable slots_;
    std::array<std::vector<uint32_t>, rhi::kMaxBindGroups> set_slots_;
    std::array<std::vector<bool>, rhi::kMaxBindGroups> set_used_;
    rhi::GraphicsPipelineDesc graphics_;
    GLenum topology_ = GL_TRIANGLES;
    GLint base_instance_location_ = -1;
    bool writes_storage_ = false;
    std::vector<PushUniform> push_uniforms_;
    // What the program's uniforms hold (GL keeps uniform values per program); nothing is known
    // before the first sync.
    mutable std::array<std::byte, rhi::kMaxPushConstantBytes> push_held_{};
    mutable bool push_held_known_ = false;
};

}  // namespace hm::gl
