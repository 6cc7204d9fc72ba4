// glTF animation, skinning and morph targets on the CPU: sampling an animation at a time,
// posing the node hierarchy (world matrices, joint matrices, morph weights), and the posed
// vertices of skinned / morphed instances.
//
// The renderer draws posed geometry the simple way: deform_instances() writes each skinned or
// morphed instance's posed vertices into a mesh of its own (world space for skins, as glTF
// defines), so every pass (depth prepass, shadows, forward) and the path tracer's BVH see the
// same triangles. A scene without skins or morph targets is left untouched (no copies).
#pragma once

#include <vector>

#include "hm/scene/scene.h"

namespace hm::scene {

// The local matrix of a node: its matrix, or T * R * S of the given (possibly animated) TRS.
glm::mat4 local_matrix(const Node& node);
glm::mat4 trs_matrix(const glm::vec3& translation, const glm::quat& rotation, const glm::vec3& scale);
// `m` with the scale of its three axes removed: a camera's world (its view is the inverse, and
// a scaled node must not scale the view).
glm::mat4 without_scale(glm::mat4 m);
// The world direction a light on a node of this world matrix shines: its local -Z.
glm::vec3 light_direction(const glm::mat4& world);

// One sampler's value at `time` (seconds), as the glTF 2.0 spec's appendix on interpolation
// defines it: times before the first key hold the first value, after the last the last; LINEAR
// lerps (slerps quaternions, components == 4 with `quaternion`), STEP holds the earlier key,
// CUBICSPLINE evaluates the Hermite spline with tangents scaled by the key interval (a
// quaternion result is normalised). Returns `components` floats.
std::vector<float> sample(const AnimationSampler& sampler, float time, bool quaternion);

// Writes `v` (the property's component count of floats) into what a KHR_animation_pointer
// target names: the material, or every light or camera placed from the glTF light or camera.
void write_property(Scene& scene, const PointerTarget& target, const float* v);

// Poses the scene for `animation` at `time`: node worlds, instance worlds and morph weights,
// skin joint matrices, and the cameras and lights placed by nodes. Channels replace the node's rest translation / rotation / scale /
// weights, and KHR_animation_pointer channels the material, light and camera properties they
// name (every such property is first restored to its loaded value); everything else stays at rest. animation == -1 is the rest pose. Throws
// std::out_of_range naming the animation when the index is invalid.
void evaluate(Scene& scene, int animation, float time);

// Whether any instance is skinned or has morph targets: the scene needs deform_instances().
bool has_deformations(const Scene& scene);
// Whether this instance is drawn from posed vertices: it has a skin, or its mesh has morph targets.
bool is_deformed(const Scene& scene, const Instance& instance);

// What bounds a primitive's posed positions, from its rest vertices alone (computed once per
// primitive): the rest box, and for each joint that moves a vertex (non-zero weight) the rest
// box of the vertices it moves; for each morph target the largest |delta| per axis.
struct DeformBoundsData {
    glm::vec3 rest_min{0.0f}, rest_max{0.0f};
    struct JointBox {
        uint32_t joint = 0;
        glm::vec3 lo{0.0f}, hi{0.0f};
    };
    std::vector<JointBox> joints;     // empty: not skinned
    bool zero_weight_vertex = false;  // a skinned vertex whose weights are all 0 lands on the origin
    std::vector<glm::vec3> target_extent;
};
DeformBoundsData deform_bounds_data(const Primitive& primitive);
// A box that holds the primitive's posed positions for these morph weights and (skinned) the
// skin's joint matrices of the last evaluate(), without posing a vertex: the morphed rest
// boxes grow by sum |w_t| * extent_t, and a skinned position is a convex blend of its joints'
// images (glTF: weights are not negative and sum to 1), so it lies in the union of the
// joint-matrix images of the joint boxes. World space when skinned, object space otherwise.
void posed_bounds(const DeformBoundsData& data, const std::vector<float>& weights, const Skin* skin, glm::vec3& lo, glm::vec3& hi);
// The scene's world bounds with every deformed instance bounded by posed_bounds() (the rest
// meshes are not touched): what GPU skinning uses, since the CPU never sees the posed vertices.
void compute_deformed_bounds(Scene& scene);

// The posed vertices of one primitive of an instance (morph targets, then skinning), from the
// weights and joint matrices of the last evaluate(). Positions and frames of a skinned
// instance are in world space; of an unskinned one in object space.
std::vector<Vertex> deformed_vertices(const Scene& scene, const Instance& instance, const Primitive& primitive);

// Replaces every skinned or morphed instance's mesh by a new mesh (appended to scene.meshes)
// holding its posed vertices; a skinned instance's world becomes the identity. Recomputes the
// bounds. Call on a copy when the rest pose is needed again (the viewer keeps the loaded scene).
void deform_instances(Scene& scene);

}  // namespace hm::scene
