// Scenes built in code, no files: the demo scene the viewer opens by default and a scalable
// stress scene for performance work.
#pragma once

#include <cstdint>

#include "hm/scene/scene.h"

namespace hm::scene {

inline constexpr int kDemoSphereGrid = 5;  // 5 x 5 spheres: roughness along x, metallic along z

// 25 spheres sweeping roughness 0..1 (0 included) against metallic 0..1, a checker-textured,
// normal-mapped torus, an alpha-masked double-sided cut-out quad, a ground plane, one
// shadow-casting directional light (3 lux) and a perspective camera framing it all.
Scene make_demo_scene();

// A square-ish grid of `instance_count` instances of a uv sphere whose triangle count is the
// closest achievable to `triangles_per_instance` (within 10% for counts >= 40), alternating
// between two materials (materials live on primitives, so that is two meshes with the same
// geometry), and one shadow-casting directional light.
Scene make_stress_scene(uint32_t instance_count, uint32_t triangles_per_instance);

// A grid of `instance_count` skinned tubes (issue 17's benchmark): one open tube mesh of
// `rings` x `segments` quads along +Y, bound to two joints (a root and an elbow at half
// height) with a smooth blend around the elbow; each instance has its own skin and joint nodes,
// and animation 0 ("bend") bends every elbow from straight to 90 degrees and back over 2 s
// (LINEAR). A ground plane and one shadow-casting directional light.
Scene make_skinned_scene(uint32_t instance_count, uint32_t rings = 16, uint32_t segments = 16);
// The demo scene lit only by KHR_lights_punctual lights (no sun): three coloured point lights
// over the sphere grid, a spot on the torus and one on the cut-out (hm_render --scene demo-lights).
Scene make_punctual_demo_scene();

// Adds `count` point lights (every fourth a spot pointing down) on a square grid over the
// scene's bounds (compute_bounds first), 2.4 sphere radii above the lowest point, each with a
// range of two grid spacings and an intensity that keeps the ground about as bright whatever
// the count (hm_render --lights N, hm_bench's lights section). Colours cycle through a palette.
void add_light_grid(Scene& scene, uint32_t count);

// A 64x32 equirectangular HDR environment made in code, so IBL tests and sweeps need no file:
// a sky gradient with a small bright sun, or (uniform >= 0) the same radiance everywhere (the
// white furnace).
Environment make_synthetic_sky(float uniform = -1.0f);

// The built-in neutral environment (issue 32: a model without lights is lit out of the box, as
// the glTF Sample Viewer, model-viewer's "neutral" and three.js's RoomEnvironment light it): a
// 256x128 equirectangular studio room made in code, no asset file. Grey walls (radiance 0.5), a
// darker floor (0.2) and a lighter ceiling (0.8), and five soft-box panels: a key light above
// and to the front-right (radiance 12), a fill front-left (6), a rim behind (8) and two strip
// lights at the sides (4). Colourless: every texel has R = G = B. `visible` is false: it lights
// the scene, and the camera sees the background colour.
Environment make_neutral_environment();

}  // namespace hm::scene
