#include "hm/renderer/gpu_deformation.h"

#include "hm/scene/bounds.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <map>

namespace hm::renderer {
namespace {

// A mesh reduced to what batching reads: its primitives' bounds, materials and topologies.
scene::Mesh stub_mesh(const scene::Mesh& m, const std::string& name) {
    scene::Mesh out;
    out.name = name;
    for (const scene::Primitive& p : m.primitives) {
        scene::Primitive q;
        q.material = p.material;
        q.topology = p.topology;
        q.unlit = p.unlit;
        q.bounds_min = p.bounds_min;
        q.bounds_max = p.bounds_max;
        out.primitives.push_back(std::move(q));
    }
    return out;
}

template <class T>
std::unique_ptr<rhi::Buffer> storage_buffer(rhi::Device& device, const std::vector<T>& data, const std::string& name) {
    auto b = device.create_buffer({.size = std::max<uint64_t>(data.size() * sizeof(T), 16), .usage = rhi::kBufferStorage, .name = name});
    if (!data.empty()) device.write_buffer(*b, 0, std::as_bytes(std::span(data)));
    return b;
}

}  // namespace

GpuDeformation::GpuDeformation(const scene::Scene& s) : name_(s.name) {
    layout_.name = s.name;
    layout_.materials = s.materials;
    for (const scene::Mesh& m : s.meshes) layout_.meshes.push_back(stub_mesh(m, m.name));
    posed_mesh_of_.assign(s.instances.size(), -1);
    weight_offset_.assign(s.instances.size(), 0);
    weight_targets_.assign(s.instances.size(), 0);
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> source_of;
    for (uint32_t i = 0; i < s.instances.size(); ++i) {
        scene::Instance li = s.instances[i];
        if (scene::is_deformed(s, li)) {
            const scene::Mesh& src = s.meshes[size_t(li.mesh)];
            const uint32_t posed = uint32_t(layout_.meshes.size());
            layout_.meshes.push_back(stub_mesh(src, src.name + " (posed)"));
            posed_sources_.push_back(uint32_t(li.mesh));
            posed_mesh_of_[i] = int(posed);
            weight_offset_[i] = weight_count_;
            uint32_t targets = 0;
            for (uint32_t p = 0; p < src.primitives.size(); ++p) {
                const scene::Primitive& prim = src.primitives[p];
                const auto key = std::make_pair(uint32_t(li.mesh), p);
                auto it = source_of.find(key);
                if (it == source_of.end()) {
                    Source so;
                    so.mesh = key.first;
                    so.primitive = p;
                    so.influences = prim.joints0.empty() ? 0u : prim.joints1.empty() ? 4u : 8u;
                    so.target_count = uint32_t(prim.targets.size());
                    so.bounds = scene::deform_bounds_data(prim);
                    it = source_of.emplace(key, uint32_t(sources_.size())).first;
                    sources_.push_back(std::move(so));
                }
                targets = std::max(targets, uint32_t(prim.targets.size()));
                jobs_.push_back({i, uint32_t(li.mesh), p, posed, 0, 0, uint32_t(prim.vertices.size()), it->second});
            }
            weight_targets_[i] = targets;
            weight_count_ += targets;
            li.mesh = int(posed);
            if (li.skin >= 0) li.world = glm::mat4(1.0f);
        }
        layout_.instances.push_back(li);
    }
    for (const scene::Skin& skin : s.skins) {
        joint_offset_.push_back(joint_count_);
        joint_count_ += uint32_t(skin.joints.size());
    }
    pose(s);
}

void GpuDeformation::set_vertex_offsets(const std::vector<std::vector<int32_t>>& first_vertex) {
    posed_first_ = std::numeric_limits<uint32_t>::max();
    posed_count_ = 0;
    for (Job& j : jobs_) {
        j.src_vertex = uint32_t(first_vertex[j.mesh][j.primitive]);
        j.dst_vertex = uint32_t(first_vertex[j.posed_mesh][j.primitive]);
        posed_first_ = std::min(posed_first_, j.dst_vertex);
        posed_count_ += j.vertex_count;
    }
    if (jobs_.empty()) posed_first_ = 0;
}

void GpuDeformation::pose(const scene::Scene& posed) {
    const size_t source_meshes = layout_.meshes.size() - posed_sources_.size();
    bool same = posed.instances.size() == layout_.instances.size() && posed.meshes.size() == source_meshes;
    for (size_t i = 0; same && i < posed.instances.size(); ++i) {
        const scene::Instance& inst = posed.instances[i];
        const bool deformed = posed_mesh_of_[i] >= 0;
        same = deformed
                   ? scene::is_deformed(posed, inst) && posed_sources_[size_t(posed_mesh_of_[i]) - source_meshes] == uint32_t(inst.mesh)
                   : inst.mesh == layout_.instances[i].mesh && !scene::is_deformed(posed, inst);
    }
    if (!same)
        throw rhi::Error("GpuScene::update_pose: '" + posed.name + "' has " + std::to_string(posed.meshes.size()) + " meshes and " +
                         std::to_string(posed.instances.size()) + " instances, not a pose of the same scene as the uploaded '" + name_ +
                         "' (" + std::to_string(source_meshes) + " meshes, " + std::to_string(layout_.instances.size()) +
                         " instances; pose it with scene::evaluate, without deform_instances)");
    for (size_t i = 0; i < posed.instances.size(); ++i) {
        layout_.instances[i].world = posed_mesh_of_[i] >= 0 && posed.instances[i].skin >= 0 ? glm::mat4(1.0f) : posed.instances[i].world;
        layout_.instances[i].visible = posed.instances[i].visible;  // KHR_node_visibility, animated
    }
    for (const Job& j : jobs_) {
        const scene::Instance& inst = posed.instances[j.instance];
        const scene::Skin* skin = inst.skin >= 0 ? &posed.skins[size_t(inst.skin)] : nullptr;
        scene::Primitive& stub = layout_.meshes[j.posed_mesh].primitives[j.primitive];
        scene::posed_bounds(sources_[j.source].bounds, inst.weights, skin, stub.bounds_min, stub.bounds_max);
    }
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
    bool any = false;
    for (const scene::Instance& inst : layout_.instances) {
        if (inst.mesh < 0 || !inst.visible) continue;
        for (const scene::Primitive& p : layout_.meshes[size_t(inst.mesh)].primitives) {
            scene::grow_by_box(inst.world, p.bounds_min, p.bounds_max, lo, hi);
            any = true;
        }
    }
    layout_.bounds_min = any ? lo : glm::vec3(0.0f);
    layout_.bounds_max = any ? hi : glm::vec3(0.0f);
}

std::vector<scene::Vertex> GpuDeformation::cpu_vertices(const scene::Scene& posed) const {
    std::vector<scene::Vertex> out(posed_count_);
    for (const Job& j : jobs_) {
        const std::vector<scene::Vertex> v =
            scene::deformed_vertices(posed, posed.instances[j.instance], posed.meshes[j.mesh].primitives[j.primitive]);
        std::copy(v.begin(), v.end(), out.begin() + (j.dst_vertex - posed_first_));
    }
    return out;
}

void GpuDeformation::create_gpu_buffers(rhi::Device& device, const scene::Scene& rest) {
    std::vector<uint32_t> influences;
    std::vector<float> deltas;
    for (Source& so : sources_) {
        const scene::Primitive& p = rest.meshes[so.mesh].primitives[so.primitive];
        so.influence_offset = uint32_t(influences.size() / kSkinInfluenceWords);
        for (size_t v = 0; so.influences > 0 && v < p.vertices.size(); ++v) {
            uint32_t words[kSkinInfluenceWords] = {};
            for (int k = 0; k < 4; ++k) {
                const bool second = so.influences == 8;
                const uint32_t j0 = p.joints0[v][k], j1 = second ? p.joints1[v][k] : 0u;
                const float w0 = p.weights0[v][k], w1 = second ? p.weights1[v][k] : 0.0f;
                // Influence k is joints0[k] for k < 4, joints1[k - 4] after (the CPU path's order).
                words[k / 2] |= j0 << (16 * (k % 2));
                words[2 + k / 2] |= j1 << (16 * (k % 2));
                std::memcpy(&words[4 + k], &w0, 4);
                std::memcpy(&words[8 + k], &w1, 4);
            }
            influences.insert(influences.end(), words, words + kSkinInfluenceWords);
        }
        so.target_offset = uint32_t(deltas.size());
        for (const scene::MorphTarget& t : p.targets)
            for (size_t v = 0; v < p.vertices.size(); ++v) {
                const glm::vec3 d[3] = {t.position.empty() ? glm::vec3(0.0f) : t.position[v],
                                        t.normal.empty() ? glm::vec3(0.0f) : t.normal[v],
                                        t.tangent.empty() ? glm::vec3(0.0f) : t.tangent[v]};
                for (const glm::vec3& x : d) deltas.insert(deltas.end(), {x.x, x.y, x.z});
            }
    }
    std::vector<GPUSkinJob> jobs;
    std::vector<glm::uvec2> groups;
    for (const Job& j : jobs_) {
        const Source& so = sources_[j.source];
        const scene::Instance& inst = rest.instances[j.instance];
        GPUSkinJob g{};
        g.vertex_count = j.vertex_count;
        g.src_vertex = j.src_vertex;
        g.dst_vertex = j.dst_vertex;
        g.influence_offset = so.influence_offset;
        g.influences = inst.skin >= 0 && !rest.skins[size_t(inst.skin)].joints.empty() ? so.influences : 0u;
        g.joint_offset = inst.skin >= 0 ? joint_offset_[size_t(inst.skin)] : 0u;
        g.target_offset = so.target_offset;
        g.target_count = so.target_count;
        g.weight_offset = weight_offset_[j.instance];
        for (uint32_t v = 0; v < j.vertex_count; v += kSkinGroupSize) groups.push_back({uint32_t(jobs.size()), v});
        jobs.push_back(g);
    }
    group_count_ = uint32_t(groups.size());
    jobs_buffer_ = storage_buffer(device, jobs, name_ + " skinning jobs");
    groups_ = storage_buffer(device, groups, name_ + " skinning groups");
    influences_ = storage_buffer(device, influences, name_ + " skin influences");
    deltas_ = storage_buffer(device, deltas, name_ + " morph deltas");
    joints_ = device.create_buffer({.size = std::max<uint64_t>(uint64_t(joint_count_) * sizeof(glm::mat4), 64),
                                    .usage = rhi::kBufferStorage,
                                    .memory = rhi::Memory::Upload,
                                    .name = name_ + " joint matrices"});
    weights_ = device.create_buffer({.size = std::max<uint64_t>(uint64_t(weight_count_) * sizeof(float), 16),
                                     .usage = rhi::kBufferStorage,
                                     .memory = rhi::Memory::Upload,
                                     .name = name_ + " morph weights"});
}

void GpuDeformation::upload_pose(rhi::Device& device, const scene::Scene& posed) {
    if (joint_count_ > 0) {
        std::vector<glm::mat4> joints(joint_count_, glm::mat4(1.0f));
        for (size_t k = 0; k < posed.skins.size() && k < joint_offset_.size(); ++k) {
            const auto& m = posed.skins[k].joint_matrices;
            std::copy_n(m.begin(), std::min(m.size(), posed.skins[k].joints.size()), joints.begin() + joint_offset_[k]);
        }
        device.write_buffer(*joints_, 0, std::as_bytes(std::span(joints)));
    }
    if (weight_count_ > 0) {
        std::vector<float> weights(weight_count_, 0.0f);
        for (size_t i = 0; i < posed.instances.size(); ++i) {
            if (posed_mesh_of_[i] < 0) continue;
            const auto& w = posed.instances[i].weights;
            for (size_t t = 0; t < w.size() && t < weight_targets_[i]; ++t) weights[weight_offset_[i] + t] = w[t];
        }
        device.write_buffer(*weights_, 0, std::as_bytes(std::span(weights)));
    }
}

const rhi::BindGroup& GpuDeformation::bind_group(rhi::Device& device, const rhi::BindGroupLayout& layout,
                                                 const rhi::Buffer& vertices) const {
    if (!group_)
        group_ = device.create_bind_group({.layout = &layout,
                                           .entries = {{.binding = 0, .buffer = &vertices},
                                                       {.binding = 1, .buffer = jobs_buffer_.get()},
                                                       {.binding = 2, .buffer = influences_.get()},
                                                       {.binding = 3, .buffer = deltas_.get()},
                                                       {.binding = 4, .buffer = joints_.get()},
                                                       {.binding = 5, .buffer = weights_.get()},
                                                       {.binding = 6, .buffer = groups_.get()}},
                                           .name = name_ + " skinning"});
    return *group_;
}

uint64_t GpuDeformation::gpu_bytes() const {
    uint64_t n = 0;
    for (const auto* b : {jobs_buffer_.get(), influences_.get(), deltas_.get(), joints_.get(), weights_.get(), groups_.get()})
        if (b) n += b->desc().size;
    return n;
}

}  // namespace hm::renderer
