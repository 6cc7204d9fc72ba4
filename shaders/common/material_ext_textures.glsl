// The KHR_materials_* extensions' textures (forward_ext_tex.frag: forward.frag with
// HM_MATERIAL_EXT_TEXTURES): set 3, one bind group per material that names at least one of them
// (on the bindless path the scene's texture array instead, see HM_BINDLESS below)
// (C++: GpuScene::material_ext_texture_group, layout material_ext_texture_layout_desc() in
// renderer/foundations/include/hm/renderer/gpu_data.h, checked by tests/renderer/layout_test.cpp). A
// material without them keeps forward_ext.frag (or forward.frag) and binds no set 3.
// Fifteen textures (stand-ins, white or a flat normal, in the slots it does not use; the shader
// never samples those: GPUMaterialExt.textures has a bit per slot it uses) and, at binding 15,
// their KHR_texture_transform rows and texCoord (GPUExtTextureTransforms, one per material).
// docs/material-extensions.md lists the channels and the texture-unit count.
#ifndef HM_MATERIAL_EXT_TEXTURES_GLSL
#define HM_MATERIAL_EXT_TEXTURES_GLSL

#include "bindings.glsl"
#include "material_ext_texture_values.glsl"

#ifdef HM_BINDLESS
// The bindless path: the textures are elements of the scene's texture array (set 1,
// bindings.glsl) that the material's extension record names (GPUMaterialExt.texture_slots:
// slot t in the 16-bit half t % 2 of word t / 2); set 3 holds only the transforms, one group
// for the scene. The ext_*_tex names below are never declared: HM_EXT_TEXEL ignores them.
uint hm_ext_texture_slot(uint material, uint slot) {
    return (material_ext[material].texture_slots[slot >> 3u][(slot >> 1u) & 3u] >> (16u * (slot & 1u))) & 0xffffu;
}
#else
layout(set = 3, binding = 0) uniform sampler2D ext_specular_tex;
layout(set = 3, binding = 1) uniform sampler2D ext_specular_color_tex;
layout(set = 3, binding = 2) uniform sampler2D ext_clearcoat_tex;
layout(set = 3, binding = 3) uniform sampler2D ext_clearcoat_roughness_tex;
layout(set = 3, binding = 4) uniform sampler2D ext_clearcoat_normal_tex;
layout(set = 3, binding = 5) uniform sampler2D ext_sheen_color_tex;
layout(set = 3, binding = 6) uniform sampler2D ext_sheen_roughness_tex;
layout(set = 3, binding = 7) uniform sampler2D ext_transmission_tex;
layout(set = 3, binding = 8) uniform sampler2D ext_thickness_tex;
layout(set = 3, binding = 9) uniform sampler2D ext_iridescence_tex;
layout(set = 3, binding = 10) uniform sampler2D ext_iridescence_thickness_tex;
layout(set = 3, binding = 11) uniform sampler2D ext_anisotropy_tex;
layout(set = 3, binding = 12) uniform sampler2D ext_diffuse_transmission_tex;
layout(set = 3, binding = 13) uniform sampler2D ext_diffuse_transmission_color_tex;
layout(set = 3, binding = 14) uniform sampler2D ext_multiscatter_color_tex;
#endif
layout(set = 3, binding = 15, std430) readonly buffer ExtTextureTransformBuffer { GPUExtTextureTransforms ext_uv_transforms[]; };

// Set-3 texture `tex` (slot `slot`) through its transform, with explicit gradients as the
// material textures (bindings.glsl).
#define HM_EXT_ROW(slot, k) ext_uv_transforms[material].rows[2u * (slot) + (k)]
#ifdef HM_BINDLESS
#define HM_EXT_TEXEL(tex, slot, fallback) \
    hm_sample(hm_material_texture(hm_ext_texture_slot(material, slot)), hm_transform_uv(HM_EXT_ROW(slot, 0u), HM_EXT_ROW(slot, 1u), uvs))
#else
#define HM_EXT_TEXEL(tex, slot, fallback) hm_sample(tex, hm_transform_uv(HM_EXT_ROW(slot, 0u), HM_EXT_ROW(slot, 1u), uvs))
#endif
#include "material_ext_texture_values.glsl"  // again: now with the sampling (hm_ext_textures)

#endif
