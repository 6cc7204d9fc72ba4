// The CPU-side scene: plain data that loaders (glTF, built-in scenes) produce and the renderer
// uploads. Nothing here knows about the RHI or any GPU API; every index is an index into one of
// the Scene's vectors, and -1 always means "none / use the default".
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_precision.hpp>

namespace hm::scene {

// Thrown by every loader in this module. The message always starts with the file name and then
// names the object and the problem ("scene.glb: accessor 3 (POSITION of mesh 'Cube' primitive
// 0) reads bytes 0..960 of a 480-byte bufferView"), so it can be shown to a user unchanged.
// The scene loader's default memory budget (gltf.h, LoadOptions).
inline constexpr uint64_t kDefaultMemoryBudget = 2ull << 30;
// What the renderer allocates for what a scene holds, which the glTF loader charges to the memory
// budget before it makes the nodes, instances and materials (docs/reliability.md). The sizes are
// the renderer's GPU structs (renderer/foundations gpu_data.h, gpu_cull.cpp and rhi's
// DrawIndexedIndirectArgs: static_asserts there tie them to these numbers, and
// tests/renderer/layout_test.cpp checks the structs against the shaders' SPIR-V reflection).
namespace render_cost {
// Per (instance, primitive) record: the instance buffer (GPUInstanceData) ...
inline constexpr uint64_t kInstanceRecord = 128;
// ... the upload's CPU lists: its sort item, index and staging record, and the culling bounds
// kept (with their copy): an upper bound, static_asserted in gpu_scene.cpp.
inline constexpr uint64_t kInstanceCpu = 256;
// GPU culling (gpu_cull.h), allocated for an upper bound of its views: a box per record
// (instance_cull.comp Box), a slot of the visible list per record and view, per cluster (at
// most kCullClusterSize instances of one draw) its Cluster, the union Box of its instances and an indirect draw record per
// view, and two counters per view.
inline constexpr uint64_t kCullBox = 32, kCullSlot = 4, kCullCluster = 32, kDrawRecord = 20, kCullCounters = 8;
inline constexpr uint64_t kCullClusterSize = 64;
// The views: the camera, kCascadeViews with a directional light, a layer per spot light and six
// per point light, at most kPunctualShadowLayers.
inline constexpr uint64_t kCascadeViews = 4, kPunctualShadowLayers = 24;
// Per material: GPUMaterialData, GPUTextureTransforms, GPUMaterialExt, GPUExtTextureTransforms
// (80 + 160 + 176 + 480), and a descriptor for each of its 5 + 15 texture slots, in its groups
// or the bindless array (kTextureDescriptor: an upper bound of a sampled-image descriptor).
inline constexpr uint64_t kMaterialRecords = 896, kMaterialTextureSlots = 20, kTextureDescriptor = 64;
}  // namespace render_cost

class LoadError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// One interleaved vertex, exactly as uploaded. The layout is shared with the vertex input
// description of the renderer's pipelines, hence the size assert.
struct Vertex {
    glm::vec3 position{0.0f};
    glm::vec3 normal{0.0f, 0.0f, 1.0f};
    // xyz = tangent, w = bitangent handedness (+1 or -1). All zero when the source had no
    // tangents and none could be generated (no UVs, zero UV area): the shader's degenerate-tangent
    // guard detects the zero vector and falls back to a TBN built from the normal alone.
    glm::vec4 tangent{0.0f};
    glm::vec2 uv0{0.0f};
    glm::vec2 uv1{0.0f};
    glm::vec4 color{1.0f};
};
static_assert(sizeof(Vertex) == 72, "Vertex is uploaded as-is; the pipelines' vertex layout assumes 72 bytes");
static_assert(offsetof(Vertex, normal) == 12 && offsetof(Vertex, tangent) == 24 && offsetof(Vertex, uv0) == 40 &&
                  offsetof(Vertex, uv1) == 48 && offsetof(Vertex, color) == 56,
              "Vertex attribute offsets are part of the pipelines' vertex layout");

enum class ColorSpace { Srgb, Linear };

// A decoded image. Storage is always 4 channels (RGBA) so uploads need no per-image swizzle;
// `channels` records how many channels the source file actually had (1..4), for diagnostics
// and format choices. Rows are kept in file order: row 0 is the top of the image, which is
// v = 0 in glTF's texture convention, so nothing is ever flipped.
struct Image {
    uint32_t width = 0;
    uint32_t height = 0;
    uint32_t channels = 4;
    bool hdr = false;
    // Set by how materials use the image: base colour and emissive are sRGB, everything else
    // linear. The glTF loader duplicates an image that is used both ways, so each Image has
    // exactly one colour space (see load_gltf).
    ColorSpace color_space = ColorSpace::Linear;
    std::vector<uint8_t> rgba8;  // width * height * 4 bytes, when !hdr
    std::vector<float> rgba32f;  // width * height * 4 floats, when hdr
    std::string source;          // file path or "embedded image N", for messages

    bool srgb() const { return color_space == ColorSpace::Srgb; }
};

// KHR_texture_transform. The shader applies it: uv' = matrix() * vec3(uv, 1).
struct TextureTransform {
    glm::vec2 offset{0.0f};
    glm::vec2 scale{1.0f};
    float rotation = 0.0f;        // radians, counter-clockwise in UV space as the extension defines
    std::optional<int> texcoord;  // the extension's override, already folded into TextureRef::texcoord

    bool is_identity() const { return offset == glm::vec2(0.0f) && scale == glm::vec2(1.0f) && rotation == 0.0f; }
    // Translation * Rotation * Scale, in the order the extension specifies.
    glm::mat3 matrix() const;
};

struct TextureRef {
    int image = -1;    // index into Scene::images; -1 = no texture
    int sampler = -1;  // index into Scene::samplers; -1 = the default sampler (see SamplerInfo)
    int texcoord = 0;  // 0 -> Vertex::uv0, 1 -> Vertex::uv1 (transform override applied)
    TextureTransform transform;

    bool valid() const { return image >= 0; }
};

enum class Filter { Nearest, Linear };
enum class MipFilter { None, Nearest, Linear };
enum class Wrap { Repeat, MirroredRepeat, ClampToEdge };

// A default-constructed SamplerInfo is what sampler = -1 means: glTF leaves filters undefined
// when absent, and trilinear + repeat is what viewers (and the reference viewer) use.
struct SamplerInfo {
    Filter mag_filter = Filter::Linear;
    Filter min_filter = Filter::Linear;
    MipFilter mip_filter = MipFilter::Linear;
    Wrap wrap_s = Wrap::Repeat;
    Wrap wrap_t = Wrap::Repeat;
};

enum class AlphaMode { Opaque, Mask, Blend };

// glTF metallic-roughness material, factors and textures as the forward shader consumes them.
// The ratified KHR_materials_* parameters (docs/material-extensions.md). Defaults are each
// extension's own, so a material without an extension reads as the core glTF material; `used`
// names which extensions the file set (an extension whose factor disables it sets no bit).
// Texture channels are each text's: the renderer reads the channel named beside the field.
struct MaterialExtensions {
    enum Bit : uint32_t {
        kIor = 1u << 0,
        kSpecular = 1u << 1,
        kUnlit = 1u << 2,
        kClearcoat = 1u << 3,
        kSheen = 1u << 4,
        kTransmission = 1u << 5,
        kVolume = 1u << 6,
        kDispersion = 1u << 7,
        kIridescence = 1u << 8,
        kAnisotropy = 1u << 9,
        kDiffuseTransmission = 1u << 10,
        kVolumeScatter = 1u << 11,
    };
    uint32_t used = 0;
    float ior = 1.5f;                    // KHR_materials_ior (0 allowed: f0 = 1)
    float specular = 1.0f;               // KHR_materials_specular specularFactor
    glm::vec3 specular_color{1.0f};      // specularColorFactor (may exceed 1)
    TextureRef specular_tex;             // A: specular
    TextureRef specular_color_tex;       // sRGB, RGB: specular colour
    float clearcoat = 0.0f;              // KHR_materials_clearcoat clearcoatFactor
    float clearcoat_roughness = 0.0f;    // clearcoatRoughnessFactor
    TextureRef clearcoat_tex;            // R: clearcoat
    TextureRef clearcoat_roughness_tex;  // G: clearcoat roughness
    TextureRef clearcoat_normal_tex;     // tangent-space normal of the coat
    float clearcoat_normal_scale = 1.0f;
    glm::vec3 sheen_color{0.0f};               // KHR_materials_sheen sheenColorFactor
    float sheen_roughness = 0.0f;              // sheenRoughnessFactor
    TextureRef sheen_color_tex;                // sRGB, RGB: sheen colour
    TextureRef sheen_roughness_tex;            // A: sheen roughness
    float transmission = 0.0f;                 // KHR_materials_transmission transmissionFactor
    TextureRef transmission_tex;               // R: transmission
    float thickness = 0.0f;                    // KHR_materials_volume thicknessFactor (0: thin-walled)
    TextureRef thickness_tex;                  // G: thickness
    float attenuation_distance = 0.0f;         // attenuationDistance; 0 here stands for the text's +infinity
    glm::vec3 attenuation_color{1.0f};         // attenuationColor
    float dispersion = 0.0f;                   // KHR_materials_dispersion (20 / Abbe number)
    float iridescence = 0.0f;                  // KHR_materials_iridescence iridescenceFactor
    TextureRef iridescence_tex;                // R: iridescence
    float iridescence_ior = 1.3f;              // iridescenceIor (the thin film's)
    float iridescence_thickness_min = 100.0f;  // nanometres
    float iridescence_thickness_max = 400.0f;
    TextureRef iridescence_thickness_tex;        // G: mix of min and max thickness
    float anisotropy = 0.0f;                     // KHR_materials_anisotropy anisotropyStrength
    float anisotropy_rotation = 0.0f;            // anisotropyRotation (radians, counter-clockwise from the tangent)
    TextureRef anisotropy_tex;                   // RG: direction in [-1, 1], B: strength
    float diffuse_transmission = 0.0f;           // KHR_materials_diffuse_transmission diffuseTransmissionFactor
    TextureRef diffuse_transmission_tex;         // A: diffuse transmission
    glm::vec3 diffuse_transmission_color{1.0f};  // diffuseTransmissionColorFactor
    TextureRef diffuse_transmission_color_tex;   // sRGB, RGB: colour of the transmitted light
    glm::vec3 multiscatter_color{0.0f};          // KHR_materials_volume_scatter multiscatterColorFactor
    TextureRef multiscatter_color_tex;           // sRGB, RGB: multi-scatter albedo at the entry point
    float scatter_anisotropy = 0.0f;             // scatterAnisotropy: Henyey-Greenstein g in [-1, 1]
};

struct Material {
    std::string name;
    glm::vec4 base_color_factor{1.0f};
    float metallic = 1.0f;
    float roughness = 1.0f;
    glm::vec3 emissive{0.0f};
    float emissive_strength = 1.0f;  // KHR_materials_emissive_strength
    float normal_scale = 1.0f;
    float occlusion_strength = 1.0f;
    AlphaMode alpha_mode = AlphaMode::Opaque;
    float alpha_cutoff = 0.5f;
    bool double_sided = false;
    TextureRef base_color;          // sRGB image
    TextureRef metallic_roughness;  // linear; G = roughness, B = metallic
    TextureRef normal;              // linear, tangent space
    TextureRef occlusion;           // linear; R = occlusion
    TextureRef emissive_tex;        // sRGB image
    MaterialExtensions ext;
};

// One glTF morph target of a primitive: per-vertex deltas added with the node's weight. An
// attribute the target does not move is empty.
struct MorphTarget {
    std::vector<glm::vec3> position, normal, tangent;
};

// What a primitive's indices make. The loader turns glTF's seven modes into these three lists:
// strips and fans into triangles, strips and loops into line segments (glTF 2.0, "Topology types").
enum class Topology : uint8_t { Triangles, Lines, Points };
const char* to_string(Topology t);

struct Primitive {
    std::vector<Vertex> vertices;
    // Always filled, a list of `topology` (3, 2 or 1 per primitive): non-indexed sources get
    // 0..n-1 so the renderer has one path.
    std::vector<uint32_t> indices;
    Topology topology = Topology::Triangles;
    // Points and lines without NORMAL: drawn without lighting as base colour + emissive (glTF
    // 2.0, "Point and Line Materials"); their normals stay zero. Triangles never are.
    bool unlit = false;
    int material = -1;           // index into Scene::materials; -1 = the renderer's default material
    glm::vec3 bounds_min{0.0f};  // object space
    glm::vec3 bounds_max{0.0f};
    // Skinning (JOINTS_0/WEIGHTS_0, and JOINTS_1/WEIGHTS_1 for influences 5..8): one entry per
    // vertex, or empty for a primitive that is not skinned. Joint values index the skin's joints.
    std::vector<glm::u16vec4> joints0, joints1;
    std::vector<glm::vec4> weights0, weights1;
    std::vector<MorphTarget> targets;  // empty: no morph targets
};

struct Mesh {
    std::string name;
    std::vector<Primitive> primitives;
    std::vector<float> weights;  // default morph weights (one per target; empty = all zero)
};

// The node hierarchy flattened: one entry per node that references a mesh, with all parent
// transforms applied. A negative determinant means the instance is mirrored and the renderer
// must flip its front-face winding.
struct Instance {
    int mesh = -1;
    glm::mat4 world{1.0f};
    int node = -1;               // the Scene::nodes entry that places it; -1 for built-in scenes without nodes
    int skin = -1;               // Scene::skins; the world matrix is then unused (glTF: joints place the mesh)
    std::vector<float> weights;  // morph weights of the last evaluate() (the node's rest weights after loading)
    // EXT_mesh_gpu_instancing: the instance's own Translation * Rotation * Scale, applied before
    // the node's: world = node world * instance_transform. Identity for a plain mesh node.
    glm::mat4 instance_transform{1.0f};
    // KHR_node_visibility of the last evaluate(): false while its node or an ancestor is hidden.
    // Only a subtree whose visibility is animated keeps hidden instances (the loader drops a
    // statically hidden one); every consumer (bounds, draws, the path tracer) skips them.
    bool visible = true;
};

// The node hierarchy as the file has it, kept so animation (animation.h) can recompute world
// matrices: `instances` is derived from it. Built-in scenes have no nodes.
struct Node {
    std::string name;
    int parent = -1;
    std::vector<int> children;
    int mesh = -1;
    int skin = -1;
    // Local transform: a matrix when the file gave one (glTF forbids animating such a node),
    // else translation * rotation * scale.
    bool has_matrix = false;
    glm::mat4 matrix{1.0f};
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // w, x, y, z (glm order)
    glm::vec3 scale{1.0f};
    std::vector<float> weights;  // morph weights: the node's, else the mesh's, else empty
    glm::mat4 world{1.0f};       // of the last evaluate() (the rest pose after loading)
    bool in_scene = false;       // reached from the default scene's roots
    // KHR_node_visibility's own `visible` (the animatable property): false hides this node and
    // its descendants, so the loader makes no instances or lights for them (cameras stay),
    // unless a KHR_animation_pointer channel animates it: then they are kept, hidden
    // (Instance::visible and the lights' `visible`), and evaluate() shows and hides them.
    bool visible = true;
};

struct Skin {
    std::string name;
    std::vector<int> joints;                // node indices
    std::vector<glm::mat4> inverse_bind;    // one per joint (identity when the file has none)
    std::vector<glm::mat4> joint_matrices;  // world(joint) * inverse_bind, of the last evaluate()
};

// Pointer: KHR_animation_pointer, a property the channel's PointerTarget names (the node paths
// of a pointer become the four node paths, so only non-node properties are Pointer).
// Visibility: /nodes/i/extensions/KHR_node_visibility/visible (a boolean: one value per key,
// 0 false, anything else true; STEP only).
enum class AnimationPath { Translation, Rotation, Scale, Weights, Pointer, Visibility };

// What a KHR_animation_pointer channel animates: a material, light or camera property of the
// glTF object model that the renderer reads (docs/material-extensions.md lists them).
enum class PointerProperty : uint8_t {
    MaterialBaseColorFactor,    // float4 /materials/i/pbrMetallicRoughness/baseColorFactor
    MaterialMetallicFactor,     // float
    MaterialRoughnessFactor,    // float
    MaterialEmissiveFactor,     // float3 /materials/i/emissiveFactor
    MaterialEmissiveStrength,   // float  .../extensions/KHR_materials_emissive_strength/emissiveStrength
    MaterialAlphaCutoff,        // float
    MaterialNormalScale,        // float  /materials/i/normalTexture/scale
    MaterialOcclusionStrength,  // float  /materials/i/occlusionTexture/strength
    LightColor,                 // float3 /extensions/KHR_lights_punctual/lights/i/color
    LightIntensity,             // float
    LightRange,                 // float (point and spot lights that define it)
    LightSpotInnerConeAngle,    // float
    LightSpotOuterConeAngle,    // float
    CameraYfov,                 // float  /cameras/i/perspective/yfov
    CameraAspectRatio,          // float  (defined in the file)
    CameraZnear,                // float  perspective or orthographic
    CameraZfar,                 // float  (defined in the file)
    CameraXmag,                 // float  /cameras/i/orthographic/xmag
    CameraYmag,                 // float
    MaterialExtension,          // float or float3 /materials/i/extensions/KHR_materials_*/<factor> (field: the row)
    // float2 offset / scale, float rotation: /materials/i/<textureInfo>/extensions/KHR_texture_transform/<key>
    // (field: texture_transform_field(); animation.h's material_texture() names the textures)
    MaterialTextureTransform,
};
struct PointerTarget {
    PointerProperty property = PointerProperty::MaterialBaseColorFactor;
    int index = -1;           // the glTF material, light or camera index
    int field = -1;           // MaterialExtension: the row of the factor table (scene/src/material_fields.h)
    std::string pointer;      // as written in the file, for messages
    std::vector<float> rest;  // the property's value as loaded (evaluate() restores it)
};
enum class Interpolation { Linear, Step, CubicSpline };

struct AnimationSampler {
    std::vector<float> input;   // key times in seconds, strictly increasing
    std::vector<float> output;  // per key `components` floats; CUBICSPLINE: in-tangent, value, out-tangent
    int components = 0;         // 3 translation/scale, 4 rotation, morph target count for weights
    Interpolation interpolation = Interpolation::Linear;
};

struct AnimationChannel {
    int sampler = -1;
    int node = -1;  // -1 for AnimationPath::Pointer
    AnimationPath path = AnimationPath::Translation;
    PointerTarget pointer;  // AnimationPath::Pointer only
};

struct Animation {
    std::string name;
    std::vector<AnimationSampler> samplers;
    std::vector<AnimationChannel> channels;
    float start = 0.0f;  // the earliest and latest key time of its samplers
    float end = 0.0f;
};

struct DirectionalLight {
    glm::vec3 direction{0.0f, -1.0f, 0.0f};  // world space, unit, from the light toward the scene
    glm::vec3 color{1.0f};
    float intensity = 1.0f;  // lux
    bool casts_shadows = true;
    int node = -1;        // the Scene::nodes entry that places it (-1: built-in); animation.h's evaluate() re-places it
    int gltf_light = -1;  // its KHR_lights_punctual index (animation pointers name lights by it)
    bool visible = true;  // KHR_node_visibility of its node (animated): false lights nothing
};

enum class PunctualLightType { Point, Spot };

// KHR_lights_punctual point and spot lights (rendered, culled and shadowed: docs/lights.md).
struct PunctualLight {
    std::string name;
    PunctualLightType type = PunctualLightType::Point;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, -1.0f};  // spot only: world space, unit
    glm::vec3 color{1.0f};
    float intensity = 1.0f;   // candela
    float range = 0.0f;       // 0 = infinite
    float inner_cone = 0.0f;  // radians
    float outer_cone = 0.7853982f;
    int node = -1;        // the Scene::nodes entry that places it (-1: built-in); evaluate() re-places it
    int gltf_light = -1;  // its KHR_lights_punctual index (animation pointers name lights by it)
    bool visible = true;  // KHR_node_visibility of its node (animated): false lights nothing
};

struct Camera {
    std::string name;
    bool perspective = true;
    float yfov = 0.8f;    // radians, perspective only
    float aspect = 0.0f;  // 0 = unknown: use the viewport's
    float znear = 0.1f;
    float zfar = 0.0f;  // 0 = infinite (perspective only; orthographic always has a far plane)
    float xmag = 1.0f;  // orthographic half extents
    float ymag = 1.0f;
    glm::mat4 world{1.0f};  // camera-to-world; the camera looks down its local -Z, +Y up
    int node = -1;          // the Scene::nodes entry that places it (-1: built-in); evaluate() re-places it
    int gltf_camera = -1;   // its glTF camera index (animation pointers name cameras by it)
};

struct Environment {
    std::string path;
    Image equirect;  // hdr, equirectangular, row 0 = up (+Y)
    float intensity = 1.0f;
    float rotation = 0.0f;  // radians about +Y
    // Seen by the camera (the skybox, and the path tracer's camera rays that leave the scene).
    // False: it only lights the scene, and the background colour is seen instead (the built-in
    // neutral environment).
    bool visible = true;
};

struct Scene {
    std::string name;
    std::vector<Mesh> meshes;
    std::vector<Material> materials;
    std::vector<Image> images;
    std::vector<SamplerInfo> samplers;
    std::vector<Instance> instances;
    std::vector<Node> nodes;
    std::vector<Skin> skins;
    std::vector<Animation> animations;
    std::vector<DirectionalLight> directional_lights;
    std::vector<PunctualLight> punctual_lights;
    std::vector<Camera> cameras;
    std::optional<Environment> environment;
    // KHR_materials_variants: the file's variant names, in order (LoadOptions::variant picks one).
    std::vector<std::string> variants;
    glm::vec3 bounds_min{0.0f};  // world space, over all instances; both 0 for an empty scene
    glm::vec3 bounds_max{0.0f};
    // Things that were loaded with a documented fallback (skipped line primitives, unused images,
    // unknown optional extensions...). Never empty silently: every fallback adds a line here.
    std::vector<std::string> warnings;
};

// Recomputes every primitive's object-space bounds and the scene's world bounds (the eight
// transformed corners of each instance's primitive boxes).
void compute_bounds(Scene& scene);

}  // namespace hm::scene
