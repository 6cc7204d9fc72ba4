// A scene on the GPU: one vertex and one index buffer for all primitives, the instance and
// material storage buffers of set 0, and one immutable bind group per material (set 1), or on
// the bindless path one texture-array group for every material (docs/binding-model.md).
// Draws are sorted into batches by alpha mode, material and winding, so a frame binds each
// material's group once and never updates a descriptor per draw.
// Construction either completes or throws: no half-built GPU state survives a failed load.
#pragma once

#include <array>
#include <memory>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "hm/renderer/culling.h"
#include "hm/renderer/gpu_data.h"
#include "hm/renderer/gpu_deformation.h"
#include "hm/renderer/settings.h"
#include "hm/rhi/device.h"
#include "hm/scene/scene.h"

namespace hm::renderer {

struct DrawCall {
    uint32_t index_count = 0;
    uint32_t first_index = 0;
    int32_t vertex_offset = 0;
    uint32_t first_instance = 0;
    uint32_t instance_count = 1;
};

// Where one primitive sits in the merged vertex and index buffers.
struct GpuPrimRange {
    uint32_t first_index, index_count;
    int32_t vertex_offset;
    int material;
};

struct DrawBatch {
    uint32_t material = 0;
    // Points and lines draw in the depth prepass and the forward passes, never in shadow maps.
    scene::Topology topology = scene::Topology::Triangles;
    scene::AlphaMode alpha = scene::AlphaMode::Opaque;
    bool double_sided = false;
    bool mirrored = false;  // negative determinant: front-face winding flips
    std::vector<DrawCall> draws;
    // KHR_materials_transmission: drawn after the transmission copy, by the transparent pass
    // (sorted like BLEND), never in the depth prepass or the opaque forward pass.
    bool transmission = false;
    bool sorted() const { return alpha == scene::AlphaMode::Blend || transmission; }
};

// One BLEND or transmissive instance (a draw of one instance, never merged): batches()[batch].draws[draw],
// with the world-space centre of its bounds, the point the transparent pass sorts by.
struct BlendDraw {
    uint32_t batch = 0, draw = 0;
    glm::vec3 center{0.0f};
};

struct SceneOptions {
    // Compress normal maps to BC5 (two channels, Z rebuilt in the shader) where the device
    // supports it: a quarter of the memory of RGBA8. Off by default.
    bool bc5_normal_maps = false;
    // Bake settings of the scene's environment (prefilter size and samples).
    IblSettings ibl;
    // Anisotropic filtering of trilinear material samplers (1 = off; clamped to the device).
    float max_anisotropy = 8.0f;
    // Set by the Renderer (BindingPath): material textures as one texture array group (set 1,
    // `material_layout` has the array) that GPUMaterialData's indices select, instead of a
    // group per material.
    bool bindless = false;
};

// The scene's materials followed by the default material that primitives without one use (its
// index is scene.materials.size()); GpuScene and the path tracer index the same list.
std::vector<scene::Material> materials_with_default(const scene::Scene& scene);
// An instance's per-primitive GPU record: model and normal matrix, material, mirroring sign.
GPUInstanceData instance_data(const glm::mat4& world, uint32_t material, uint32_t flags = 0);

// The scene's KHR_lights_punctual lights as the shaders read them (world space; spot cone
// scale and offset precomputed as the extension's text does). Empty for a scene without them.
std::vector<GPUPunctualLight> punctual_light_data(const scene::Scene& scene);
// The extension records of `mats` (material_ext.cpp), and a line naming the extensions in `bits`.
std::vector<GPUMaterialExt> gpu_material_exts(const std::vector<scene::Material>& mats);
// The whole extension buffer: the sheen albedo table (kMaterialExtTableBytes), then the records,
// with `slots[m]` as material m's GPUMaterialExt::texture_slots (the bindless path; none: 0).
using GPUExtTextureSlots = std::array<glm::uvec4, 2>;
std::vector<std::byte> material_ext_buffer_data(const std::vector<scene::Material>& mats, std::span<const GPUExtTextureSlots> slots = {});
std::string material_ext_names(uint32_t bits);
// The extension textures of a material in kExtTex* order (material_ext_textures.glsl), the
// GPUMaterialExt::textures bits of those it samples (present, and their extension on), their
// transforms, and the set-3 layout of forward_ext_tex.frag (fifteen textures, the transforms;
// bindless: the transforms alone, the textures being elements of the scene's array).
std::array<const scene::TextureRef*, kMaterialExtTextureCount> ext_texture_refs(const scene::MaterialExtensions& e);
uint32_t ext_texture_bits(const scene::MaterialExtensions& e);
std::vector<GPUExtTextureTransforms> ext_texture_transforms(const std::vector<scene::Material>& mats);
rhi::BindGroupLayoutDesc material_ext_texture_layout_desc(bool bindless = false);
std::string material_ext_texture_names(uint32_t texture_bits);  // "clearcoat, sheenColor", the glTF names

class GpuScene {
public:
    GpuScene(rhi::Device& device, const scene::Scene& scene, const rhi::BindGroupLayout& material_layout, const SceneOptions& options = {});

    // A new pose of the scene it was built from (scene::evaluate + deform_instances on a copy
    // of the same rest scene): rewrites the vertex and instance buffers and the batches. Throws
    // rhi::Error when the vertex count or the instance count differs (another scene).
    // The caller makes sure no frame in flight reads the buffers (Renderer::update_pose waits).
    // A scene uploaded with its deformations (deformation() not null) takes a pose that is only
    // evaluated (scene::evaluate, no deform_instances): instance matrices, batches and posed
    // bounds change here, the posed vertices when the frame poses them (GPU or CPU).
    void update_pose(rhi::Device& device, const scene::Scene& posed);

    // Skinned or morphed instances uploaded undeformed: what poses them (null for a static
    // scene, and for one deformed on the CPU before upload). pose_serial() changes with every
    // update_pose, so the renderer knows when the posed ranges are stale.
    const GpuDeformation* deformation() const { return deform_.get(); }
    GpuDeformation* deformation() { return deform_.get(); }
    uint64_t pose_serial() const { return pose_serial_; }
    // Skinning::Cpu: poses every deformed range on the CPU and uploads it.
    void pose_on_cpu(rhi::Device& device, const scene::Scene& posed);

    const rhi::Buffer& vertex_buffer() const { return *vertices_; }
    const rhi::Buffer& index_buffer() const { return *indices_; }
    const rhi::Buffer& instance_buffer() const { return *instances_; }
    const rhi::Buffer& material_buffer() const { return *materials_; }
    const rhi::Buffer& texture_transform_buffer() const { return *transforms_; }
    // Null when the scene has no point or spot lights (nothing is allocated for them).
    const rhi::Buffer* punctual_light_buffer() const { return punctual_.get(); }
    uint32_t punctual_light_count() const { return punctual_count_; }
    // Writes each light's first punctual shadow layer (-1: none) into the light buffer, when it
    // differs from what the buffer holds (the assignment changes with the view and the budget).
    void set_punctual_shadow_layers(rhi::Device& device, const std::vector<float>& layers);
    uint32_t bc5_textures() const { return bc5_textures_; }
    // Set 1 of material m: its own group, or on the bindless path the one texture-array group.
    const rhi::BindGroup& material_group(uint32_t m) const { return bindless_group_ ? *bindless_group_ : *material_groups_.at(m); }
    bool bindless() const { return bindless_group_ != nullptr; }
    // The bindless array's written elements (distinct image and sampler pairs, the two stand-ins
    // included); 0 on the group path.
    uint32_t bindless_textures() const { return uint32_t(bindless_slots_.size()); }
    // KHR_materials_*: the per-material records, null when no material uses an extension (then
    // no buffer exists and no pass builds an extension variant); the extensions material m uses
    // and those of the whole scene (kMatExt* bits).
    const rhi::Buffer* material_ext_buffer() const { return material_ext_.get(); }
    uint32_t material_extensions(uint32_t m) const { return m < material_ext_bits_.size() ? material_ext_bits_[m] : 0u; }
    uint32_t material_extensions() const { return material_ext_union_; }
    // The extension textures material m samples (1 << kExtTex* bits; 0: it draws without set 3)
    // and its set-3 group (null for such a material). The groups, their layout, the transform
    // buffer and nothing else exist only when some material samples an extension texture.
    uint32_t material_ext_textures(uint32_t m) const { return m < material_ext_tex_bits_.size() ? material_ext_tex_bits_[m] : 0u; }
    uint32_t material_ext_textures() const { return material_ext_tex_union_; }
    // On the bindless path every such material shares one group (the transforms; the textures
    // are elements of the scene's array that GPUMaterialExt::texture_slots names).
    const rhi::BindGroup* material_ext_texture_group(uint32_t m) const {
        if (ext_texture_bindless_group_) return material_ext_textures(m) != 0u ? ext_texture_bindless_group_.get() : nullptr;
        return m < ext_texture_groups_.size() ? ext_texture_groups_[m].get() : nullptr;
    }
    const rhi::Buffer* ext_texture_transform_buffer() const { return ext_transforms_.get(); }
    const std::vector<DrawBatch>& batches() const { return batches_; }
    // The batches' draws restricted to the instances that meet `volume` (culling.h), in the
    // same order; every draw when volume is null or the scene cannot be culled (deformed
    // instances, whose posed bounds only the GPU knows).
    ViewDraws view_draws(const CullVolume* volume) const;
    bool cullable() const { return !instance_bounds_.empty(); }
    // Every instance-buffer entry's world bounds (empty when not cullable): what GpuCuller tests.
    const std::vector<Bounds>& instance_bounds() const { return instance_bounds_; }

    // The BLEND draws back to front for a camera's view matrix: farthest centre (view-space
    // depth) first, scene order between equal depths. The rule for intersecting objects
    // follows from it: they are ordered as wholes, by their centres (README, "Transparency").
    std::vector<BlendDraw> blend_order(const glm::mat4& view) const;
    const std::vector<BlendDraw>& blend_draws() const { return blend_draws_; }

    bool has(scene::AlphaMode mode) const;
    // Whether a drawn material uses KHR_materials_transmission (the transmission copy runs).
    bool has_transmission() const { return has_transmission_; }
    bool empty() const { return batches_.empty(); }
    uint64_t triangle_count() const { return triangles_; }  // of triangle primitives (points and lines not counted)
    uint64_t instance_count() const { return instance_count_; }
    uint32_t material_count() const { return uint32_t(material_data_.size()); }

private:
    std::unique_ptr<rhi::Texture> upload_image(rhi::Device& device, const scene::Image& image, size_t index, bool bc5);
    void upload_textures(rhi::Device& device, const scene::Scene& s, const std::set<int>& bc5_images, float max_anisotropy);
    void set_bounds(std::vector<Bounds> bounds);
    void create_material_groups(rhi::Device& device, const std::vector<scene::Material>& mats, const rhi::BindGroupLayout& layout);
    void create_ext_texture_groups(rhi::Device& device, const std::vector<scene::Material>& mats, const std::string& scene_name);
    rhi::BindGroupEntry texture_entry(uint32_t binding, const scene::TextureRef& ref, const rhi::Texture& fallback) const;
    // The bindless path: the array element of each material texture (written into `data`).
    void assign_bindless_slots(const std::vector<scene::Material>& mats, std::vector<GPUMaterialData>& data, size_t sampler_count);
    void create_bindless_group(rhi::Device& device, const rhi::BindGroupLayout& layout, const std::string& scene_name);

    std::unique_ptr<rhi::Buffer> vertices_, indices_, instances_, materials_, transforms_, punctual_;
    std::unique_ptr<GpuDeformation> deform_;
    std::vector<std::vector<GpuPrimRange>> prims_;  // with deform_: where each layout primitive sits
    uint64_t pose_serial_ = 1;
    uint32_t punctual_count_ = 0;
    std::vector<GPUPunctualLight> punctual_data_;  // what the punctual buffer holds
    std::vector<GPUMaterialData> material_data_;   // what the material buffer holds
    std::set<int> bc5_images_;                     // normal maps uploaded as BC5 (the material flag)
    // KHR_animation_pointer: a pose may change material factors; rewrites the buffer if so.
    void update_materials(rhi::Device& device, const scene::Scene& posed, const std::vector<scene::Material>& mats);
    void update_punctual_lights(rhi::Device& device, const scene::Scene& posed);
    std::unique_ptr<rhi::Buffer> material_ext_;
    std::vector<std::byte> material_ext_data_;  // what material_ext_ holds (update_materials compares)
    std::vector<uint32_t> material_ext_bits_;
    uint32_t material_ext_union_ = 0;
    std::vector<uint32_t> material_ext_tex_bits_;
    uint32_t material_ext_tex_union_ = 0;
    std::unique_ptr<rhi::BindGroupLayout> ext_texture_layout_;
    std::unique_ptr<rhi::Buffer> ext_transforms_;
    // What the two transform buffers hold (KHR_animation_pointer rewrites them on a pose).
    std::vector<GPUTextureTransforms> transform_data_;
    std::vector<GPUExtTextureTransforms> ext_transform_data_;
    uint32_t bc5_textures_ = 0;
    std::vector<std::unique_ptr<rhi::Texture>> textures_;
    std::vector<std::unique_ptr<rhi::Sampler>> samplers_;
    std::unique_ptr<rhi::Sampler> default_sampler_;
    std::unique_ptr<rhi::Texture> white_, flat_normal_;
    std::vector<std::unique_ptr<rhi::BindGroup>> material_groups_;
    // The bindless path: the array's elements in order, (image, sampler) with -1 for the white
    // stand-in (element 0) / the default sampler, -2 for the flat normal (element 1).
    std::vector<std::pair<int, int>> bindless_slots_;
    std::unique_ptr<rhi::BindGroup> bindless_group_;
    std::vector<std::unique_ptr<rhi::BindGroup>> ext_texture_groups_;  // set 3; null where a material has none
    std::unique_ptr<rhi::BindGroup> ext_texture_bindless_group_;       // set 3 of the bindless path
    std::vector<GPUExtTextureSlots> ext_texture_slots_;                // per material, the bindless path
    std::vector<DrawBatch> batches_;
    std::vector<BlendDraw> blend_draws_;
    std::vector<Bounds> instance_bounds_;  // per instance-buffer entry; empty: not cullable
    std::vector<Bounds> cluster_bounds_;   // per kCullClusterSize entries
    bool has_transmission_ = false;
    uint64_t triangles_ = 0;
    uint64_t instance_count_ = 0;     // the records drawn: visible instances times their primitives
    uint64_t instance_capacity_ = 0;  // with hidden instances too (the instance buffer's size)
    uint64_t vertex_count_ = 0;
};

}  // namespace hm::renderer
