// The binding model shared by every pass (C++ side: renderer/include/hm/renderer/gpu_data.h,
// checked against this file by tests/renderer/layout_test.cpp through SPIR-V reflection).
//   set 0: per-frame data  - global uniforms, instances, materials
//   set 1: one material    - five textures (per-material bind group, created at load)
//   set 2: pass inputs     - intermediate targets of earlier passes (shadow maps, ...)
// No descriptor indexing: lavapipe lacks it and llvmpipe GL has 32 texture units, so material
// textures are bound per material group (draws are sorted by material), never per draw.
#ifndef HM_BINDINGS_GLSL
#define HM_BINDINGS_GLSL

#define HM_MAX_DIRECTIONAL_LIGHTS 4
#define HM_MAX_CASCADES 4

// Debug render modes (renderer::DebugMode).
#define DEBUG_NONE 0
#define DEBUG_NORMALS 1
#define DEBUG_BASE_COLOR 2
#define DEBUG_METALLIC 3
#define DEBUG_ROUGHNESS 4
#define DEBUG_AO 5
#define DEBUG_SHADOW_CASCADES 6
#define DEBUG_DIFFUSE_ONLY 7
#define DEBUG_SPECULAR_ONLY 8
#define DEBUG_EMISSIVE 9
#define DEBUG_UV 10

// Feature flags (GlobalUBO.feature_flags).
#define FEATURE_SHADOWS (1u << 0)
#define FEATURE_IBL (1u << 1)
#define FEATURE_AO (1u << 2)
#define FEATURE_CONTACT_SHADOWS (1u << 3)

// Material flags (GPUMaterialData.flags).
#define MATERIAL_DOUBLE_SIDED (1u << 0)
#define MATERIAL_ALPHA_MASK (1u << 1)
#define MATERIAL_HAS_NORMAL_MAP (1u << 2)

struct GPUDirectionalLight {      // 32 bytes
    vec4 direction_intensity;     // xyz: direction the light travels (world), w: illuminance (lux)
    vec4 color_shadow;            // rgb: linear colour, w: 1 if it casts shadows
};

struct GPUInstanceData {          // 128 bytes
    mat4 model;
    mat3 normal_matrix;           // std430: three vec4 columns (48 bytes)
    uint material_index;
    float det_sign;               // sign of det(model): flips tangent handedness when mirrored
    uint _pad1, _pad2;
};

struct GPUMaterialData {          // 80 bytes
    vec4 base_color_factor;
    vec4 emissive_factor;         // rgb: emissive colour x KHR_materials_emissive_strength
    float metallic_factor;
    float roughness_factor;
    float normal_scale;
    float occlusion_strength;
    float alpha_cutoff;
    uint flags;
    uint _pad0, _pad1;
    // Texture indices into the scene's texture list (-1: none). The bindless path would index
    // with them; the bound path uses them to know which default texture stands in.
    int base_color_tex, normal_tex, metallic_roughness_tex, occlusion_emissive_tex;
};

layout(set = 0, binding = 0, std140) uniform GlobalUBO {
    mat4 view;
    mat4 projection;
    mat4 view_projection;
    mat4 inv_view_projection;
    vec4 camera_position;                   // xyz world, w: unused
    vec4 screen_size;                       // xy: pixels, zw: 1/pixels
    GPUDirectionalLight lights[HM_MAX_DIRECTIONAL_LIGHTS];
    mat4 cascade_view_projection[HM_MAX_CASCADES];
    vec4 cascade_splits;                    // view-space far distance of each cascade
    vec4 cascade_texel_world;               // world-space size of one shadow texel per cascade
    vec4 shadow_params;                     // x: normal offset (texels), y: pcf radius, z: texel size, w: cascade count
    vec4 ambient;                           // rgb: constant ambient (until IBL), w: unused
    float exposure;
    uint light_count;
    uint debug_mode;
    uint feature_flags;
    float ibl_rotation;                     // radians, around +Y
    float ibl_intensity;
    uint shadow_light;                      // index of the shadow-casting light
    uint tonemap_operator;                  // 0: ACES (Narkowicz), 1: ACES (Hill)
} global;

layout(set = 0, binding = 1, std430) readonly buffer InstanceBuffer { GPUInstanceData instances[]; };
layout(set = 0, binding = 2, std430) readonly buffer MaterialBuffer { GPUMaterialData materials[]; };

layout(set = 1, binding = 0) uniform sampler2D base_color_tex;
layout(set = 1, binding = 1) uniform sampler2D normal_tex;
layout(set = 1, binding = 2) uniform sampler2D metallic_roughness_tex;
layout(set = 1, binding = 3) uniform sampler2D occlusion_tex;
layout(set = 1, binding = 4) uniform sampler2D emissive_tex;

// Pass inputs (set 2). Each pass's set-2 layout holds only the bindings it uses.
layout(set = 2, binding = 0) uniform sampler2DArrayShadow shadow_map;  // forward: one layer per cascade
layout(set = 2, binding = 1) uniform sampler2D hdr_color;              // tonemapping
layout(set = 2, binding = 2) uniform samplerCube skybox_cube;          // skybox

#endif
