// The binding model shared by every pass (C++ side: renderer/foundations/include/hm/renderer/gpu_data.h,
// checked against this file by tests/renderer/layout_test.cpp through SPIR-V reflection).
//   set 0: per-frame data  - global uniforms, instances, materials
//   set 1: one material    - five textures (per-material bind group, created at load)
//   set 2: pass inputs     - intermediate targets of earlier passes (shadow maps, ...)
//   set 3: forward_ext_tex.frag: one material's KHR_materials_* textures (material_ext_textures.glsl,
//          per-material group, only for materials that sample one); the path tracer: its scene
// No descriptor indexing: lavapipe lacks it and llvmpipe GL has 32 texture units, so material
// textures are bound per material group (draws are sorted by material), never per draw.
#ifndef HM_BINDINGS_GLSL
#define HM_BINDINGS_GLSL

#define HM_MAX_DIRECTIONAL_LIGHTS 4
#define HM_MAX_CASCADES 4
// Light grid of the light-cull pass (renderer/passes/light_cull_pass.h): each tile of
// HM_LIGHT_TILE x HM_LIGHT_TILE pixels owns an HM_LIGHT_TILE x HM_LIGHT_TILE block of the R32UI
// grid texture; texel 0 of the block is the tile's true light count, the others its light
// indices. A tile with more lights than the block holds is shaded from the whole list.
#define HM_MAX_PUNCTUAL_SHADOW_LAYERS 24  // spot: one layer, point: six (cube faces)
#define HM_LIGHT_TILE 16
#define HM_LIGHT_TILE_CAPACITY (HM_LIGHT_TILE * HM_LIGHT_TILE - 1)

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
#define DEBUG_BENT_NORMALS 11
#define DEBUG_SPECULAR_OCCLUSION 12
#define DEBUG_CONTACT_SHADOWS 13
#define DEBUG_SHADOW_VISIBILITY 14
#define DEBUG_IMAGE_LIGHT 15

// Feature flags (GlobalUBO.feature_flags).
#define FEATURE_SHADOWS (1u << 0)
#define FEATURE_IBL (1u << 1)
#define FEATURE_AO (1u << 2)
#define FEATURE_CONTACT_SHADOWS (1u << 3)
#define FEATURE_MULTISCATTER (1u << 4)
#define FEATURE_MULTISCATTER_DIRECT (1u << 6)
#define FEATURE_IBL_ROUGH_FRESNEL (1u << 7)
#define FEATURE_IRIDESCENCE_VIEW (1u << 8)
#define FEATURE_MULTISCATTER_FDEZ_AGUERA (1u << 9)
#define FEATURE_PUNCTUAL_SHADOWS (1u << 5)
#define FEATURE_PROBES (1u << 10)  // the diffuse ambient and the reflection scale from the irradiance probe grid (set 2, binding 11)

// Material flags (GPUMaterialData.flags).
#define MATERIAL_DOUBLE_SIDED (1u << 0)
#define MATERIAL_ALPHA_MASK (1u << 1)
#define MATERIAL_HAS_NORMAL_MAP (1u << 2)
#define MATERIAL_NORMAL_BC5 (1u << 3)     // two-channel normal map: rebuild Z
#define MATERIAL_ALPHA_BLEND (1u << 4)    // BLEND: no screen-space AO or contact shadows (not in the prepass)

// Material texture slots (GPUTextureTransforms rows, set 1 bindings).
#define TEX_BASE_COLOR 0u
#define TEX_NORMAL 1u
#define TEX_METALLIC_ROUGHNESS 2u
#define TEX_OCCLUSION 3u
#define TEX_EMISSIVE 4u

struct GPUDirectionalLight {      // 32 bytes
    vec4 direction_intensity;     // xyz: direction the light travels (world), w: illuminance (lux)
    vec4 color_shadow;            // rgb: linear colour, w: 1 if it casts shadows
};

// A KHR_lights_punctual point or spot light (world space, node transform applied).
struct GPUPunctualLight {         // 64 bytes
    vec4 position_range;          // xyz: position, w: range (0 = infinite)
    vec4 direction_type;          // xyz: spot direction (unit, the way the light points), w: 0 point, 1 spot
    vec4 color_intensity;         // rgb: linear colour, w: intensity (candela)
    vec4 cone;                    // x: angle scale, y: angle offset (KHR_lights_punctual), z: first shadow layer this frame (-1 none), w: tan of its layers' half angle
};

struct GPUInstanceData {          // 128 bytes
    mat4 model;
    mat3 normal_matrix;           // std430: three vec4 columns (48 bytes)
    uint material_index;
    float det_sign;               // sign of det(model): flips tangent handedness when mirrored
    uint flags;                   // INSTANCE_* bits
    uint _pad;
};
// A point or line primitive without NORMAL: base colour + emissive, unlit (kInstanceUnlit).
#define INSTANCE_UNLIT (1u << 0)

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
    // The bindless path: indices into the material texture array (set 1), occlusion in the low
    // and emissive in the high 16 bits of the last. The group path: the images (-1: none), unread.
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
    vec4 ibl_sh[9];                         // irradiance SH (L2), cosine lobe folded in
    vec4 ao_params;                         // x: specular occlusion (0 Lagarde, 1 GTSO), y: multi-bounce, z: prefiltered max lod
    vec4 contact_params;                    // x: steps, y: length, z: thickness
    uvec4 punctual;                         // x: punctual light count, y: 1 = light grid valid (cull pass ran), z: tiles in x
    vec4 punctual_shadow_params;            // x: normal offset (texels), y: pcf radius, z: texel size (uv), w: PCF widening of a layer's half-angle tangent
    mat4 punctual_shadow_vp[HM_MAX_PUNCTUAL_SHADOW_LAYERS];  // per layer of the punctual shadow map
} global;

layout(set = 0, binding = 1, std430) readonly buffer InstanceBuffer { GPUInstanceData instances[]; };
layout(set = 0, binding = 2, std430) readonly buffer MaterialBuffer { GPUMaterialData materials[]; };

// KHR_texture_transform and texCoord per material texture (GPUMaterialData is fixed at the
// seed's 80 bytes, so these live beside it, indexed by the same material index). For texture t:
// rows[2t] = (m00, m01, m02, texcoord), rows[2t+1] = (m10, m11, m12, 0): uv' = M * (uv, 1).
struct GPUTextureTransforms {             // 160 bytes
    vec4 rows[10];
};
layout(set = 0, binding = 3, std430) readonly buffer TextureTransformBuffer { GPUTextureTransforms uv_transforms[]; };
// Punctual lights (a one-entry stand-in, never read, when the scene has none: global.punctual.x = 0).
layout(set = 0, binding = 4, std430) readonly buffer PunctualLightBuffer { GPUPunctualLight punctual_lights[]; };

// Level of detail must not depend on anything a helper invocation reads from a storage
// buffer: Mesa 22.3 (lavapipe and llvmpipe) returns wrong values for such reads in helper
// lanes, so implicit derivatives of a transformed uv are garbage wherever a 2x2 quad straddles
// a triangle edge (issue 14, defect 3). Material textures are therefore sampled with explicit
// gradients: the derivatives of the interpolated uv sets, taken once at the top of main() in
// uniform control flow, carried through the transform's linear part per lane.
struct HmUvInputs {
    vec2 uv0, uv1;
    vec2 dx0, dy0, dx1, dy1;
};
// (A macro: bindings.glsl is included by vertex and compute shaders, which have no dFdx.)
#define hm_uv_inputs(uv0, uv1) HmUvInputs((uv0), (uv1), dFdx(uv0), dFdy(uv0), dFdx(uv1), dFdy(uv1))

// The coordinate and gradients one material texture is sampled with.
struct HmTexCoord {
    vec2 uv, dx, dy;
};

// r0, r1: a texture's two transform rows (GPUTextureTransforms layout; r0.w: texCoord). The
// identity transform returns uv exactly (1 * x + 0 * y + 0 in fma form), so untransformed
// materials are unaffected.
HmTexCoord hm_transform_uv(vec4 r0, vec4 r1, HmUvInputs in_uv) {
    bool set1 = r0.w > 0.5;
    vec2 uv = set1 ? in_uv.uv1 : in_uv.uv0;
    vec2 dx = set1 ? in_uv.dx1 : in_uv.dx0;
    vec2 dy = set1 ? in_uv.dy1 : in_uv.dy0;
    precise float u = fma(r0.x, uv.x, fma(r0.y, uv.y, r0.z));
    precise float v = fma(r1.x, uv.x, fma(r1.y, uv.y, r1.z));
    precise vec2 gx = vec2(fma(r0.x, dx.x, r0.y * dx.y), fma(r1.x, dx.x, r1.y * dx.y));
    precise vec2 gy = vec2(fma(r0.x, dy.x, r0.y * dy.y), fma(r1.x, dy.x, r1.y * dy.y));
    return HmTexCoord(vec2(u, v), gx, gy);
}

HmTexCoord hm_material_uv(uint material, uint tex, HmUvInputs in_uv) {
    return hm_transform_uv(uv_transforms[material].rows[2u * tex], uv_transforms[material].rows[2u * tex + 1u], in_uv);
}

#define hm_sample(tex_sampler, tc) textureGrad(tex_sampler, (tc).uv, (tc).dx, (tc).dy)

#ifdef HM_BINDLESS
// The bindless path (BindingPath::Bindless, issue 31): every material texture of the scene in
// one partially bound array (set 1, bound once per pass), selected by the material's indices
// (GPUMaterialData: base colour, normal, metallic-roughness, occlusion | emissive << 16; a
// slot without a texture holds a stand-in's index, so every index is valid). The five names
// the shaders sample stay, as the array elements of the fragment's material (v_material).
#extension GL_EXT_nonuniform_qualifier : require
layout(set = 1, binding = 0) uniform sampler2D material_textures[];
ivec4 hm_texture_slots(uint m) {
    return ivec4(materials[m].base_color_tex, materials[m].normal_tex, materials[m].metallic_roughness_tex,
                 materials[m].occlusion_emissive_tex);
}
#define hm_material_texture(slot) material_textures[nonuniformEXT(slot)]
#define base_color_tex hm_material_texture(hm_texture_slots(v_material).x)
#define normal_tex hm_material_texture(hm_texture_slots(v_material).y)
#define metallic_roughness_tex hm_material_texture(hm_texture_slots(v_material).z)
#define occlusion_tex hm_material_texture(hm_texture_slots(v_material).w & 0xffff)
#define emissive_tex hm_material_texture(hm_texture_slots(v_material).w >> 16)
#else
layout(set = 1, binding = 0) uniform sampler2D base_color_tex;
layout(set = 1, binding = 1) uniform sampler2D normal_tex;
layout(set = 1, binding = 2) uniform sampler2D metallic_roughness_tex;
layout(set = 1, binding = 3) uniform sampler2D occlusion_tex;
layout(set = 1, binding = 4) uniform sampler2D emissive_tex;
#endif

// Tangent-space normal of a material: RGB-encoded, or two-channel BC5 with Z rebuilt.
// (Defined here because it needs the material textures; the decoders live in normal.glsl.)
#define hm_sample_normal(m, tc) \
    (((m).flags & MATERIAL_NORMAL_BC5) != 0u ? hm_decode_normal_bc5(hm_sample(normal_tex, (tc)).rg, (m).normal_scale) \
                                            : hm_decode_normal_rgb(hm_sample(normal_tex, (tc)).rgb, (m).normal_scale))

// Pass inputs (set 2). Each pass's set-2 layout holds only the bindings it uses.
layout(set = 2, binding = 0) uniform sampler2DArrayShadow shadow_map;  // forward: one layer per cascade
layout(set = 2, binding = 1) uniform sampler2D hdr_color;              // tonemapping
layout(set = 2, binding = 2) uniform samplerCube skybox_cube;          // skybox
layout(set = 2, binding = 3) uniform samplerCube prefiltered_env;      // forward: GGX-prefiltered mips
layout(set = 2, binding = 4) uniform sampler2D brdf_lut;               // forward: split-sum DFG (RG)
layout(set = 2, binding = 5) uniform sampler2D ao_bent;                // forward: rgb bent normal (0.5 + 0.5 n), a: AO
layout(set = 2, binding = 6) uniform sampler2D contact_shadow;         // forward: r: contact visibility
layout(set = 2, binding = 7) uniform usampler2D light_grid;            // forward: the light-cull pass's tile lists
layout(set = 2, binding = 8) uniform sampler2DArrayShadow punctual_shadow_map;  // forward: spot and point (cube face) layers

#endif
