// Animation sampling, hierarchy posing and CPU deformation (animation.h).
#include "hm/scene/animation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "hm/scene/bounds.h"
#include "hm/scene/geometry.h"
#include "material_fields.h"

namespace hm::scene {
namespace {

// glTF's slerp (spec appendix: shortest arc, linear when the two are nearly equal).
glm::quat slerp(glm::quat a, glm::quat b, float s) {
    float d = glm::dot(a, b);
    if (d < 0.0f) {
        b = -b;
        d = -d;
    }
    if (d > 0.9995f) return glm::normalize(a * (1.0f - s) + b * s);
    const float angle = std::acos(d);
    return (a * std::sin((1.0f - s) * angle) + b * std::sin(s * angle)) / std::sin(angle);
}

glm::quat to_quat(const std::vector<float>& v) { return glm::quat(v[3], v[0], v[1], v[2]); }  // glTF stores x, y, z, w

}  // namespace

glm::mat4 without_scale(glm::mat4 m) {
    for (int c = 0; c < 3; ++c) {
        const float len = glm::length(glm::vec3(m[c]));
        if (len > 0.0f) m[c] /= len;
    }
    return m;
}

glm::vec3 light_direction(const glm::mat4& world) { return glm::normalize(glm::mat3(world) * glm::vec3(0.0f, 0.0f, -1.0f)); }

glm::mat4 trs_matrix(const glm::vec3& translation, const glm::quat& rotation, const glm::vec3& scale) {
    return glm::translate(glm::mat4(1.0f), translation) * glm::mat4_cast(rotation) * glm::scale(glm::mat4(1.0f), scale);
}

glm::mat4 local_matrix(const Node& node) { return node.has_matrix ? node.matrix : trs_matrix(node.translation, node.rotation, node.scale); }

std::vector<float> sample(const AnimationSampler& s, float time, bool quaternion) {
    const size_t n = s.input.size();
    const size_t c = size_t(s.components);
    const bool cubic = s.interpolation == Interpolation::CubicSpline;
    // Key k's value starts at value(k); a CUBICSPLINE key is (in-tangent, value, out-tangent).
    auto at = [&](size_t key, size_t part) { return s.output.data() + (cubic ? (key * 3 + part) * c : key * c); };
    auto value = [&](size_t key) { return std::vector<float>(at(key, 1), at(key, 1) + c); };
    if (n == 0) return std::vector<float>(c, 0.0f);
    if (time <= s.input.front()) return value(0);
    if (time >= s.input.back()) return value(n - 1);
    // The interval [input[k], input[k + 1]) holding time.
    const size_t k = size_t(std::upper_bound(s.input.begin(), s.input.end(), time) - s.input.begin()) - 1;
    const float dt = s.input[k + 1] - s.input[k];
    const float u = (time - s.input[k]) / dt;
    std::vector<float> out(c);
    switch (s.interpolation) {
        case Interpolation::Step: return value(k);
        case Interpolation::Linear:
            if (quaternion) {
                const glm::quat q = slerp(to_quat(value(k)), to_quat(value(k + 1)), u);
                return {q.x, q.y, q.z, q.w};
            }
            for (size_t i = 0; i < c; ++i) out[i] = at(k, 1)[i] * (1.0f - u) + at(k + 1, 1)[i] * u;
            return out;
        case Interpolation::CubicSpline: {
            const float u2 = u * u, u3 = u2 * u;
            const float h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
            for (size_t i = 0; i < c; ++i) {
                out[i] = h00 * at(k, 1)[i] + h10 * dt * at(k, 2)[i] + h01 * at(k + 1, 1)[i] + h11 * dt * at(k + 1, 0)[i];
            }
            if (quaternion) {
                const glm::quat q = glm::normalize(to_quat(out));
                return {q.x, q.y, q.z, q.w};
            }
            return out;
        }
    }
    return out;
}

void write_property(Scene& scene, const PointerTarget& p, const float* v) {
    const size_t i = size_t(p.index);
    switch (p.property) {
        case PointerProperty::MaterialBaseColorFactor: scene.materials[i].base_color_factor = {v[0], v[1], v[2], v[3]}; return;
        case PointerProperty::MaterialMetallicFactor: scene.materials[i].metallic = v[0]; return;
        case PointerProperty::MaterialRoughnessFactor: scene.materials[i].roughness = v[0]; return;
        case PointerProperty::MaterialEmissiveFactor: scene.materials[i].emissive = {v[0], v[1], v[2]}; return;
        case PointerProperty::MaterialEmissiveStrength: scene.materials[i].emissive_strength = v[0]; return;
        case PointerProperty::MaterialAlphaCutoff: scene.materials[i].alpha_cutoff = v[0]; return;
        case PointerProperty::MaterialNormalScale: scene.materials[i].normal_scale = v[0]; return;
        case PointerProperty::MaterialOcclusionStrength: scene.materials[i].occlusion_strength = v[0]; return;
        case PointerProperty::MaterialExtension: {
            const detail::MaterialExtField& row = detail::kMaterialExtFields[size_t(p.field)];
            float* out = row.value(scene.materials[i].ext);
            for (int c = 0; c < row.components; ++c) out[c] = v[c];
            return;
        }
        case PointerProperty::MaterialTextureTransform: {
            TextureTransform& x = detail::kMaterialTextureFields[size_t(p.field / 3)].ref(scene.materials[i])->transform;
            if (p.field % 3 == detail::kTransformOffset)
                x.offset = {v[0], v[1]};
            else if (p.field % 3 == detail::kTransformScale)
                x.scale = {v[0], v[1]};
            else
                x.rotation = v[0];
            return;
        }
        case PointerProperty::LightColor:
        case PointerProperty::LightIntensity:
            // Every node that places the light carries a copy of it.
            for (DirectionalLight& l : scene.directional_lights) {
                if (l.gltf_light != p.index) continue;
                if (p.property == PointerProperty::LightColor)
                    l.color = {v[0], v[1], v[2]};
                else
                    l.intensity = v[0];
            }
            [[fallthrough]];
        case PointerProperty::LightRange:
        case PointerProperty::LightSpotInnerConeAngle:
        case PointerProperty::LightSpotOuterConeAngle:
            for (PunctualLight& l : scene.punctual_lights) {
                if (l.gltf_light != p.index) continue;
                switch (p.property) {
                    case PointerProperty::LightColor: l.color = {v[0], v[1], v[2]}; break;
                    case PointerProperty::LightIntensity: l.intensity = v[0]; break;
                    case PointerProperty::LightRange: l.range = v[0]; break;
                    case PointerProperty::LightSpotInnerConeAngle: l.inner_cone = v[0]; break;
                    default: l.outer_cone = v[0]; break;
                }
            }
            return;
        default: break;
    }
    for (Camera& c : scene.cameras) {
        if (c.gltf_camera != p.index) continue;
        switch (p.property) {
            case PointerProperty::CameraYfov: c.yfov = v[0]; break;
            case PointerProperty::CameraAspectRatio: c.aspect = v[0]; break;
            case PointerProperty::CameraZnear: c.znear = v[0]; break;
            case PointerProperty::CameraZfar: c.zfar = v[0]; break;
            case PointerProperty::CameraXmag: c.xmag = v[0]; break;
            case PointerProperty::CameraYmag: c.ymag = v[0]; break;
            default: break;
        }
    }
}

void evaluate(Scene& scene, int animation, float time) {
    if (animation < -1 || animation >= int(scene.animations.size())) {
        throw std::out_of_range("animation " + std::to_string(animation) + " does not exist (the scene has " +
                                std::to_string(scene.animations.size()) + " animations; -1 is the rest pose)");
    }
    const size_t count = scene.nodes.size();
    std::vector<glm::vec3> t(count), s(count);
    std::vector<glm::quat> r(count);
    std::vector<std::vector<float>> weights(count);
    std::vector<bool> animated(count, false);
    std::vector<char> shown(count);  // KHR_node_visibility: the node's own visible of this pose
    for (size_t i = 0; i < count; ++i) {
        shown[i] = scene.nodes[i].visible;
        t[i] = scene.nodes[i].translation;
        r[i] = scene.nodes[i].rotation;
        s[i] = scene.nodes[i].scale;
        weights[i] = scene.nodes[i].weights;
    }
    // KHR_animation_pointer: every animated property starts from its loaded value, so a pose
    // never keeps what another animation (or time) wrote.
    for (const Animation& a : scene.animations)
        for (const AnimationChannel& ch : a.channels)
            if (ch.path == AnimationPath::Pointer) write_property(scene, ch.pointer, ch.pointer.rest.data());
    if (animation >= 0) {
        const Animation& a = scene.animations[size_t(animation)];
        for (const AnimationChannel& ch : a.channels) {
            const AnimationSampler& sm = a.samplers[size_t(ch.sampler)];
            const std::vector<float> v = sample(sm, time, ch.path == AnimationPath::Rotation);
            if (ch.path == AnimationPath::Pointer) {
                write_property(scene, ch.pointer, v.data());
                continue;
            }
            const size_t n = size_t(ch.node);
            if (ch.path == AnimationPath::Visibility) {
                shown[n] = v[0] != 0.0f;
                continue;
            }
            animated[n] = true;
            switch (ch.path) {
                case AnimationPath::Translation: t[n] = {v[0], v[1], v[2]}; break;
                case AnimationPath::Rotation: r[n] = glm::normalize(to_quat(v)); break;
                case AnimationPath::Scale: s[n] = {v[0], v[1], v[2]}; break;
                case AnimationPath::Weights: weights[n] = v; break;
                case AnimationPath::Pointer:
                case AnimationPath::Visibility: break;
            }
        }
    }
    // Parents before children: the loader guarantees the nodes form trees (no cycles).
    std::vector<int> stack;
    for (size_t i = 0; i < count; ++i) {
        if (scene.nodes[i].parent == -1) stack.push_back(int(i));
    }
    while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        Node& node = scene.nodes[size_t(i)];
        const glm::mat4 local =
            node.has_matrix && !animated[size_t(i)] ? node.matrix : trs_matrix(t[size_t(i)], r[size_t(i)], s[size_t(i)]);
        node.world = node.parent == -1 ? local : scene.nodes[size_t(node.parent)].world * local;
        // The text: a node is visible only if it and all its ancestors are.
        if (node.parent != -1) shown[size_t(i)] = shown[size_t(i)] && shown[size_t(node.parent)];
        for (int c : node.children) stack.push_back(c);
    }
    for (Instance& inst : scene.instances) {
        if (inst.node < 0) continue;
        inst.world = scene.nodes[size_t(inst.node)].world * inst.instance_transform;
        inst.weights = weights[size_t(inst.node)];
        inst.visible = shown[size_t(inst.node)] != 0;
    }
    // Cameras and lights follow their nodes as the loader placed them (gltf.cpp).
    for (Camera& cam : scene.cameras)
        if (cam.node >= 0) cam.world = without_scale(scene.nodes[size_t(cam.node)].world);
    for (DirectionalLight& l : scene.directional_lights) {
        if (l.node < 0) continue;
        l.direction = light_direction(scene.nodes[size_t(l.node)].world);
        l.visible = shown[size_t(l.node)] != 0;
    }
    for (PunctualLight& l : scene.punctual_lights) {
        if (l.node < 0) continue;
        l.visible = shown[size_t(l.node)] != 0;
        l.position = glm::vec3(scene.nodes[size_t(l.node)].world[3]);
        l.direction = light_direction(scene.nodes[size_t(l.node)].world);
    }
    for (Skin& skin : scene.skins) {
        skin.joint_matrices.resize(skin.joints.size());
        for (size_t j = 0; j < skin.joints.size(); ++j) {
            skin.joint_matrices[j] = scene.nodes[size_t(skin.joints[j])].world * skin.inverse_bind[j];
        }
    }
}

bool has_deformations(const Scene& scene) {
    for (const Instance& inst : scene.instances)
        if (is_deformed(scene, inst)) return true;
    return false;
}

bool is_deformed(const Scene& scene, const Instance& inst) {
    if (inst.mesh < 0 || size_t(inst.mesh) >= scene.meshes.size()) return false;
    if (inst.skin >= 0) return true;
    for (const Primitive& p : scene.meshes[size_t(inst.mesh)].primitives)
        if (!p.targets.empty()) return true;
    return false;
}

DeformBoundsData deform_bounds_data(const Primitive& prim) {
    DeformBoundsData d;
    d.rest_min = prim.bounds_min;
    d.rest_max = prim.bounds_max;
    if (!prim.vertices.empty()) {
        d.rest_min = d.rest_max = prim.vertices[0].position;
        for (const Vertex& v : prim.vertices) {
            d.rest_min = glm::min(d.rest_min, v.position);
            d.rest_max = glm::max(d.rest_max, v.position);
        }
    }
    std::vector<int> slot;  // joint -> index into d.joints, -1 when none yet
    auto add = [&](uint32_t joint, const glm::vec3& p) {
        if (joint >= slot.size()) slot.resize(joint + 1, -1);
        if (slot[joint] < 0) {
            slot[joint] = int(d.joints.size());
            d.joints.push_back({joint, p, p});
        }
        DeformBoundsData::JointBox& b = d.joints[size_t(slot[joint])];
        b.lo = glm::min(b.lo, p);
        b.hi = glm::max(b.hi, p);
    };
    for (size_t v = 0; v < prim.joints0.size() && v < prim.vertices.size(); ++v) {
        float sum = 0.0f;
        for (int i = 0; i < 4; ++i) {
            if (prim.weights0[v][i] != 0.0f) add(prim.joints0[v][i], prim.vertices[v].position);
            sum += std::abs(prim.weights0[v][i]);
            if (v < prim.joints1.size()) {
                if (prim.weights1[v][i] != 0.0f) add(prim.joints1[v][i], prim.vertices[v].position);
                sum += std::abs(prim.weights1[v][i]);
            }
        }
        if (sum == 0.0f) d.zero_weight_vertex = true;
    }
    for (const MorphTarget& t : prim.targets) {
        glm::vec3 e(0.0f);
        for (const glm::vec3& delta : t.position) e = glm::max(e, glm::abs(delta));
        d.target_extent.push_back(e);
    }
    return d;
}

void posed_bounds(const DeformBoundsData& d, const std::vector<float>& weights, const Skin* skin, glm::vec3& lo, glm::vec3& hi) {
    glm::vec3 grow(0.0f);
    for (size_t t = 0; t < d.target_extent.size() && t < weights.size(); ++t) grow += std::abs(weights[t]) * d.target_extent[t];
    const bool skinned = skin && !d.joints.empty() && !skin->joint_matrices.empty();
    if (!skinned) {
        lo = d.rest_min - grow;
        hi = d.rest_max + grow;
        return;
    }
    lo = glm::vec3(std::numeric_limits<float>::max());
    hi = glm::vec3(std::numeric_limits<float>::lowest());
    if (d.zero_weight_vertex) lo = hi = glm::vec3(0.0f);
    for (const DeformBoundsData::JointBox& b : d.joints) {
        const glm::mat4& m = skin->joint_matrices[b.joint];
        grow_by_box(m, b.lo - grow, b.hi + grow, lo, hi);
    }
}

void compute_deformed_bounds(Scene& scene) {
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
    bool any = false;
    for (const Instance& inst : scene.instances) {
        if (inst.mesh < 0 || size_t(inst.mesh) >= scene.meshes.size() || !inst.visible) continue;
        const bool deformed = is_deformed(scene, inst);
        const Skin* skin = inst.skin >= 0 ? &scene.skins[size_t(inst.skin)] : nullptr;
        for (const Primitive& p : scene.meshes[size_t(inst.mesh)].primitives) {
            if (p.vertices.empty()) continue;
            glm::vec3 plo = p.bounds_min, phi = p.bounds_max;
            if (deformed) posed_bounds(deform_bounds_data(p), inst.weights, skin, plo, phi);
            // A skinned instance is drawn with the identity (deform_instances: the joints place it).
            const glm::mat4 world = skin ? glm::mat4(1.0f) : inst.world;
            grow_by_box(world, plo, phi, lo, hi);
            any = true;
        }
    }
    scene.bounds_min = any ? lo : glm::vec3(0.0f);
    scene.bounds_max = any ? hi : glm::vec3(0.0f);
}

std::vector<Vertex> deformed_vertices(const Scene& scene, const Instance& inst, const Primitive& prim) {
    std::vector<Vertex> out = prim.vertices;
    for (size_t t = 0; t < prim.targets.size() && t < inst.weights.size(); ++t) {
        const float w = inst.weights[t];
        const MorphTarget& target = prim.targets[t];
        if (w == 0.0f) continue;
        for (size_t v = 0; v < out.size(); ++v) {
            if (!target.position.empty()) out[v].position += w * target.position[v];
            if (!target.normal.empty()) out[v].normal += w * target.normal[v];
            if (!target.tangent.empty()) out[v].tangent += glm::vec4(w * target.tangent[v], 0.0f);
        }
    }
    const Skin* skin = inst.skin >= 0 ? &scene.skins[size_t(inst.skin)] : nullptr;
    const bool skinned = skin && !prim.joints0.empty() && !skin->joint_matrices.empty();
    for (size_t v = 0; v < out.size(); ++v) {
        Vertex& vx = out[v];
        if (skinned) {
            glm::mat4 m(0.0f);
            for (int i = 0; i < 4; ++i) m += prim.weights0[v][i] * skin->joint_matrices[prim.joints0[v][i]];
            if (!prim.joints1.empty()) {
                for (int i = 0; i < 4; ++i) m += prim.weights1[v][i] * skin->joint_matrices[prim.joints1[v][i]];
            }
            vx.position = glm::vec3(m * glm::vec4(vx.position, 1.0f));
            const glm::mat3 linear(m);
            vx.normal = glm::transpose(glm::inverse(linear)) * vx.normal;
            vx.tangent = glm::vec4(linear * glm::vec3(vx.tangent), vx.tangent.w);
        }
        const float len = glm::length(vx.normal);
        vx.normal = len > 0.0f ? vx.normal / len : glm::vec3(0.0f, 0.0f, 1.0f);
        const glm::vec3 tan(vx.tangent);
        // A zero tangent stays zero: the shader's degenerate-tangent guard relies on it.
        if (glm::length(tan) > 0.0f) vx.tangent = glm::vec4(glm::normalize(tan), vx.tangent.w);
    }
    return out;
}

void deform_instances(Scene& scene) {
    if (!has_deformations(scene)) return;
    const size_t source_meshes = scene.meshes.size();
    for (Instance& inst : scene.instances) {
        if (inst.mesh < 0 || size_t(inst.mesh) >= source_meshes) continue;
        const Mesh& src = scene.meshes[size_t(inst.mesh)];
        bool morphed = false;
        for (const Primitive& p : src.primitives) morphed = morphed || !p.targets.empty();
        if (inst.skin < 0 && !morphed) continue;
        Mesh posed;
        posed.name = src.name + " (posed)";
        for (const Primitive& p : src.primitives) {
            Primitive q;
            q.vertices = deformed_vertices(scene, inst, p);
            q.indices = p.indices;
            q.material = p.material;
            q.topology = p.topology;
            q.unlit = p.unlit;
            posed.primitives.push_back(std::move(q));
        }
        if (inst.skin >= 0) inst.world = glm::mat4(1.0f);
        inst.skin = -1;
        inst.weights.clear();
        scene.meshes.push_back(std::move(posed));
        inst.mesh = int(scene.meshes.size()) - 1;
    }
    compute_bounds(scene);
}

}  // namespace hm::scene
