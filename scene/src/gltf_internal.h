// Shared state of one load_gltf call, split over gltf.cpp (files, nodes, lights, cameras),
// gltf_accessor.cpp (validated buffer reads), gltf_material.cpp and gltf_mesh.cpp.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "gltf_nodes.h"
#include "hm/scene/scene.h"

namespace hm::scene::gltf_detail {

struct Context {
    std::string file;                // the asset's file name, prefix of every message
    std::filesystem::path base_dir;  // where relative URIs resolve
    const tinygltf::Model* model = nullptr;
    const GltfNodes* nodes = nullptr;  // the file's nodes (tinygltf's model has none: gltf_nodes.h)
    Scene* scene = nullptr;

    uint64_t memory_budget = kDefaultMemoryBudget;  // LoadOptions::memory_budget
    int variant = -1;                               // KHR_materials_variants: LoadOptions::variant's index, -1 none
    mutable uint64_t charged = 0;                   // bytes of scene content so far
    // EXT_ / KHR_meshopt_compression bufferViews decoded so far (gltf_meshopt.cpp), by index.
    mutable std::map<int, std::vector<uint8_t>> decoded_views;

    [[noreturn]] void fail(const std::string& what) const { throw LoadError(file + ": " + what); }
    void warn(const std::string& what) const { scene->warnings.push_back(file + ": " + what); }
    // Counts `bytes` the scene will keep against the memory budget; fails naming `what` when
    // they do not fit. Called before the allocation.
    void charge(uint64_t bytes, const std::string& what) const {
        fits(bytes, what);
        charged += bytes;
    }
    // A number of the file as a float, failing (naming `what`) when it is not finite or beyond
    // float's range: converting such a double is undefined behaviour (UBSan found one).
    float to_float(double d, const std::string& what) const {
        if (!(std::fabs(d) <= double(std::numeric_limits<float>::max())))
            fail(what + " is " + std::to_string(d) + ", not a finite number within float's range");
        return float(d);
    }
    // A JSON value used as an index: an integral number in 0..INT_MAX (tinygltf's
    // GetNumberAsInt casts whatever double it holds, 1.8e19 included).
    int to_index(const tinygltf::Value& v, const std::string& what) const {
        const double d = v.IsNumber() ? v.GetNumberAsDouble() : -1.0;
        if (!(d >= 0.0 && d <= double(std::numeric_limits<int>::max()) && d == std::floor(d)))
            fail(what + " is not an index (an integer in 0.." + std::to_string(std::numeric_limits<int>::max()) + ")");
        return int(d);
    }
    // The same for a temporary that is freed again: it must fit beside what is kept.
    void fits(uint64_t bytes, const std::string& what) const {
        if (bytes > memory_budget || charged > memory_budget - bytes)
            fail(what + " needs " + std::to_string(bytes >> 20) + " MiB (" + std::to_string(bytes) + " bytes) beside the " +
                 std::to_string(charged >> 20) + " MiB (" + std::to_string(charged) + " bytes) already loaded, over the memory budget of " +
                 std::to_string(memory_budget >> 20) + " MiB (" + std::to_string(memory_budget) + " bytes, --memory-budget)");
    }
};

// "mesh 'Cube'" or "mesh 3" when unnamed; the same for the other named objects.
std::string label(const char* kind, int index, std::string_view name);

// The bytes of a bufferView, after checking the view lies inside its buffer; for a view with
// EXT_ / KHR_meshopt_compression, the decoded bytes (decoded once, on first use).
std::span<const uint8_t> buffer_view_bytes(const Context& ctx, int view, const std::string& what);
// The view's meshopt extension object and its name, or nullptr (gltf_meshopt.cpp).
const tinygltf::Value* meshopt_extension(const tinygltf::BufferView& bv, const char** name);
std::span<const uint8_t> meshopt_view_bytes(const Context& ctx, int view, const std::string& what);

// Which normalisations an attribute accepts (core glTF plus KHR_mesh_quantization).
enum class AttributeRules {
    Position,    // float, or any byte/short (normalized or not)
    Direction,   // float, or normalized signed byte/short (NORMAL, TANGENT)
    Texcoord,    // float, or any byte/short (normalized or not)
    Color,       // float, or normalized unsigned byte/short (also WEIGHTS_n)
    Joints,      // unsigned byte/short, not normalized (JOINTS_n)
    Float,       // float only (animation times, translation and scale outputs)
    Normalized,  // float, or any normalized byte/short (rotation and weights outputs)
    Boolean,     // unsigned byte, not normalized (KHR_animation_pointer booleans: 0 false, else true)
};

// Reads `components` floats per element of accessor `index` (type must match), applying glTF's
// normalisation and sparse substitution. An accessor without a bufferView reads zeros (plus
// sparse values) as the spec says. `what` describes the use for messages
// ("POSITION of mesh 'Cube' primitive 0").
std::vector<float> read_float_accessor(const Context& ctx, int index, int components, AttributeRules rules, const std::string& what);
// A MAT4 FLOAT accessor (inverseBindMatrices), column-major like glTF.
std::vector<glm::mat4> read_mat4_accessor(const Context& ctx, int index, const std::string& what);
// For COLOR_0, whose accessor may be VEC3 or VEC4: returns the accessor's component count.
int accessor_components(const Context& ctx, int index, const std::string& what);
size_t accessor_count(const Context& ctx, int index, const std::string& what);

// Reads an index accessor (SCALAR u8/u16/u32) and checks every value is < vertex_count.
std::vector<uint32_t> read_index_accessor(const Context& ctx, int index, size_t vertex_count, const std::string& what);

// Fills scene.materials (1:1 with glTF), scene.samplers (1:1) and scene.images (per use).
void convert_materials(const Context& ctx);
// Fills scene.meshes (1:1 with glTF). Needs the materials for tangent generation.
void convert_meshes(const Context& ctx);
// Fills scene.skins (1:1) and scene.animations (1:1), after the nodes (gltf_animation.cpp).
void convert_skins(const Context& ctx);
void convert_animations(const Context& ctx);

}  // namespace hm::scene::gltf_detail
