// Procedural geometry for the built-in scenes, and the mesh fix-ups glTF requires of a loader
// (flat normals, tangent generation) shared by the loader and the procedural shapes.
#pragma once

#include <cstdint>
#include <vector>

#include "hm/scene/scene.h"

namespace hm::scene {

// All shapes are centred on the origin, counter-clockwise front faces, with normals, uv0 and
// generated tangents. uv v grows downwards in texture space (glTF convention).
Primitive make_uv_sphere(float radius, uint32_t segments, uint32_t rings);
Primitive make_box(glm::vec3 half_extents);
// In the XZ plane facing +Y; uv spans [0, uv_repeat].
Primitive make_plane(glm::vec2 size, uint32_t subdivisions = 1, float uv_repeat = 1.0f);
// Around the Y axis.
Primitive make_torus(float major_radius, float minor_radius, uint32_t major_segments, uint32_t minor_segments);
// Rings: latitude bands including the two pole caps; segments: longitude slices.
// Segments/rings for a uv sphere with about `triangles` triangles (2 * segments * (rings - 1)),
// as close as the integer grid allows; used by the stress scene.
void uv_sphere_resolution_for(uint32_t triangles, uint32_t& segments, uint32_t& rings);

// Replaces indexed triangles with one vertex per corner and the face normal on each, as glTF
// requires when NORMAL is absent. Zero-area triangles (no defined normal) get +Z so shading
// stays finite; they cover no pixels anyway.
void make_flat_normals(Primitive& primitive);

// Per-vertex tangents from uv derivatives (MikkTSpace-style accumulation per triangle, area
// weighted), Gram-Schmidt orthogonalized against the normal; w = +1 when (n x t) agrees with
// the uv bitangent, -1 when mirrored. Vertices whose accumulated tangent is degenerate (zero
// uv area, tangent parallel to the normal) get tangent (0, 0, 0, 0) for the shader's guard.
// `texcoord` picks uv0 or uv1. Returns the number of vertices left with a zero tangent.
uint32_t generate_tangents(Primitive& primitive, int texcoord = 0);

// Object-space bounds of the primitive's positions (0, 0 when empty).
void compute_primitive_bounds(Primitive& primitive);

}  // namespace hm::scene
