// glTF 2.0 loading (.gltf with external files or data: URIs, and .glb) into a hm::scene::Scene.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

#include "hm/scene/scene.h"

namespace hm::scene {

// Loads a glTF asset. Throws LoadError on anything invalid and never returns a partial scene:
// every accessor, bufferView, buffer, index and reference is range-checked before it is read.
//
// Supported: node hierarchy (matrix or TRS), all seven primitive modes (strips, fans and line
// loops converted to triangle, line or point lists: Primitive::topology), POSITION / NORMAL / TANGENT / TEXCOORD_0/1 / COLOR_0, sparse accessors,
// u8/u16/u32 indices, metallic-roughness materials, samplers, cameras, skins (JOINTS_0/1,
// WEIGHTS_0/1: up to 8 influences), morph targets (POSITION / NORMAL / TANGENT), animations
// (LINEAR / STEP / CUBICSPLINE on translation, rotation, scale, weights; animation.h evaluates
// them; cameras and lights stay where the rest pose puts them), and the extensions
// KHR_mesh_quantization, KHR_draco_mesh_compression, KHR_materials_emissive_strength,
// KHR_texture_transform, KHR_lights_punctual, the KHR_materials_* of docs/material-extensions.md,
// and, resolved here at load (docs/gltf-extensions.md), KHR_materials_pbrSpecularGlossiness
// (converted to metallic-roughness), EXT_mesh_gpu_instancing (one Instance per element),
// KHR_node_visibility, KHR_materials_variants (LoadOptions::variant), EXT_texture_webp and
// EXT_ / KHR_meshopt_compression.
//
// Decisions where glTF leaves room:
//  - meshes and materials keep their glTF indices; images do not: an image is created per
//    (glTF image, colour space) the materials need, so an image used as both sRGB and linear is
//    decoded once and stored twice, and images no material uses are dropped with a warning;
//  - POINTS / LINES / LINE_LOOP / LINE_STRIP primitives are skipped with a warning (the mesh
//    stays, possibly empty, so mesh indices are stable);
//  - missing NORMAL: flat normals, triangles un-indexed so each face owns its vertices;
//  - missing TANGENT while the material has a normal map: generated (generate_tangents);
//  - TEXCOORD_n with n >= 2 is ignored with a warning; a texture asking for it is an error;
//  - only the default scene (or scene 0, or all root nodes when there is no scene) is
//    instantiated; cameras and lights exist only where a node of that scene places them;
//  - a node reachable twice (cycle or two parents) is an error; so is a cycle anywhere in the
//    node hierarchy (a cyclic skeleton included), a joint or target index out of range, a
//    sampler whose times are not strictly increasing or whose output count does not match;
//  - every node is kept in Scene::nodes (animation recomputes world matrices from them).
struct LoadOptions {
    // What the loaded scene may occupy in memory (vertices, indices, decoded images, and each
    // decoding temporary beside them), checked before each allocation: an asset over it is a
    // LoadError naming what did not fit. hm_render --memory-budget MiB.
    uint64_t memory_budget = kDefaultMemoryBudget;
    // KHR_materials_variants: the variant (by name) whose mapped materials the primitives get;
    // empty: none, every primitive keeps its own material. A name the file lacks is a LoadError
    // listing the file's variants (Scene::variants). hm_render --variant NAME.
    std::string variant;
};

Scene load_gltf(const std::filesystem::path& path, const LoadOptions& options = {});

// The same from bytes already in memory (fuzzing, archives). `path` stands in for the file:
// its name is used in messages, its extension (.glb) and the bytes decide GLB or JSON, and
// external buffers / images are resolved relative to its parent directory.
Scene load_gltf_from_memory(std::span<const uint8_t> bytes, const std::filesystem::path& path, const LoadOptions& options = {});

// The extensions load_gltf understands; anything else in extensionsRequired is a LoadError.
bool is_supported_gltf_extension(std::string_view name);

}  // namespace hm::scene
