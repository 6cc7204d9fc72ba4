// glTF skins and animations into hm::scene (after the nodes and meshes): every index, count,
// accessor type and key time is checked here so evaluate() (animation.cpp) can trust the data.
#include <algorithm>
#include <map>
#include <set>

#include "gltf_internal.h"
#include "material_fields.h"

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

Interpolation sampler_interpolation(const Animation& a, int sampler) { return a.samplers[size_t(sampler)].interpolation; }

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
        case AnimationPath::Pointer: return "pointer";
        case AnimationPath::Visibility: return "KHR_node_visibility visible";
    }
    return "?";
}

// KHR_animation_pointer: a JSON pointer (RFC 6901) split into its reference tokens.
std::vector<std::string> pointer_tokens(const Context& ctx, const std::string& pointer, const std::string& who) {
    if (pointer.empty() || pointer[0] != '/') ctx.fail(who + " pointer '" + pointer + "' is not a JSON pointer (it must start with '/')");
    std::vector<std::string> tokens;
    std::string token;
    for (size_t i = 1; i <= pointer.size(); ++i) {
        if (i == pointer.size() || pointer[i] == '/') {
            tokens.push_back(token);
            token.clear();
        } else if (pointer[i] == '~') {
            const char next = i + 1 < pointer.size() ? pointer[i + 1] : '\0';
            if (next != '0' && next != '1') ctx.fail(who + " pointer '" + pointer + "' has '~' not followed by 0 or 1 (RFC 6901)");
            token += next == '0' ? '~' : '/';
            ++i;
        } else {
            token += pointer[i];
        }
    }
    return tokens;
}

// A pointer token that must be an index below `count` (of `what`).
int pointer_index(const Context& ctx, const std::string& token, size_t count, const char* what, const std::string& who,
                  const std::string& pointer) {
    const bool digits = !token.empty() && token.size() <= 9 && token.find_first_not_of("0123456789") == std::string::npos &&
                        (token.size() == 1 || token[0] != '0');
    if (!digits) ctx.fail(who + " pointer '" + pointer + "': '" + token + "' is not an index into " + what);
    const size_t i = std::stoul(token);
    if (i >= count) {
        ctx.fail(who + " pointer '" + pointer + "' names " + what + " " + token + " but the file has " + std::to_string(count) +
                 " (index out of range)");
    }
    return int(i);
}

int pointer_components(const PointerTarget& t) {
    if (t.property == PointerProperty::MaterialExtension) return detail::kMaterialExtFields[size_t(t.field)].components;
    if (t.property == PointerProperty::MaterialTextureTransform) return t.field % 3 == detail::kTransformRotation ? 1 : 2;
    switch (t.property) {
        case PointerProperty::MaterialBaseColorFactor: return 4;
        case PointerProperty::MaterialEmissiveFactor:
        case PointerProperty::LightColor: return 3;
        default: return 1;
    }
}

// What a resolved pointer names: a node path (node >= 0), a property, or nothing we animate
// (`ignored`, with the reason for the warning). Fails for a pointer to no property of the
// object model, or to a property the asset does not define (the extension's text).
struct ResolvedPointer {
    int node = -1;
    int mesh = -1;  // /meshes/i/weights: the default weights of every node using mesh i without its own
    AnimationPath path = AnimationPath::Pointer;
    PointerTarget target;
    std::string ignored;
};

ResolvedPointer resolve_pointer(const Context& ctx, const std::string& pointer, const std::string& who) {
    const tinygltf::Model& m = *ctx.model;
    const std::vector<std::string> t = pointer_tokens(ctx, pointer, who);
    ResolvedPointer r;
    r.target.pointer = pointer;
    auto is = [&](std::initializer_list<const char*> want, size_t from) {
        if (t.size() != from + want.size()) return false;
        size_t i = from;
        for (const char* w : want)
            if (t[i++] != w) return false;
        return true;
    };
    auto none = [&]() -> ResolvedPointer {
        ctx.fail(who + " pointer '" + pointer + "' names no animatable property of the glTF object model");
    };
    auto undefined = [&](const std::string& why) -> ResolvedPointer {
        ctx.fail(who + " pointer '" + pointer + "' names a property the file does not define (" + why + ")");
    };
    auto set = [&](PointerProperty p, int index) {
        r.target.property = p;
        r.target.index = index;
        return r;
    };
    // Properties of the object model Himalaya does not animate: a warning, and the channel is ignored.
    for (size_t i = 0; i < t.size(); ++i) {
        if (t[i] == "extras") {
            r.ignored = "'extras' are application-specific";
            return r;
        }
    }
    if (t.size() >= 2 && t[0] == "nodes") {
        const int n = pointer_index(ctx, t[1], ctx.nodes->size(), "nodes", who, pointer);
        r.node = n;
        if (is({"translation"}, 2))
            r.path = AnimationPath::Translation;
        else if (is({"rotation"}, 2))
            r.path = AnimationPath::Rotation;
        else if (is({"scale"}, 2))
            r.path = AnimationPath::Scale;
        else if (is({"weights"}, 2))
            r.path = AnimationPath::Weights;
        else if (is({"extensions", "KHR_node_visibility", "visible"}, 2))
            r.path = AnimationPath::Visibility;
        else if (t.size() >= 4 && t[2] == "extensions") {
            r.node = -1;
            r.ignored = "the node extension '" + t[3] + "' is not animated";
        } else {
            return none();
        }
        return r;
    }
    if (t.size() >= 3 && t[0] == "materials") {
        const int i = pointer_index(ctx, t[1], m.materials.size(), "materials", who, pointer);
        const tinygltf::Material& mat = m.materials[size_t(i)];
        if (is({"pbrMetallicRoughness", "baseColorFactor"}, 2)) return set(PointerProperty::MaterialBaseColorFactor, i);
        if (is({"pbrMetallicRoughness", "metallicFactor"}, 2)) return set(PointerProperty::MaterialMetallicFactor, i);
        if (is({"pbrMetallicRoughness", "roughnessFactor"}, 2)) return set(PointerProperty::MaterialRoughnessFactor, i);
        if (is({"emissiveFactor"}, 2)) return set(PointerProperty::MaterialEmissiveFactor, i);
        if (is({"alphaCutoff"}, 2)) return set(PointerProperty::MaterialAlphaCutoff, i);
        if (is({"normalTexture", "scale"}, 2)) {
            if (mat.normalTexture.index < 0) return undefined("the material has no normalTexture");
            return set(PointerProperty::MaterialNormalScale, i);
        }
        if (is({"occlusionTexture", "strength"}, 2)) {
            if (mat.occlusionTexture.index < 0) return undefined("the material has no occlusionTexture");
            return set(PointerProperty::MaterialOcclusionStrength, i);
        }
        if (is({"extensions", "KHR_materials_emissive_strength", "emissiveStrength"}, 2)) {
            if (!mat.extensions.count("KHR_materials_emissive_strength"))
                return undefined("the material has no KHR_materials_emissive_strength");
            return set(PointerProperty::MaterialEmissiveStrength, i);
        }
        if (t.size() == 5 && t[2] == "extensions") {
            bool known = false;  // an extension of the table: a key it lacks names no property
            for (size_t f = 0; f < detail::kMaterialExtFields.size(); ++f) {
                const detail::MaterialExtField& row = detail::kMaterialExtFields[f];
                known = known || t[3] == row.extension;
                if (t[3] != row.extension || t[4] != row.key) continue;
                if (!mat.extensions.count(row.extension)) return undefined("the material has no " + std::string(row.extension));
                r.target.field = int(f);
                return set(PointerProperty::MaterialExtension, i);
            }
            if (known) return none();
        }
        // KHR_texture_transform of one of the material's textures (`offset`, `rotation`, `scale`).
        if (t.size() >= 6 && t[t.size() - 3] == "extensions" && t[t.size() - 2] == "KHR_texture_transform") {
            const std::string& key = t.back();
            const int kind = key == "offset"     ? detail::kTransformOffset
                             : key == "rotation" ? detail::kTransformRotation
                             : key == "scale"    ? detail::kTransformScale
                                                 : -1;
            std::string path;
            for (size_t k = 2; k + 3 < t.size(); ++k) path += (path.empty() ? "" : "/") + t[k];
            for (size_t f = 0; f < detail::kMaterialTextureFields.size(); ++f) {
                if (path != detail::kMaterialTextureFields[f].path) continue;
                if (kind < 0) return none();
                // The texture must exist; its KHR_texture_transform object may be absent (the
                // extension's defaults: the identity), as an animated one is common.
                Material copy = ctx.scene->materials[size_t(i)];
                if (!detail::kMaterialTextureFields[f].ref(copy)->valid()) return undefined("the material has no " + t[t.size() - 4]);
                r.target.field = int(f) * 3 + kind;
                return set(PointerProperty::MaterialTextureTransform, i);
            }
        }
        if (t.size() >= 4 && t[2] == "extensions") {
            r.ignored = "the material extension '" + t[3] + "' is not animated";
            return r;
        }
        return none();
    }
    if (t.size() >= 5 && t[0] == "extensions" && t[1] == "KHR_lights_punctual" && t[2] == "lights") {
        const int i = pointer_index(ctx, t[3], m.lights.size(), "KHR_lights_punctual lights", who, pointer);
        const tinygltf::Light& l = m.lights[size_t(i)];
        if (is({"color"}, 4)) return set(PointerProperty::LightColor, i);
        if (is({"intensity"}, 4)) return set(PointerProperty::LightIntensity, i);
        if (is({"range"}, 4)) {
            if (l.type == "directional" || !(l.range > 0.0)) return undefined("the light has no range");
            return set(PointerProperty::LightRange, i);
        }
        if (is({"spot", "innerConeAngle"}, 4) || is({"spot", "outerConeAngle"}, 4)) {
            if (l.type != "spot") return undefined("the light is a " + l.type + " light, not a spot");
            return set(t[5] == "innerConeAngle" ? PointerProperty::LightSpotInnerConeAngle : PointerProperty::LightSpotOuterConeAngle, i);
        }
        return none();
    }
    if (t.size() >= 4 && t[0] == "cameras") {
        const int i = pointer_index(ctx, t[1], m.cameras.size(), "cameras", who, pointer);
        const tinygltf::Camera& c = m.cameras[size_t(i)];
        const bool persp = t[2] == "perspective", ortho = t[2] == "orthographic";
        if (!persp && !ortho) return none();
        if (c.type != t[2]) return undefined("the camera is " + c.type);
        if (persp && is({"yfov"}, 3)) return set(PointerProperty::CameraYfov, i);
        if (persp && is({"aspectRatio"}, 3)) {
            if (!(c.perspective.aspectRatio > 0.0)) return undefined("the camera has no aspectRatio");
            return set(PointerProperty::CameraAspectRatio, i);
        }
        if (is({"znear"}, 3)) return set(PointerProperty::CameraZnear, i);
        if (is({"zfar"}, 3)) {
            if (persp && !(c.perspective.zfar > 0.0)) return undefined("the camera has no zfar (it is infinite)");
            return set(PointerProperty::CameraZfar, i);
        }
        if (ortho && is({"xmag"}, 3)) return set(PointerProperty::CameraXmag, i);
        if (ortho && is({"ymag"}, 3)) return set(PointerProperty::CameraYmag, i);
        return none();
    }
    if (t.size() == 3 && t[0] == "meshes" && t[2] == "weights") {
        r.mesh = pointer_index(ctx, t[1], m.meshes.size(), "meshes", who, pointer);
        r.path = AnimationPath::Weights;
        return r;
    }
    if (t.size() >= 2 && t[0] == "extensions") {
        r.ignored = "the extension '" + t[1] + "' is not animated";
        return r;
    }
    return none();
}

// The rest value of a property (as loaded), which evaluate() restores before each pose.
std::vector<float> rest_value(const Context& ctx, const PointerTarget& p) {
    const tinygltf::Model& m = *ctx.model;
    const Scene& scene = *ctx.scene;
    const Material* mat = p.index >= 0 && size_t(p.index) < scene.materials.size() ? &scene.materials[size_t(p.index)] : nullptr;
    const tinygltf::Light* l = p.index >= 0 && size_t(p.index) < m.lights.size() ? &m.lights[size_t(p.index)] : nullptr;
    const tinygltf::Camera* c = p.index >= 0 && size_t(p.index) < m.cameras.size() ? &m.cameras[size_t(p.index)] : nullptr;
    const bool persp = c && c->type == "perspective";
    switch (p.property) {
        case PointerProperty::MaterialBaseColorFactor: {
            const glm::vec4 v = mat->base_color_factor;
            return {v.x, v.y, v.z, v.w};
        }
        case PointerProperty::MaterialMetallicFactor: return {mat->metallic};
        case PointerProperty::MaterialRoughnessFactor: return {mat->roughness};
        case PointerProperty::MaterialEmissiveFactor: return {mat->emissive.x, mat->emissive.y, mat->emissive.z};
        case PointerProperty::MaterialEmissiveStrength: return {mat->emissive_strength};
        case PointerProperty::MaterialAlphaCutoff: return {mat->alpha_cutoff};
        case PointerProperty::MaterialNormalScale: return {mat->normal_scale};
        case PointerProperty::MaterialOcclusionStrength: return {mat->occlusion_strength};
        case PointerProperty::LightColor:
            if (l->color.size() == 3) return {float(l->color[0]), float(l->color[1]), float(l->color[2])};
            return {1.0f, 1.0f, 1.0f};
        case PointerProperty::LightIntensity: return {float(l->intensity)};
        case PointerProperty::LightRange: return {float(l->range)};
        case PointerProperty::LightSpotInnerConeAngle: return {float(l->spot.innerConeAngle)};
        case PointerProperty::LightSpotOuterConeAngle: return {float(l->spot.outerConeAngle)};
        case PointerProperty::CameraYfov: return {float(c->perspective.yfov)};
        case PointerProperty::CameraAspectRatio: return {float(c->perspective.aspectRatio)};
        case PointerProperty::CameraZnear: return {float(persp ? c->perspective.znear : c->orthographic.znear)};
        case PointerProperty::CameraZfar: return {float(persp ? c->perspective.zfar : c->orthographic.zfar)};
        case PointerProperty::CameraXmag: return {float(c->orthographic.xmag)};
        case PointerProperty::CameraYmag: return {float(c->orthographic.ymag)};
        case PointerProperty::MaterialExtension: {
            const detail::MaterialExtField& row = detail::kMaterialExtFields[size_t(p.field)];
            MaterialExtensions e = mat->ext;
            const float* v = row.value(e);
            return std::vector<float>(v, v + row.components);
        }
        case PointerProperty::MaterialTextureTransform: {
            Material copy = *mat;
            const TextureTransform& x = detail::kMaterialTextureFields[size_t(p.field / 3)].ref(copy)->transform;
            if (p.field % 3 == detail::kTransformOffset) return {x.offset.x, x.offset.y};
            if (p.field % 3 == detail::kTransformScale) return {x.scale.x, x.scale.y};
            return {x.rotation};
        }
    }
    return {};
}

// Whether `v` is a valid value of the property (the glTF schema's ranges); else why not.
std::string invalid_value(const PointerTarget& t, const float* v) {
    auto in01 = [](float x) { return x >= 0.0f && x <= 1.0f; };
    const PointerProperty p = t.property;
    if (p == PointerProperty::MaterialExtension) {
        // The extension schema's range (docs/material-extensions.md, "Validation").
        const detail::MaterialExtField& row = detail::kMaterialExtFields[size_t(t.field)];
        for (int c = 0; c < row.components; ++c)
            if (!(v[c] >= row.lo && v[c] <= row.hi))
                return "must be in [" + std::to_string(row.lo) + ", " + (std::isinf(row.hi) ? std::string("inf") : std::to_string(row.hi)) +
                       "]";
        return "";
    }
    switch (p) {
        case PointerProperty::MaterialBaseColorFactor:
            return in01(v[0]) && in01(v[1]) && in01(v[2]) && in01(v[3]) ? "" : "each component must be in [0, 1]";
        case PointerProperty::MaterialMetallicFactor:
        case PointerProperty::MaterialRoughnessFactor:
        case PointerProperty::MaterialOcclusionStrength: return in01(v[0]) ? "" : "must be in [0, 1]";
        case PointerProperty::MaterialEmissiveFactor:
            return in01(v[0]) && in01(v[1]) && in01(v[2]) ? "" : "each component must be in [0, 1]";
        case PointerProperty::MaterialEmissiveStrength:
        case PointerProperty::MaterialAlphaCutoff:
        case PointerProperty::LightIntensity:
        case PointerProperty::LightSpotInnerConeAngle: return v[0] >= 0.0f ? "" : "must not be negative";
        case PointerProperty::MaterialNormalScale:
        case PointerProperty::MaterialTextureTransform: return "";  // any offset, rotation and scale
        case PointerProperty::LightColor: return v[0] >= 0.0f && v[1] >= 0.0f && v[2] >= 0.0f ? "" : "no component may be negative";
        case PointerProperty::LightRange:
        case PointerProperty::CameraYfov:
        case PointerProperty::CameraAspectRatio:
        case PointerProperty::CameraZfar: return v[0] > 0.0f ? "" : "must be positive";
        case PointerProperty::LightSpotOuterConeAngle: return v[0] > 0.0f && v[0] <= 1.5707964f ? "" : "must be in (0, pi/2]";
        case PointerProperty::CameraZnear: return v[0] >= 0.0f ? "" : "must not be negative";
        case PointerProperty::CameraXmag:
        case PointerProperty::CameraYmag: return v[0] != 0.0f ? "" : "must not be zero";
        case PointerProperty::MaterialExtension: return "";
    }
    return "";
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
            if (n < 0 || size_t(n) >= ctx.nodes->size()) {
                ctx.fail(who + " joint " + std::to_string(j) + " is node " + std::to_string(n) + " but the file has " +
                         std::to_string(ctx.nodes->size()) + " nodes (index out of range)");
            }
            skin.joints.push_back(n);
        }
        if (src.skeleton >= 0 && size_t(src.skeleton) >= ctx.nodes->size()) {
            ctx.fail(who + " has skeleton node " + std::to_string(src.skeleton) + " but the file has " + std::to_string(ctx.nodes->size()) +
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
        std::map<std::string, int> targeted;        // each property's channel
        std::vector<int> mesh_nodes;                // the nodes a /meshes/i/weights channel poses
        std::vector<size_t> mesh_weights;           // out.channels made from /meshes/i/weights
        std::set<int> own_weights;                  // nodes whose own weights a channel animates
        for (size_t ci = 0; ci < src.channels.size(); ++ci) {
            const tinygltf::AnimationChannel& c = src.channels[ci];
            const std::string who = anim + " channel " + std::to_string(ci);
            if (c.sampler < 0 || size_t(c.sampler) >= out.samplers.size()) {
                ctx.fail(who + " refers to sampler " + std::to_string(c.sampler) + " but the animation has " +
                         std::to_string(out.samplers.size()) + " samplers (index out of range)");
            }
            AnimationChannel ch;
            ch.sampler = c.sampler;
            int from_mesh = -1;  // /meshes/i/weights: the mesh
            if (c.target_path == "pointer") {
                // KHR_animation_pointer: the target is the extension's JSON pointer, never a node.
                const auto ext = c.target_extensions.find("KHR_animation_pointer");
                if (ext == c.target_extensions.end() || !ext->second.Has("pointer") || !ext->second.Get("pointer").IsString())
                    ctx.fail(who + " has path 'pointer' but no KHR_animation_pointer object with a string 'pointer'");
                if (c.target_node >= 0) ctx.fail(who + " has path 'pointer' and a node (KHR_animation_pointer: the node must not be set)");
                const std::string pointer = ext->second.Get("pointer").Get<std::string>();
                ResolvedPointer r = resolve_pointer(ctx, pointer, who);
                if (!r.ignored.empty()) {
                    ctx.warn(who + " animates '" + pointer + "': " + r.ignored + "; the channel is ignored");
                    continue;
                }
                if (r.mesh >= 0) {
                    // The mesh's default weights are those of every node that uses it and has no
                    // weights of its own in the file: one node channel each (below).
                    mesh_nodes.clear();
                    const GltfNodes& nodes = *ctx.nodes;
                    for (size_t n = 0; n < nodes.size(); ++n)
                        if (nodes[n].mesh == r.mesh && nodes.array(nodes[n], NodeArray::Weights).empty()) mesh_nodes.push_back(int(n));
                    if (mesh_nodes.empty()) {
                        ctx.warn(who + " animates '" + pointer +
                                 "', the default weights of a mesh no node uses without weights of its own; ignored");
                        continue;
                    }
                    ch.node = mesh_nodes[0];
                    ch.path = AnimationPath::Weights;
                    from_mesh = r.mesh;
                } else if (r.node >= 0) {
                    ch.node = r.node;
                    ch.path = r.path;
                } else {
                    ch.path = AnimationPath::Pointer;
                    ch.pointer = std::move(r.target);
                    ch.pointer.rest = rest_value(ctx, ch.pointer);
                    if (ch.pointer.property == PointerProperty::MaterialExtension) {
                        // A layer its factor disabled at load (a clearcoat of 0) is on while animated.
                        const detail::MaterialExtField& row = detail::kMaterialExtFields[size_t(ch.pointer.field)];
                        MaterialExtensions& e = scene.materials[size_t(ch.pointer.index)].ext;
                        if (!(e.used & MaterialExtensions::kUnlit) && (e.used & row.needs) == row.needs) e.used |= row.bit;
                    }
                }
            } else {
                if (c.target_node < 0) {
                    ctx.warn(who + " has no target node (an extension's target?); ignored");
                    continue;
                }
                if (size_t(c.target_node) >= scene.nodes.size()) {
                    ctx.fail(who + " targets node " + std::to_string(c.target_node) + " but the file has " +
                             std::to_string(scene.nodes.size()) + " nodes (index out of range)");
                }
                ch.node = c.target_node;
                ch.path = parse_path(ctx, c.target_path, who);
            }
            // Each property once per animation (glTF 2.0 for node paths; KHR_animation_pointer also
            // across a pointer and a plain target of the same node property).
            const std::string key = from_mesh >= 0 ? "mesh" + std::to_string(from_mesh) + "/weights"
                                    : ch.path == AnimationPath::Pointer
                                        ? std::to_string(int(ch.pointer.property)) + "/" + std::to_string(ch.pointer.index) + "/" +
                                              std::to_string(ch.pointer.field)
                                        : "node" + std::to_string(ch.node) + "/" + path_name(ch.path);
            if (auto [it, fresh] = targeted.emplace(key, int(ci)); !fresh) {
                ctx.fail(who + " animates the property channel " + std::to_string(it->second) +
                         " already animates (a property is animated at most once per animation)");
            }
            int components = 0;
            if (ch.path == AnimationPath::Pointer) {
                components = pointer_components(ch.pointer);
            } else {
                const Node& node = scene.nodes[size_t(ch.node)];
                const std::string node_name = label("node", ch.node, node.name);
                if (ch.path == AnimationPath::Visibility && sampler_interpolation(out, c.sampler) != Interpolation::Step)
                    ctx.fail(who + " animates the KHR_node_visibility visible of " + node_name +
                             ", a boolean, with an interpolated sampler (KHR_animation_pointer: booleans use STEP)");
                if (node.has_matrix && ch.path != AnimationPath::Visibility)
                    ctx.fail(who + " animates " + node_name + ", which has a matrix (glTF allows animating only TRS nodes)");
                components = ch.path == AnimationPath::Rotation ? 4 : ch.path == AnimationPath::Visibility ? 1 : 3;
                if (ch.path == AnimationPath::Weights) {
                    const Mesh* mesh =
                        node.mesh >= 0 && size_t(node.mesh) < scene.meshes.size() ? &scene.meshes[size_t(node.mesh)] : nullptr;
                    components = mesh && !mesh->primitives.empty() ? int(mesh->primitives[0].targets.size()) : 0;
                    if (components == 0) ctx.fail(who + " animates the weights of " + node_name + ", whose mesh has no morph targets");
                }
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
                             std::string(want == 1   ? "SCALAR"
                                         : want == 4 ? "VEC4"
                                         : want == 3 ? "VEC3"
                                                     : "VEC2") +
                             " is required" + (ch.path == AnimationPath::Pointer ? " by '" + ch.pointer.pointer + "'" : ""));
                }
                // KHR_animation_pointer: float properties take float or normalized integer outputs.
                // A boolean (KHR_node_visibility) is an unsigned byte, not normalized.
                const bool quantizable =
                    ch.path == AnimationPath::Rotation || ch.path == AnimationPath::Weights || ch.path == AnimationPath::Pointer;
                sampler.output = read_float_accessor(ctx, s.output, want,
                                                     ch.path == AnimationPath::Visibility ? AttributeRules::Boolean
                                                     : quantizable                        ? AttributeRules::Normalized
                                                                                          : AttributeRules::Float,
                                                     what);
                sampler.components = components;
                const size_t per_key = size_t(components) * (sampler.interpolation == Interpolation::CubicSpline ? 3 : 1);
                if (sampler.output.size() != sampler.input.size() * per_key) {
                    ctx.fail(what + " has " + std::to_string(sampler.output.size() / size_t(components)) + " values for " +
                             std::to_string(sampler.input.size()) + " input times; " +
                             std::to_string(sampler.input.size() * per_key / size_t(components)) + " are required (count mismatch)");
                }
                sampler_path[c.sampler] = ch.path;
            }
            if (ch.path == AnimationPath::Pointer) {
                // The values (not a CUBICSPLINE's tangents) must be valid for the property.
                const size_t per_key = size_t(components) * (sampler.interpolation == Interpolation::CubicSpline ? 3 : 1);
                const size_t value_at = sampler.interpolation == Interpolation::CubicSpline ? size_t(components) : 0;
                for (size_t k = 0; k < sampler.input.size(); ++k) {
                    const std::string why = invalid_value(ch.pointer, &sampler.output[k * per_key + value_at]);
                    if (!why.empty()) ctx.fail(who + " key " + std::to_string(k) + " for '" + ch.pointer.pointer + "': the value " + why);
                }
            }
            if (from_mesh < 0) {
                if (ch.path == AnimationPath::Weights) own_weights.insert(ch.node);
                out.channels.push_back(ch);
                continue;
            }
            for (int n : mesh_nodes) {
                ch.node = n;
                mesh_weights.push_back(out.channels.size());
                out.channels.push_back(ch);
            }
        }
        // A node's own weights channel overrides its mesh's defaults (the object model).
        for (auto it = mesh_weights.rbegin(); it != mesh_weights.rend(); ++it)
            if (own_weights.count(out.channels[*it].node)) out.channels.erase(out.channels.begin() + std::ptrdiff_t(*it));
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
