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

// Poses the scene for `animation` at `time`: node worlds, instance worlds and morph weights,
// skin joint matrices, and the cameras and lights placed by nodes. Channels replace the node's rest translation / rotation / scale /
// weights; everything else stays at rest. animation == -1 is the rest pose. Throws
// std::out_of_range naming the animation when the index is invalid.
void evaluate(Scene& scene, int animation, float time);

// Whether any instance is skinned or has morph targets: the scene needs deform_instances().
bool has_deformations(const Scene& scene);

// The posed vertices of one primitive of an instance (morph targets, then skinning), from the
// weights and joint matrices of the last evaluate(). Positions and frames of a skinned
// instance are in world space; of an unskinned one in object space.
std::vector<Vertex> deformed_vertices(const Scene& scene, const Instance& instance, const Primitive& primitive);

// Replaces every skinned or morphed instance's mesh by a new mesh (appended to scene.meshes)
// holding its posed vertices; a skinned instance's world becomes the identity. Recomputes the
// bounds. Call on a copy when the rest pose is needed again (the viewer keeps the loaded scene).
void deform_instances(Scene& scene);

}  // namespace hm::scene
