#include "hm/renderer/gpu_scene.h"

#include <algorithm>
#include <cstring>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include <glm/gtc/matrix_inverse.hpp>

#include "hm/scene/image.h"

namespace hm::renderer {
namespace {

rhi::Filter to_rhi(scene::Filter f) { return f == scene::Filter::Nearest ? rhi::Filter::Nearest : rhi::Filter::Linear; }
rhi::Wrap to_rhi(scene::Wrap w) {
    switch (w) {
        case scene::Wrap::Repeat: return rhi::Wrap::Repeat;
        case scene::Wrap::MirroredRepeat: return rhi::Wrap::MirroredRepeat;
        case scene::Wrap::ClampToEdge: return rhi::Wrap::ClampToEdge;
    }
    return rhi::Wrap::Repeat;
}

rhi::SamplerDesc to_rhi(const scene::SamplerInfo& s, const std::string& name, float max_anisotropy = 1.0f) {
    rhi::SamplerDesc d;
    d.mag_filter = to_rhi(s.mag_filter);
    d.min_filter = to_rhi(s.min_filter);
    d.mip_filter = s.mip_filter == scene::MipFilter::Nearest ? rhi::Filter::Nearest : rhi::Filter::Linear;
    if (s.mip_filter == scene::MipFilter::None) d.max_lod = 0.0f;
    d.wrap_u = to_rhi(s.wrap_s);
    d.wrap_v = to_rhi(s.wrap_t);
    // Anisotropic filtering only for fully linear (trilinear) samplers: the filtering scheme
    // with anisotropy on is implementation-defined (Vulkan 1.3 "Texel Anisotropic Filtering"),
    // and lavapipe and SwiftShader both filter magnified texels too, ignoring a NEAREST
    // magnification filter. The backend clamps to the device's limit.
    if (d.min_filter == rhi::Filter::Linear && d.mag_filter == rhi::Filter::Linear && s.mip_filter == scene::MipFilter::Linear)
        d.max_anisotropy = std::max(1.0f, max_anisotropy);
    d.name = name;
    return d;
}

std::unique_ptr<rhi::Texture> solid_texture(rhi::Device& device, uint8_t r, uint8_t g, uint8_t b, const char* name) {
    auto t = device.create_texture({.format = rhi::Format::RGBA8, .width = 1, .height = 1, .name = name});
    const uint8_t px[4] = {r, g, b, 255};
    device.write_texture(*t, 0, 0, std::as_bytes(std::span(px)));
    return t;
}

// BC5 (RGTC2) encoder for normal maps: per 4x4 block and channel (R, G), the min and max
// become the endpoints and each texel picks the nearest of the 8 interpolated values.
// Simple and deterministic; quality is within one 8-bit step of the endpoints' spacing.
std::vector<uint8_t> encode_bc5(const scene::Image& img) {
    const uint32_t bw = (img.width + 3) / 4, bh = (img.height + 3) / 4;
    std::vector<uint8_t> out(size_t(bw) * bh * 16);
    for (uint32_t by = 0; by < bh; ++by)
        for (uint32_t bx = 0; bx < bw; ++bx)
            for (uint32_t c = 0; c < 2; ++c) {
                uint8_t v[16];
                for (uint32_t i = 0; i < 16; ++i) {
                    const uint32_t x = std::min(bx * 4 + i % 4, img.width - 1), y = std::min(by * 4 + i / 4, img.height - 1);
                    v[i] = img.rgba8[(size_t(y) * img.width + x) * 4 + c];
                }
                const uint8_t hi = *std::max_element(v, v + 16), lo = *std::min_element(v, v + 16);
                uint8_t* block = &out[(size_t(by) * bw + bx) * 16 + c * 8];
                block[0] = hi;  // red0 > red1 selects the 8-value mode
                block[1] = lo;
                uint64_t bits = 0;
                for (uint32_t i = 0; i < 16; ++i) {
                    // Palette of the 8-value mode: 0 -> hi, 1 -> lo, 2..7 -> (7-k)/7 hi + (k-1)/7 lo... in code order.
                    int best = 0, best_err = 1 << 30;
                    for (int k = 0; k < 8; ++k) {
                        int p;
                        if (hi == lo)
                            p = hi;
                        else if (k == 0)
                            p = hi;
                        else if (k == 1)
                            p = lo;
                        else
                            p = ((8 - k) * hi + (k - 1) * lo) / 7;
                        const int err = std::abs(p - int(v[i]));
                        if (err < best_err) best_err = err, best = k;
                    }
                    bits |= uint64_t(best) << (3 * i);
                }
                for (int b = 0; b < 6; ++b) block[2 + b] = uint8_t(bits >> (8 * b));
            }
    return out;
}

// Where one primitive sits in the merged buffers.
using PrimRef = GpuPrimRange;

// All primitives in one vertex and one index list; prims[mesh][primitive] says where each is.
struct MergedGeometry {
    std::vector<std::vector<PrimRef>> prims;
    std::vector<scene::Vertex> vertices;
    std::vector<uint32_t> indices;
};

// `posed_sources`: meshes appended again after the scene's own, in order (GpuDeformation: the
// ranges deformed instances draw, holding the rest vertices until posed).
MergedGeometry merge_geometry(const scene::Scene& s, const std::vector<uint32_t>& posed_sources = {}) {
    MergedGeometry g;
    g.prims.resize(s.meshes.size() + posed_sources.size());
    for (size_t m = 0; m < g.prims.size(); ++m)
        for (const auto& p : s.meshes[m < s.meshes.size() ? m : posed_sources[m - s.meshes.size()]].primitives) {
            g.prims[m].push_back({uint32_t(g.indices.size()), uint32_t(p.indices.size()), int32_t(g.vertices.size()), p.material});
            g.vertices.insert(g.vertices.end(), p.vertices.begin(), p.vertices.end());
            g.indices.insert(g.indices.end(), p.indices.begin(), p.indices.end());
        }
    return g;
}

// A buffer of `data`, at least `min_size` bytes (an empty list still binds).
template <class T>
std::unique_ptr<rhi::Buffer> upload_buffer(rhi::Device& device, const std::vector<T>& data, size_t min_size, uint32_t usage,
                                           std::string name) {
    auto b = device.create_buffer({.size = std::max(data.size() * sizeof(T), min_size), .usage = usage, .name = std::move(name)});
    if (!data.empty()) device.write_buffer(*b, 0, std::as_bytes(std::span(data)));
    return b;
}

// Images used as normal maps go to BC5 when asked and supported (only if no other slot
// samples the same image, since BC5 keeps two channels).
std::set<int> bc5_normal_images(const rhi::Device& device, const scene::Scene& s, const SceneOptions& options) {
    std::set<int> bc5_images;
    if (!options.bc5_normal_maps || !device.info().bc_compression) return bc5_images;
    for (const auto& m : s.materials)
        if (m.normal.valid()) bc5_images.insert(m.normal.image);
    for (const auto& m : s.materials) {
        for (const auto* t : {&m.base_color, &m.metallic_roughness, &m.occlusion, &m.emissive_tex})
            if (t->valid()) bc5_images.erase(t->image);
        for (const auto* t : ext_texture_refs(m.ext))  // the clearcoat normal is decoded as RGB
            if (t->valid()) bc5_images.erase(t->image);
    }
    return bc5_images;
}

std::vector<GPUMaterialData> gpu_materials(const std::vector<scene::Material>& mats, const std::set<int>& bc5_images) {
    std::vector<GPUMaterialData> gpu_mats;
    for (const auto& m : mats) {
        GPUMaterialData g{};
        g.base_color_factor = m.base_color_factor;
        g.emissive_factor = glm::vec4(m.emissive * m.emissive_strength, 0.0f);
        g.metallic_factor = m.metallic;
        g.roughness_factor = m.roughness;
        g.normal_scale = m.normal_scale;
        g.occlusion_strength = m.occlusion.valid() ? m.occlusion_strength : 0.0f;
        // MASK: the material's cutoff everywhere. BLEND: the shadow map alpha-tests it at
        // kBlendShadowCutoff (README, "Transparency"); nothing else reads it.
        g.alpha_cutoff = m.alpha_mode == scene::AlphaMode::Mask    ? m.alpha_cutoff
                         : m.alpha_mode == scene::AlphaMode::Blend ? kBlendShadowCutoff
                                                                   : 0.0f;
        g.flags = (m.double_sided ? kMaterialDoubleSided : 0u) | (m.alpha_mode == scene::AlphaMode::Mask ? kMaterialAlphaMask : 0u) |
                  (m.normal.valid() ? kMaterialHasNormalMap : 0u) |
                  (m.normal.valid() && bc5_images.count(m.normal.image) ? kMaterialNormalBc5 : 0u) |
                  (m.alpha_mode == scene::AlphaMode::Blend ? kMaterialAlphaBlend : 0u);
        g.base_color_tex = m.base_color.image;
        g.normal_tex = m.normal.image;
        g.metallic_roughness_tex = m.metallic_roughness.image;
        g.occlusion_emissive_tex = m.occlusion.image;
        gpu_mats.push_back(g);
    }
    return gpu_mats;
}

std::vector<GPUTextureTransforms> texture_transforms(const std::vector<scene::Material>& mats) {
    std::vector<GPUTextureTransforms> transforms;
    for (const auto& m : mats) {
        GPUTextureTransforms t{};
        const scene::TextureRef* refs[kMaterialTextureCount] = {&m.base_color, &m.normal, &m.metallic_roughness, &m.occlusion,
                                                                &m.emissive_tex};
        for (uint32_t i = 0; i < kMaterialTextureCount; ++i) {
            const glm::mat3 x = refs[i]->transform.matrix();
            t.rows[2 * i] = glm::vec4(x[0][0], x[1][0], x[2][0], refs[i]->texcoord == 1 ? 1.0f : 0.0f);
            t.rows[2 * i + 1] = glm::vec4(x[0][1], x[1][1], x[2][1], 0.0f);
        }
        transforms.push_back(t);
    }
    return transforms;
}

// One entry per (scene instance, primitive).
struct InstanceItem {
    int alpha, material;
    scene::Topology topology;
    bool mirrored;
    uint32_t mesh, prim;
    uint32_t instance;  // index into Scene::instances (its GPU record is made from it after sorting)
    uint32_t material_index;
    glm::vec3 center;  // world-space centre of the primitive's bounds (an affine map keeps it the centre)
    Bounds bounds;     // world-space box of the primitive's bounds
};

// What the loader charges to the memory budget for the buffers and lists made here
// (scene.h render_cost).
namespace rc = scene::render_cost;
static_assert(sizeof(GPUInstanceData) == rc::kInstanceRecord);
static_assert(sizeof(InstanceItem) + sizeof(uint32_t) + sizeof(GPUInstanceData) + 2 * sizeof(Bounds) <= rc::kInstanceCpu);
static_assert(sizeof(GPUMaterialData) + sizeof(GPUTextureTransforms) + sizeof(GPUMaterialExt) + sizeof(GPUExtTextureTransforms) ==
              rc::kMaterialRecords);
static_assert(kMaterialTextureCount + kMaterialExtTextureCount == rc::kMaterialTextureSlots);
static_assert(kMaxCascades == rc::kCascadeViews && kMaxPunctualShadowLayers == rc::kPunctualShadowLayers);
static_assert(kCullClusterSize == rc::kCullClusterSize);

// The world box of an object-space box under an affine map: the centre maps, the half extent
// grows by the absolute values of the linear part.
Bounds world_bounds(const glm::mat4& m, glm::vec3 lo, glm::vec3 hi) {
    const glm::vec3 c = glm::vec3(m * glm::vec4(0.5f * (lo + hi), 1.0f)), e = 0.5f * (hi - lo);
    glm::vec3 we(0.0f);
    for (int col = 0; col < 3; ++col) we += glm::abs(glm::vec3(m[col])) * e[col];
    return {c - we, c + we};
}

// How many (instance, primitive) records the scene can ever draw: hidden instances included
// (KHR_node_visibility, animated), so the instance buffer holds any pose of it.
size_t instance_capacity(const scene::Scene& s, const std::vector<std::vector<PrimRef>>& prims) {
    size_t n = 0;
    for (const auto& inst : s.instances)
        if (inst.mesh >= 0 && size_t(inst.mesh) < prims.size()) n += prims[size_t(inst.mesh)].size();
    return n;
}

// The visible instances sorted so that equal (alpha mode, material, topology, winding, primitive)
// are contiguous and draw as one instanced call; adds their triangles to `triangles`. A hidden
// instance (KHR_node_visibility) has no record: it is drawn nowhere, as if absent.
std::vector<InstanceItem> sorted_instances(const scene::Scene& s, const std::vector<std::vector<PrimRef>>& prims,
                                           const std::vector<scene::Material>& mats, uint64_t& triangles) {
    const uint32_t default_material = uint32_t(mats.size() - 1);
    std::vector<InstanceItem> items;
    items.reserve(s.instances.size());
    for (const auto& inst : s.instances) {
        if (inst.mesh < 0 || size_t(inst.mesh) >= prims.size() || !inst.visible) continue;
        for (uint32_t p = 0; p < prims[inst.mesh].size(); ++p) {
            const PrimRef& pr = prims[inst.mesh][p];
            // -1: no material (the default one). Past the list: refused (a named error, never read).
            if (pr.material >= 0 && size_t(pr.material) >= s.materials.size())
                throw rhi::Error(rhi::ErrorCode::Failed, "scene '" + s.name + "': mesh " + std::to_string(inst.mesh) + " primitive " +
                                                             std::to_string(p) + " has material " + std::to_string(pr.material) +
                                                             ", past the scene's " + std::to_string(s.materials.size()) + " materials");
            const uint32_t mat = pr.material >= 0 ? uint32_t(pr.material) : default_material;
            const bool mirrored = glm::determinant(glm::mat3(inst.world)) < 0.0f;  // as instance_data's det_sign
            const scene::Primitive& prim = s.meshes[inst.mesh].primitives[p];
            const glm::vec3 center = glm::vec3(inst.world * glm::vec4(0.5f * (prim.bounds_min + prim.bounds_max), 1.0f));
            items.push_back({int(mats[mat].alpha_mode), int(mat), prim.topology, mirrored, uint32_t(inst.mesh), p,
                             uint32_t(&inst - s.instances.data()), mat, center,
                             world_bounds(inst.world, prim.bounds_min, prim.bounds_max)});
            if (prim.topology == scene::Topology::Triangles) triangles += pr.index_count / 3;
        }
    }
    // Sorted through an index list: 10^6 items moved by a stable sort cost more than the rest
    // of the upload.
    std::vector<uint32_t> order(items.size());
    for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](uint32_t i, uint32_t j) {
        const InstanceItem &a = items[i], &b = items[j];
        return std::tie(a.alpha, a.material, a.topology, a.mirrored, a.mesh, a.prim) <
               std::tie(b.alpha, b.material, b.topology, b.mirrored, b.mesh, b.prim);
    });
    bool sorted = true;
    for (uint32_t i = 0; i < order.size() && sorted; ++i) sorted = order[i] == i;
    if (sorted) return items;
    std::vector<InstanceItem> out;
    out.reserve(items.size());
    for (uint32_t i : order) out.push_back(items[i]);
    return out;
}

// The GPU records of the sorted items, in instance-buffer order.
std::vector<GPUInstanceData> gpu_instances_of(const scene::Scene& s, const std::vector<InstanceItem>& items) {
    std::vector<GPUInstanceData> out;
    out.reserve(items.size());
    for (const InstanceItem& it : items) {
        const bool unlit = s.meshes[it.mesh].primitives[it.prim].unlit;  // a point or line without NORMAL
        out.push_back(instance_data(s.instances[it.instance].world, it.material_index, unlit ? kInstanceUnlit : 0u));
    }
    return out;
}

std::vector<Bounds> bounds_of(const std::vector<InstanceItem>& items) {
    std::vector<Bounds> b;
    b.reserve(items.size());
    for (const InstanceItem& it : items) b.push_back(it.bounds);
    return b;
}

// Batches of the sorted instances: a new batch where the material, topology or winding changes, a new
// draw where the primitive changes, else one more instance of the last draw. A BLEND or transmissive instance is
// always a draw of its own, so the transparent pass can order it (GpuScene::blend_order).
std::vector<DrawBatch> batch_instances(const std::vector<InstanceItem>& items, const std::vector<std::vector<PrimRef>>& prims,
                                       const std::vector<scene::Material>& mats) {
    std::vector<DrawBatch> batches;
    for (size_t i = 0; i < items.size(); ++i) {
        const InstanceItem& it = items[i];
        const PrimRef& pr = prims[it.mesh][it.prim];
        const bool same_batch = !batches.empty() && batches.back().material == uint32_t(it.material) &&
                                batches.back().topology == it.topology && batches.back().mirrored == it.mirrored;
        const bool transmission = (mats[it.material].ext.used & scene::MaterialExtensions::kTransmission) != 0u;
        if (!same_batch)
            batches.push_back({uint32_t(it.material),
                               it.topology,
                               mats[it.material].alpha_mode,
                               mats[it.material].double_sided,
                               it.mirrored,
                               {},
                               transmission});
        auto& draws = batches.back().draws;
        const bool same_prim =
            same_batch && i > 0 && items[i - 1].mesh == it.mesh && items[i - 1].prim == it.prim && !batches.back().sorted();
        if (same_prim)
            ++draws.back().instance_count;
        else
            draws.push_back({pr.index_count, pr.first_index, pr.vertex_offset, uint32_t(i), 1});
    }
    return batches;
}

// The BLEND and transmissive draws of the batches (each of one instance), with their instances' centres.
std::vector<BlendDraw> blend_draws_of(const std::vector<DrawBatch>& batches, const std::vector<InstanceItem>& items) {
    std::vector<BlendDraw> draws;
    for (uint32_t b = 0; b < batches.size(); ++b) {
        if (!batches[b].sorted()) continue;
        for (uint32_t k = 0; k < batches[b].draws.size(); ++k) draws.push_back({b, k, items[batches[b].draws[k].first_instance].center});
    }
    return draws;
}

}  // namespace

std::unique_ptr<rhi::Texture> GpuScene::upload_image(rhi::Device& device, const scene::Image& image, size_t index, bool bc5) {
    const uint32_t max_size = device.info().max_texture_size;
    if (image.width > max_size || image.height > max_size)
        throw rhi::Error(image.source + ": image " + std::to_string(index) + " is " + std::to_string(image.width) + "x" +
                         std::to_string(image.height) + ", larger than this device's largest texture (" + std::to_string(max_size) +
                         " per side); downscale it");
    const auto mips = scene::generate_mips(image, image.srgb());
    if (bc5 && !image.hdr) {
        rhi::TextureDesc d{.format = rhi::Format::BC5,
                           .width = image.width,
                           .height = image.height,
                           .mips = uint32_t(mips.size()),
                           .name = "image " + std::to_string(index) + " (" + image.source + ", BC5)"};
        auto tex = device.create_texture(d);
        for (uint32_t m = 0; m < mips.size(); ++m) {
            const auto blocks = encode_bc5(mips[m]);
            device.write_texture(*tex, m, 0, std::as_bytes(std::span(blocks)));
        }
        ++bc5_textures_;
        return tex;
    }
    rhi::TextureDesc d;
    d.format = image.hdr ? rhi::Format::RGBA32F : (image.srgb() ? rhi::Format::RGBA8_SRGB : rhi::Format::RGBA8);
    d.width = image.width;
    d.height = image.height;
    d.mips = uint32_t(mips.size());
    d.name = "image " + std::to_string(index) + " (" + image.source + ")";
    auto tex = device.create_texture(d);
    for (uint32_t m = 0; m < mips.size(); ++m) {
        const auto& level = mips[m];
        if (image.hdr)
            device.write_texture(*tex, m, 0, std::as_bytes(std::span(level.rgba32f)));
        else
            device.write_texture(*tex, m, 0, std::as_bytes(std::span(level.rgba8)));
    }
    return tex;
}

GpuScene::GpuScene(rhi::Device& device, const scene::Scene& s, const rhi::BindGroupLayout& material_layout, const SceneOptions& options) {
    // Skinned / morphed instances not yet deformed: their ranges follow the meshes (gpu_deformation.h).
    if (scene::has_deformations(s)) deform_ = std::make_unique<GpuDeformation>(s);
    const MergedGeometry geometry = merge_geometry(s, deform_ ? deform_->posed_sources() : std::vector<uint32_t>{});
    if (deform_) {
        std::vector<std::vector<int32_t>> first_vertex(geometry.prims.size());
        for (size_t m = 0; m < geometry.prims.size(); ++m)
            for (const PrimRef& p : geometry.prims[m]) first_vertex[m].push_back(p.vertex_offset);
        deform_->set_vertex_offsets(first_vertex);
        prims_ = geometry.prims;
    }
    // The skinning pass writes the posed ranges as storage.
    vertices_ =
        upload_buffer(device, geometry.vertices, 16, rhi::kBufferVertex | (deform_ ? rhi::kBufferStorage : 0u), s.name + " vertices");
    indices_ = upload_buffer(device, geometry.indices, 16, rhi::kBufferIndex, s.name + " indices");

    // Materials (index materials.size() is the default material for primitives without one).
    bc5_images_ = bc5_normal_images(device, s, options);
    const std::set<int>& bc5_images = bc5_images_;
    const std::vector<scene::Material> mats = materials_with_default(s);
    // Every texture index of every material names an image of the scene (both paths): refused
    // at load, never sampled or replaced.
    for (size_t i = 0; i < mats.size(); ++i) {
        const auto& m = mats[i];
        const std::pair<const scene::TextureRef*, const char*> refs[] = {{&m.base_color, "base colour"},
                                                                         {&m.normal, "normal"},
                                                                         {&m.metallic_roughness, "metallic-roughness"},
                                                                         {&m.occlusion, "occlusion"},
                                                                         {&m.emissive_tex, "emissive"}};
        const auto refuse = [&](int image, const std::string& what) {
            throw rhi::Error(rhi::ErrorCode::Failed, "scene '" + s.name + "': material " + std::to_string(i) + " '" + m.name +
                                                         "': " + what + " texture is image " + std::to_string(image) +
                                                         ", past the scene's " + std::to_string(s.images.size()) + " images");
        };
        for (const auto& [ref, what] : refs)
            if (ref->valid() && size_t(ref->image) >= s.images.size()) refuse(ref->image, what);
        // The extension textures it samples, likewise (on the bindless path they are array elements too).
        const auto ext_refs = ext_texture_refs(m.ext);
        const uint32_t ext_bits = ext_texture_bits(m.ext);
        for (uint32_t t = 0; t < kMaterialExtTextureCount; ++t)
            if ((ext_bits >> t) & 1u && ext_refs[t]->valid() && size_t(ext_refs[t]->image) >= s.images.size())
                refuse(ext_refs[t]->image, "extension (" + material_ext_texture_names(1u << t) + ")");
    }
    material_data_ = gpu_materials(mats, bc5_images);
    if (options.bindless) assign_bindless_slots(mats, material_data_, s.samplers.size());
    materials_ = upload_buffer(device, material_data_, 0, rhi::kBufferStorage, s.name + " materials");
    transform_data_ = texture_transforms(mats);
    transforms_ = upload_buffer(device, transform_data_, 0, rhi::kBufferStorage, s.name + " texture transforms");
    punctual_data_ = punctual_light_data(s);
    if (!punctual_data_.empty()) {
        punctual_ = upload_buffer(device, punctual_data_, 0, rhi::kBufferStorage, s.name + " punctual lights");
        punctual_count_ = uint32_t(punctual_data_.size());
    }
    for (const auto& m : mats) {
        material_ext_bits_.push_back(m.ext.used);
        material_ext_union_ |= m.ext.used;
        material_ext_tex_bits_.push_back(ext_texture_bits(m.ext));
        material_ext_tex_union_ |= material_ext_tex_bits_.back();
    }
    if (material_ext_union_ != 0) {
        material_ext_data_ = material_ext_buffer_data(mats, ext_texture_slots_);
        material_ext_ = upload_buffer(device, material_ext_data_, 0, rhi::kBufferStorage, s.name + " material extensions");
    }
    upload_textures(device, s, bc5_images, options.max_anisotropy);
    if (options.bindless)
        create_bindless_group(device, material_layout, s.name);
    else
        create_material_groups(device, mats, material_layout);
    create_ext_texture_groups(device, mats, s.name);

    const scene::Scene& layout = deform_ ? deform_->layout() : s;
    const std::vector<InstanceItem> items = sorted_instances(layout, geometry.prims, mats, triangles_);
    instance_count_ = items.size();
    instance_capacity_ = instance_capacity(layout, geometry.prims);
    vertex_count_ = geometry.vertices.size();
    batches_ = batch_instances(items, geometry.prims, mats);
    blend_draws_ = blend_draws_of(batches_, items);
    for (const DrawBatch& b : batches_) has_transmission_ = has_transmission_ || b.transmission;
    set_bounds(bounds_of(items));
    std::vector<GPUInstanceData> gpu_instances = gpu_instances_of(layout, items);
    gpu_instances.resize(instance_capacity_, instance_data(glm::mat4(1.0f), 0));  // room for hidden instances shown later
    instances_ = upload_buffer(device, gpu_instances, sizeof(GPUInstanceData), rhi::kBufferStorage, s.name + " instances");
}

void GpuScene::update_materials(rhi::Device& device, const scene::Scene& s, const std::vector<scene::Material>& mats) {
    std::vector<GPUMaterialData> data = gpu_materials(mats, bc5_images_);
    if (bindless_group_) {
        // The textures cannot change with a pose: the array indices stay as uploaded.
        for (size_t i = 0; i < data.size() && i < material_data_.size(); ++i) {
            data[i].base_color_tex = material_data_[i].base_color_tex;
            data[i].normal_tex = material_data_[i].normal_tex;
            data[i].metallic_roughness_tex = material_data_[i].metallic_roughness_tex;
            data[i].occlusion_emissive_tex = material_data_[i].occlusion_emissive_tex;
        }
    }
    if (data.size() != material_data_.size())
        throw rhi::Error("GpuScene::update_pose: '" + s.name + "' has " + std::to_string(data.size() - 1) +
                         " materials, the uploaded scene " + std::to_string(material_data_.size() - 1) + " (not a pose of the same scene)");
    if (std::memcmp(data.data(), material_data_.data(), data.size() * sizeof(GPUMaterialData)) != 0) {
        material_data_ = std::move(data);
        device.write_buffer(*materials_, 0, std::as_bytes(std::span(material_data_)));
    }
    // KHR_animation_pointer on a KHR_materials_* factor (the extension bits are the loaded ones:
    // an animated layer was turned on at load, so the variants and passes stay).
    if (material_ext_) {
        std::vector<std::byte> ext = material_ext_buffer_data(mats, ext_texture_slots_);  // the array elements stay
        if (ext.size() == material_ext_data_.size() && std::memcmp(ext.data(), material_ext_data_.data(), ext.size()) != 0) {
            material_ext_data_ = std::move(ext);
            device.write_buffer(*material_ext_, 0, std::span<const std::byte>(material_ext_data_));
        }
    }
    // KHR_animation_pointer on a KHR_texture_transform offset, rotation or scale.
    if (std::vector<GPUTextureTransforms> t = texture_transforms(mats);
        t.size() == transform_data_.size() && std::memcmp(t.data(), transform_data_.data(), t.size() * sizeof(t[0])) != 0) {
        transform_data_ = std::move(t);
        device.write_buffer(*transforms_, 0, std::as_bytes(std::span(transform_data_)));
    }
    if (ext_transforms_) {
        std::vector<GPUExtTextureTransforms> t = ext_texture_transforms(mats);
        if (t.size() == ext_transform_data_.size() && std::memcmp(t.data(), ext_transform_data_.data(), t.size() * sizeof(t[0])) != 0) {
            ext_transform_data_ = std::move(t);
            device.write_buffer(*ext_transforms_, 0, std::as_bytes(std::span(ext_transform_data_)));
        }
    }
}

void GpuScene::update_pose(rhi::Device& device, const scene::Scene& s) {
    const std::vector<scene::Material> mats = materials_with_default(s);
    update_materials(device, s, mats);
    if (deform_) {
        // The vertices stay: the skinning pass or pose_on_cpu poses them for the frame.
        deform_->pose(s);
        uint64_t triangles = 0;
        const std::vector<InstanceItem> items = sorted_instances(deform_->layout(), prims_, mats, triangles);
        instance_count_ = items.size();
        const std::vector<GPUInstanceData> gpu_instances = gpu_instances_of(deform_->layout(), items);
        if (!gpu_instances.empty()) device.write_buffer(*instances_, 0, std::as_bytes(std::span(gpu_instances)));
        batches_ = batch_instances(items, prims_, mats);
        blend_draws_ = blend_draws_of(batches_, items);
        ++pose_serial_;
        update_punctual_lights(device, s);
        return;
    }
    const MergedGeometry geometry = merge_geometry(s);
    uint64_t triangles = 0;
    const std::vector<InstanceItem> items = sorted_instances(s, geometry.prims, mats, triangles);
    const size_t capacity = instance_capacity(s, geometry.prims);
    if (geometry.vertices.size() != vertex_count_ || capacity != instance_capacity_)
        throw rhi::Error("GpuScene::update_pose: '" + s.name + "' has " + std::to_string(geometry.vertices.size()) + " vertices and " +
                         std::to_string(capacity) + " instance draws, the uploaded scene " + std::to_string(vertex_count_) + " and " +
                         std::to_string(instance_capacity_) + " (not a pose of the same scene)");
    instance_count_ = items.size();  // the visible ones (KHR_node_visibility)
    if (!geometry.vertices.empty()) device.write_buffer(*vertices_, 0, std::as_bytes(std::span(geometry.vertices)));
    const std::vector<GPUInstanceData> gpu_instances = gpu_instances_of(s, items);
    if (!gpu_instances.empty()) device.write_buffer(*instances_, 0, std::as_bytes(std::span(gpu_instances)));
    batches_ = batch_instances(items, geometry.prims, mats);  // a pose may mirror an instance
    blend_draws_ = blend_draws_of(batches_, items);           // and moves the centres
    set_bounds(bounds_of(items));
    update_punctual_lights(device, s);
}

void GpuScene::update_punctual_lights(rhi::Device& device, const scene::Scene& s) {
    // Lights on animated nodes move, and animation pointers change their colour, intensity,
    // range and cones; their shadow layers (cone.z) are the frame's to assign.
    std::vector<GPUPunctualLight> lights = punctual_light_data(s);
    if (lights.size() != punctual_data_.size())
        throw rhi::Error("GpuScene::update_pose: '" + s.name + "' has " + std::to_string(lights.size()) +
                         " punctual lights, the uploaded scene " + std::to_string(punctual_data_.size()) +
                         " (not a pose of the same scene)");
    for (size_t i = 0; i < lights.size(); ++i) lights[i].cone.z = punctual_data_[i].cone.z;
    if (!lights.empty() && std::memcmp(lights.data(), punctual_data_.data(), lights.size() * sizeof(GPUPunctualLight)) != 0) {
        punctual_data_ = std::move(lights);
        device.write_buffer(*punctual_, 0, std::as_bytes(std::span(punctual_data_)));
    }
}

// Deformed instances (skinned, morphed) have no bounds here: their posed extent is the GPU's
// to know, so a scene with them is never culled.
void GpuScene::set_bounds(std::vector<Bounds> bounds) {
    cluster_bounds_.clear();
    instance_bounds_.clear();
    if (deform_) return;
    instance_bounds_ = std::move(bounds);
    cluster_bounds_.reserve((instance_bounds_.size() + kCullClusterSize - 1) / kCullClusterSize);
    for (size_t i = 0; i < instance_bounds_.size(); i += kCullClusterSize) {
        Bounds b = instance_bounds_[i];
        for (size_t k = i + 1; k < std::min(instance_bounds_.size(), i + kCullClusterSize); ++k) {
            b.lo = glm::min(b.lo, instance_bounds_[k].lo);
            b.hi = glm::max(b.hi, instance_bounds_[k].hi);
        }
        cluster_bounds_.push_back(b);
    }
}

ViewDraws GpuScene::view_draws(const CullVolume* volume) const {
    ViewDraws out;
    out.batches.resize(batches_.size());
    const bool cull = volume && !instance_bounds_.empty();
    for (size_t b = 0; b < batches_.size(); ++b) {
        std::vector<DrawCall>& draws = out.batches[b];
        // The sample test holds for triangles only (culling.h); a batch's topology is one.
        const bool samples = batches_[b].topology == scene::Topology::Triangles && volume && volume->viewport.x > 0.0f;
        const auto dropped = [&](const Bounds& box) { return volume->outside(box) || (samples && volume->covers_no_sample(box)); };
        for (const DrawCall& d : batches_[b].draws) {
            if (!cull) {
                draws.push_back(d);
                out.instances += d.instance_count;
                continue;
            }
            // Runs of consecutive visible instances become one draw each, in instance order. A
            // gap of at most kCullMaxGap culled instances is drawn too (a culled instance adds
            // nothing to the image): fewer, longer draws where sub-pixel culling thins a run.
            const uint32_t end = d.first_instance + d.instance_count;
            const size_t first_draw = draws.size();
            uint32_t run = end;  // first instance of the open run (end: none open)
            const auto close = [&](uint32_t i) {
                if (run == end) return;
                if (draws.size() > first_draw && run - (draws.back().first_instance + draws.back().instance_count) <= kCullMaxGap) {
                    out.instances += i - (draws.back().first_instance + draws.back().instance_count);
                    draws.back().instance_count = i - draws.back().first_instance;
                } else {
                    draws.push_back({d.index_count, d.first_index, d.vertex_offset, run, i - run});
                    out.instances += i - run;
                }
                run = end;
            };
            for (uint32_t i = d.first_instance; i < end;) {
                const uint32_t c = i / kCullClusterSize, cluster_end = std::min(end, (c + 1) * kCullClusterSize);
                const Bounds& cb = cluster_bounds_[c];
                if (dropped(cb)) {
                    close(i);
                } else if (const bool in = volume->inside(cb); in && !samples) {
                    if (run == end) run = i;
                } else {
                    // Inside every plane: only the sample test is left per instance.
                    for (uint32_t k = i; k < cluster_end; ++k) {
                        if (in ? volume->covers_no_sample(instance_bounds_[k]) : dropped(instance_bounds_[k]))
                            close(k);
                        else if (run == end)
                            run = k;
                    }
                }
                i = cluster_end;
            }
            close(end);
        }
        out.draws += draws.size();
    }
    return out;
}

void GpuScene::pose_on_cpu(rhi::Device& device, const scene::Scene& posed) {
    const std::vector<scene::Vertex> v = deform_->cpu_vertices(posed);
    if (!v.empty()) device.write_buffer(*vertices_, uint64_t(deform_->posed_first()) * sizeof(scene::Vertex), std::as_bytes(std::span(v)));
}

// Textures and samplers (with the defaults a material without a texture or sampler uses).
void GpuScene::upload_textures(rhi::Device& device, const scene::Scene& s, const std::set<int>& bc5_images, float max_anisotropy) {
    for (size_t i = 0; i < s.images.size(); ++i) textures_.push_back(upload_image(device, s.images[i], i, bc5_images.count(int(i)) > 0));
    for (size_t i = 0; i < s.samplers.size(); ++i)
        samplers_.push_back(device.create_sampler(to_rhi(s.samplers[i], "sampler " + std::to_string(i), max_anisotropy)));
    default_sampler_ = device.create_sampler(to_rhi(scene::SamplerInfo{}, "default sampler", max_anisotropy));
    white_ = solid_texture(device, 255, 255, 255, "default white");
    flat_normal_ = solid_texture(device, 128, 128, 255, "default flat normal");
}

// A texture slot's entry: the image with its sampler, or the stand-in with the default sampler.
rhi::BindGroupEntry GpuScene::texture_entry(uint32_t binding, const scene::TextureRef& ref, const rhi::Texture& fallback) const {
    rhi::BindGroupEntry e{.binding = binding};
    e.texture = ref.valid() && size_t(ref.image) < textures_.size() ? textures_[ref.image].get() : &fallback;
    e.sampler =
        ref.valid() && ref.sampler >= 0 && size_t(ref.sampler) < samplers_.size() ? samplers_[ref.sampler].get() : default_sampler_.get();
    return e;
}

// Set 3 of forward_ext_tex.frag, only for the materials that sample an extension texture: the
// fifteen slots (stand-ins where unused: never sampled, the record's bits say so) and the
// transform buffer. Nothing is made when no material has one.
void GpuScene::create_ext_texture_groups(rhi::Device& device, const std::vector<scene::Material>& mats, const std::string& scene_name) {
    if (std::all_of(material_ext_tex_bits_.begin(), material_ext_tex_bits_.end(), [](uint32_t b) { return b == 0u; })) return;
    ext_transform_data_ = ext_texture_transforms(mats);
    ext_transforms_ = upload_buffer(device, ext_transform_data_, 0, rhi::kBufferStorage, scene_name + " extension texture transforms");
    if (bindless_group_) {
        // The textures are elements of the scene's array (assign_bindless_slots): one group of
        // the transforms serves every material.
        ext_texture_layout_ = device.create_bind_group_layout(material_ext_texture_layout_desc(true));
        ext_texture_bindless_group_ =
            device.create_bind_group({.layout = ext_texture_layout_.get(),
                                      .entries = {{.binding = kExtTextureTransformBinding, .buffer = ext_transforms_.get()}},
                                      .name = scene_name + " extension texture transforms (bindless)"});
        return;
    }
    ext_texture_layout_ = device.create_bind_group_layout(material_ext_texture_layout_desc());
    ext_texture_groups_.resize(mats.size());
    for (size_t i = 0; i < mats.size(); ++i) {
        if (material_ext_tex_bits_[i] == 0u) continue;
        const auto refs = ext_texture_refs(mats[i].ext);
        rhi::BindGroupDesc desc{.layout = ext_texture_layout_.get(),
                                .name = "material " + std::to_string(i) + " '" + mats[i].name + "' extension textures"};
        for (uint32_t t = 0; t < kMaterialExtTextureCount; ++t) {
            // A texture whose extension is off is not sampled: the stand-in takes its place.
            const bool used = (material_ext_tex_bits_[i] >> t) & 1u;
            desc.entries.push_back(
                texture_entry(t, used ? *refs[t] : scene::TextureRef{}, t == kExtTexClearcoatNormal ? *flat_normal_ : *white_));
        }
        desc.entries.push_back({.binding = kExtTextureTransformBinding, .buffer = ext_transforms_.get()});
        ext_texture_groups_[i] = device.create_bind_group(desc);
    }
}

// The bindless path: element 0 of the array is the white stand-in, element 1 the flat normal
// (both with the default sampler), then each distinct (image, sampler) pair of the materials in
// first-use order. Each material's indices name its five elements: the same textures and
// samplers its group would bind (texture_entry), so the image is the same.
void GpuScene::assign_bindless_slots(const std::vector<scene::Material>& mats, std::vector<GPUMaterialData>& data, size_t sampler_count) {
    bindless_slots_ = {{-1, -1}, {-2, -1}};
    std::map<std::pair<int, int>, int> index;
    const auto slot = [&](const scene::TextureRef& ref, int fallback) {
        if (!ref.valid()) return fallback;
        const int sampler = ref.sampler >= 0 && size_t(ref.sampler) < sampler_count ? ref.sampler : -1;
        auto [it, added] = index.try_emplace({ref.image, sampler}, int(bindless_slots_.size()));
        if (added) bindless_slots_.push_back({ref.image, sampler});
        return it->second;
    };
    ext_texture_slots_.assign(mats.size(), GPUExtTextureSlots{});
    for (size_t i = 0; i < mats.size(); ++i) {
        const auto& m = mats[i];
        data[i].base_color_tex = slot(m.base_color, 0);
        data[i].normal_tex = slot(m.normal, 1);
        data[i].metallic_roughness_tex = slot(m.metallic_roughness, 0);
        data[i].occlusion_emissive_tex = slot(m.occlusion, 0) | (slot(m.emissive_tex, 0) << 16);
        // The extension textures it samples (create_ext_texture_groups' entries: a slot whose
        // extension is off is never sampled and names the stand-in), 16 bits each.
        const auto refs = ext_texture_refs(m.ext);
        const uint32_t bits = ext_texture_bits(m.ext);
        for (uint32_t t = 0; t < kMaterialExtTextureCount; ++t) {
            const int fallback = t == kExtTexClearcoatNormal ? 1 : 0;
            const uint32_t e = uint32_t((bits >> t) & 1u ? slot(*refs[t], fallback) : fallback);
            ext_texture_slots_[i][t >> 3][(t >> 1) & 3] |= e << (16 * (t & 1));
        }
    }
}

void GpuScene::create_bindless_group(rhi::Device& device, const rhi::BindGroupLayout& layout, const std::string& scene_name) {
    const uint32_t capacity = layout.desc().entries.empty() ? 0u : layout.desc().entries[0].array_count;
    // The last index must also fit the 16 bits occlusion and emissive share.
    if (bindless_slots_.size() > std::min<size_t>(capacity, 0xffff))
        throw rhi::Error(rhi::ErrorCode::Unsupported,
                         "scene '" + scene_name + "': " + std::to_string(bindless_slots_.size()) +
                             " distinct material textures (image and sampler pairs, with the two stand-ins) and the bindless texture array "
                             "holds " +
                             std::to_string(capacity) +
                             " on this device (DeviceInfo::max_bindless_textures); render it with --binding groups",
                         "bindless texture array size");
    rhi::BindGroupDesc desc{.layout = &layout, .name = scene_name + " material textures (bindless)"};
    for (uint32_t e = 0; e < bindless_slots_.size(); ++e) {
        const auto [image, sampler] = bindless_slots_[e];
        desc.entries.push_back({.binding = 0,
                                .texture = image == -1   ? white_.get()
                                           : image == -2 ? flat_normal_.get()
                                                         : textures_[image].get(),
                                .sampler = sampler >= 0 ? samplers_[sampler].get() : default_sampler_.get(),
                                .array_element = e});
    }
    bindless_group_ = device.create_bind_group(desc);
}

// One bind group per material (set 1): its five textures, each with its sampler.
void GpuScene::create_material_groups(rhi::Device& device, const std::vector<scene::Material>& mats, const rhi::BindGroupLayout& layout) {
    const auto entry = [&](uint32_t binding, const scene::TextureRef& ref, const rhi::Texture& fallback) {
        return texture_entry(binding, ref, fallback);
    };
    for (size_t i = 0; i < mats.size(); ++i) {
        const auto& m = mats[i];
        material_groups_.push_back(device.create_bind_group(
            {.layout = &layout,
             .entries = {entry(0, m.base_color, *white_), entry(1, m.normal, *flat_normal_), entry(2, m.metallic_roughness, *white_),
                         entry(3, m.occlusion, *white_), entry(4, m.emissive_tex, *white_)},
             .name = "material " + std::to_string(i) + " '" + m.name + "'"}));
    }
}

std::vector<scene::Material> materials_with_default(const scene::Scene& s) {
    std::vector<scene::Material> mats = s.materials;
    mats.push_back(scene::Material{.name = "default", .metallic = 0.0f, .roughness = 0.5f});
    return mats;
}

std::vector<GPUPunctualLight> punctual_light_data(const scene::Scene& scene) {
    std::vector<GPUPunctualLight> out;
    out.reserve(scene.punctual_lights.size());
    for (const auto& l : scene.punctual_lights) {
        GPUPunctualLight g{};
        const bool spot = l.type == scene::PunctualLightType::Spot;
        g.position_range = glm::vec4(l.position, std::max(l.range, 0.0f));
        const float len = glm::length(l.direction);
        g.direction_type = glm::vec4(len > 0.0f ? l.direction / len : glm::vec3(0, 0, -1), spot ? 1.0f : 0.0f);
        // A light of a hidden node (KHR_node_visibility, animated) lights nothing.
        g.color_intensity = glm::vec4(l.color, l.visible ? std::max(l.intensity, 0.0f) : 0.0f);
        // KHR_lights_punctual "Spot": scale = 1 / max(0.001, cos(inner) - cos(outer)),
        // offset = -cos(outer) * scale; a point light never reads them.
        const float cos_outer = std::cos(l.outer_cone), cos_inner = std::cos(l.inner_cone);
        const float scale = 1.0f / std::max(0.001f, cos_inner - cos_outer);
        // w: tan of the half angle its shadow layers cover (before the PCF margin): the forward
        // pass's texel footprint per unit distance.
        g.cone = spot ? glm::vec4(scale, -cos_outer * scale, -1.0f, std::tan(std::clamp(l.outer_cone, 1e-3f, 1.5f)))
                      : glm::vec4(0.0f, 1.0f, -1.0f, 1.0f);
        out.push_back(g);
    }
    return out;
}

void GpuScene::set_punctual_shadow_layers(rhi::Device& device, const std::vector<float>& layers) {
    bool changed = false;
    for (size_t i = 0; i < punctual_data_.size() && i < layers.size(); ++i)
        if (punctual_data_[i].cone.z != layers[i]) {
            punctual_data_[i].cone.z = layers[i];
            changed = true;
        }
    if (changed) device.write_buffer(*punctual_, 0, std::as_bytes(std::span(punctual_data_)));
}

GPUInstanceData instance_data(const glm::mat4& world, uint32_t material, uint32_t flags) {
    const glm::mat3 m3(world);
    const glm::mat3 nm = glm::inverseTranspose(m3);
    GPUInstanceData d{};
    d.model = world;
    for (int c = 0; c < 3; ++c) d.normal_matrix.cols[c] = glm::vec4(nm[c], 0.0f);
    d.material_index = material;
    d.det_sign = glm::determinant(m3) < 0.0f ? -1.0f : 1.0f;
    d.flags = flags;
    return d;
}

std::vector<BlendDraw> GpuScene::blend_order(const glm::mat4& view) const {
    // View-space z is negative in front of the camera: the smallest z is the farthest. A stable
    // sort keeps the scene's order between equal depths, so the order never flickers.
    std::vector<std::pair<float, uint32_t>> keyed;
    keyed.reserve(blend_draws_.size());
    for (uint32_t i = 0; i < blend_draws_.size(); ++i) keyed.push_back({(view * glm::vec4(blend_draws_[i].center, 1.0f)).z, i});
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<BlendDraw> order;
    order.reserve(keyed.size());
    for (const auto& [z, i] : keyed) order.push_back(blend_draws_[i]);
    return order;
}

bool GpuScene::has(scene::AlphaMode mode) const {
    return std::any_of(batches_.begin(), batches_.end(), [&](const DrawBatch& b) { return b.alpha == mode; });
}

}  // namespace hm::renderer
