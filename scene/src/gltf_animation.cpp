// glTF skins and animations into hm::scene (after the nodes and meshes): every index, count,
// accessor type and key time is checked here so evaluate() (animation.cpp) can trust the data.
#include <map>

#include "gltf_internal.h"

namespace hm::scene::gltf_detail {
namespace {

// Checks the skinned instances: the skin exists, every primitive has JOINTS_0, and every joint
// value indexes the skin's joint list.
void check_skinned_instances(const Context& ctx) {
    const Scene& scene = *ctx.scene;
    for (const Instance& inst : scene.instances) {
        if (inst.skin < 0) continue;
        const Node& node = scene.nodes[size_t(inst.node)];
        const std::string who = label("node", inst.node, node.name);
        if (size_t(inst.skin) >= scene.skins.size()) {
            ctx.fail(who + " refers to skin " + std::to_string(inst.skin) + " but the file has " + std::to_string(scene.skins.size()) +
                     " skins (index out of range)");
        }
        const Skin& skin = scene.skins[size_t(inst.skin)];
        const Mesh& mesh = scene.meshes[size_t(inst.mesh)];
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
            const Primitive& prim = mesh.primitives[p];
            const std::string what = label("mesh", inst.mesh, mesh.name) + " primitive " + std::to_string(p);
            if (prim.joints0.empty()) ctx.fail(who + " is skinned but " + what + " has no JOINTS_0 / WEIGHTS_0");
            for (int set = 0; set < 2; ++set) {
                const auto& joints = set ? prim.joints1 : prim.joints0;
                for (size_t v = 0; v < joints.size(); ++v) {
                    for (int c = 0; c < 4; ++c) {
                        if (joints[v][c] >= skin.joints.size()) {
                            ctx.fail(what + " JOINTS_" + std::to_string(set) + " vertex " + std::to_string(v) + " uses joint " +
                                     std::to_string(joints[v][c]) + " but " + label("skin", inst.skin, skin.name) + " (of " + who +
                                     ") has " + std::to_string(skin.joints.size()) + " joints (index out of range)");
                        }
                    }
                }
            }
        }
    }
}

AnimationPath parse_path(const Context& ctx, const std::string& path, const std::string& who) {
    if (path == "translation") return AnimationPath::Translation;
    if (path == "rotation") return AnimationPath::Rotation;
    if (path == "scale") return AnimationPath::Scale;
    if (path == "weights") return AnimationPath::Weights;
    ctx.fail(who + " targets path '" + path + "'; translation, rotation, scale or weights is required");
}

Interpolation parse_interpolation(const Context& ctx, const std::string& name, const std::string& who) {
    if (name.empty() || name == "LINEAR") return Interpolation::Linear;
    if (name == "STEP") return Interpolation::Step;
    if (name == "CUBICSPLINE") return Interpolation::CubicSpline;
    ctx.fail(who + " has interpolation '" + name + "'; LINEAR, STEP or CUBICSPLINE is required");
}

const char* path_name(AnimationPath p) {
    switch (p) {
        case AnimationPath::Translation: return "translation";
        case AnimationPath::Rotation: return "rotation";
        case AnimationPath::Scale: return "scale";
        case AnimationPath::Weights: return "weights";
    }
    return "?";
}

}  // namespace

void convert_skins(const Context& ctx) {
    const tinygltf::Model& m = *ctx.model;
    for (size_t si = 0; si < m.skins.size(); ++si) {
        const tinygltf::Skin& src = m.skins[si];
        const std::string who = label("skin", int(si), src.name);
        Skin skin;
        skin.name = src.name;
        if (src.joints.empty()) ctx.fail(who + " has no joints");
        for (size_t j = 0; j < src.joints.size(); ++j) {
            const int n = src.joints[j];
            if (n < 0 || size_t(n) >= m.nodes.size()) {
                ctx.fail(who + " joint " + std::to_string(j) + " is node " + std::to_string(n) + " but the file has " +
                         std::to_string(m.nodes.size()) + " nodes (index out of range)");
            }
            skin.joints.push_back(n);
        }
        if (src.skeleton >= 0 && size_t(src.skeleton) >= m.nodes.size()) {
            ctx.fail(who + " has skeleton node " + std::to_string(src.skeleton) + " but the file has " + std::to_string(m.nodes.size()) +
                     " nodes (index out of range)");
        }
        if (src.inverseBindMatrices >= 0) {
            skin.inverse_bind = read_mat4_accessor(ctx, src.inverseBindMatrices, "inverseBindMatrices of " + who);
            if (skin.inverse_bind.size() < skin.joints.size()) {
                ctx.fail(who + " has " + std::to_string(skin.joints.size()) + " joints but its inverseBindMatrices accessor has only " +
                         std::to_string(skin.inverse_bind.size()) + " matrices");
            }
            skin.inverse_bind.resize(skin.joints.size());
        } else {
            skin.inverse_bind.assign(skin.joints.size(), glm::mat4(1.0f));  // the spec's default
        }
        ctx.scene->skins.push_back(std::move(skin));
    }
    check_skinned_instances(ctx);
}

void convert_animations(const Context& ctx) {
    const tinygltf::Model& m = *ctx.model;
    Scene& scene = *ctx.scene;
    for (size_t ai = 0; ai < m.animations.size(); ++ai) {
        const tinygltf::Animation& src = m.animations[ai];
        const std::string anim = label("animation", int(ai), src.name);
        Animation out;
        out.name = src.name;
        // Times first: every sampler's input, whether or not a channel uses it.
        for (size_t si = 0; si < src.samplers.size(); ++si) {
            const tinygltf::AnimationSampler& s = src.samplers[si];
            const std::string who = anim + " sampler " + std::to_string(si);
            AnimationSampler sampler;
            sampler.interpolation = parse_interpolation(ctx, s.interpolation, who);
            if (accessor_components(ctx, s.input, "input of " + who) != 1) ctx.fail(who + " input accessor must be SCALAR");
            sampler.input = read_float_accessor(ctx, s.input, 1, AttributeRules::Float, "input of " + who);
            for (size_t k = 1; k < sampler.input.size(); ++k) {
                if (!(sampler.input[k] > sampler.input[k - 1])) {
                    ctx.fail(who + " input times are not strictly increasing: key " + std::to_string(k) + " is at " +
                             std::to_string(sampler.input[k]) + " s after key " + std::to_string(k - 1) + " at " +
                             std::to_string(sampler.input[k - 1]) + " s");
                }
            }
            if (sampler.interpolation == Interpolation::CubicSpline && sampler.input.size() < 2) {
                ctx.fail(who + " is CUBICSPLINE with " + std::to_string(sampler.input.size()) + " key; at least 2 are required");
            }
            out.samplers.push_back(std::move(sampler));
        }
        std::map<int, AnimationPath> sampler_path;  // outputs are read once per sampler
        for (size_t ci = 0; ci < src.channels.size(); ++ci) {
            const tinygltf::AnimationChannel& c = src.channels[ci];
            const std::string who = anim + " channel " + std::to_string(ci);
            if (c.sampler < 0 || size_t(c.sampler) >= out.samplers.size()) {
                ctx.fail(who + " refers to sampler " + std::to_string(c.sampler) + " but the animation has " +
                         std::to_string(out.samplers.size()) + " samplers (index out of range)");
            }
            if (c.target_node < 0) {
                ctx.warn(who + " has no target node (an extension's target?); ignored");
                continue;
            }
            if (size_t(c.target_node) >= scene.nodes.size()) {
                ctx.fail(who + " targets node " + std::to_string(c.target_node) + " but the file has " +
                         std::to_string(scene.nodes.size()) + " nodes (index out of range)");
            }
            AnimationChannel ch;
            ch.sampler = c.sampler;
            ch.node = c.target_node;
            ch.path = parse_path(ctx, c.target_path, who);
            const Node& node = scene.nodes[size_t(ch.node)];
            const std::string node_name = label("node", ch.node, node.name);
            if (node.has_matrix) ctx.fail(who + " animates " + node_name + ", which has a matrix (glTF allows animating only TRS nodes)");
            int components = ch.path == AnimationPath::Rotation ? 4 : 3;
            if (ch.path == AnimationPath::Weights) {
                const Mesh* mesh = node.mesh >= 0 && size_t(node.mesh) < scene.meshes.size() ? &scene.meshes[size_t(node.mesh)] : nullptr;
                components = mesh && !mesh->primitives.empty() ? int(mesh->primitives[0].targets.size()) : 0;
                if (components == 0) ctx.fail(who + " animates the weights of " + node_name + ", whose mesh has no morph targets");
            }
            AnimationSampler& sampler = out.samplers[size_t(c.sampler)];
            if (auto it = sampler_path.find(c.sampler); it != sampler_path.end()) {
                if (sampler.components != components) {
                    ctx.fail(who + " uses sampler " + std::to_string(c.sampler) + " for " + path_name(ch.path) +
                             " but another channel uses it with a different number of components");
                }
            } else {
                const tinygltf::AnimationSampler& s = src.samplers[size_t(c.sampler)];
                const std::string what = "output of " + anim + " sampler " + std::to_string(c.sampler) + " (" + path_name(ch.path) + ")";
                const int acc_components = accessor_components(ctx, s.output, what);
                const int want = ch.path == AnimationPath::Weights ? 1 : components;
                if (acc_components != want) {
                    ctx.fail(what + " accessor has " + std::to_string(acc_components) + " components per element; " +
                             std::string(ch.path == AnimationPath::Weights ? "SCALAR"
                                         : components == 4                 ? "VEC4"
                                                                           : "VEC3") +
                             " is required");
                }
                const bool quantizable = ch.path == AnimationPath::Rotation || ch.path == AnimationPath::Weights;
                sampler.output =
                    read_float_accessor(ctx, s.output, want, quantizable ? AttributeRules::Normalized : AttributeRules::Float, what);
                sampler.components = components;
                const size_t per_key = size_t(components) * (sampler.interpolation == Interpolation::CubicSpline ? 3 : 1);
                if (sampler.output.size() != sampler.input.size() * per_key) {
                    ctx.fail(what + " has " + std::to_string(sampler.output.size() / size_t(components)) + " values for " +
                             std::to_string(sampler.input.size()) + " input times; " +
                             std::to_string(sampler.input.size() * per_key / size_t(components)) + " are required (count mismatch)");
                }
                sampler_path[c.sampler] = ch.path;
            }
            out.channels.push_back(ch);
        }
        bool any = false;
        for (const AnimationChannel& ch : out.channels) {
            const AnimationSampler& s = out.samplers[size_t(ch.sampler)];
            out.start = any ? std::min(out.start, s.input.front()) : s.input.front();
            out.end = any ? std::max(out.end, s.input.back()) : s.input.back();
            any = true;
        }
        scene.animations.push_back(std::move(out));
    }
}

}  // namespace hm::scene::gltf_detail
