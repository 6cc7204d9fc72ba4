// Shared body of the two prepass fragment shaders: world-space shading normal (normal map
// applied) into RGB10A2 (alpha: thin sheet or not) and perceptual roughness into R8.
#ifndef HM_PREPASS_OUTPUT_GLSL
#define HM_PREPASS_OUTPUT_GLSL

#include "normal.glsl"

layout(location = 0) in vec2 v_uv;
layout(location = 1) flat in uint v_material;
layout(location = 2) in vec2 v_uv1;
layout(location = 3) in vec3 v_normal;
layout(location = 4) in vec4 v_tangent;

layout(location = 0) out vec4 out_normal;
layout(location = 1) out float out_roughness;

void hm_write_prepass(GPUMaterialData m, HmUvInputs uvs) {
    vec3 N = hm_normalize(v_normal);
    if ((m.flags & MATERIAL_DOUBLE_SIDED) != 0u && !gl_FrontFacing) N = -N;
    if ((m.flags & MATERIAL_HAS_NORMAL_MAP) != 0u)
        N = hm_perturb_normal(N, v_tangent, hm_sample_normal(m, hm_material_uv(v_material, TEX_NORMAL, uvs)));
    // Alpha: 1 for a closed surface, 1/3 for a double-sided one, which GTAO takes for a thin
    // sheet (an open surface with nothing behind it: it occludes only its own angle, no column).
    out_normal = vec4(fma(N, vec3(0.5), vec3(0.5)), (m.flags & MATERIAL_DOUBLE_SIDED) != 0u ? 1.0 / 3.0 : 1.0);
    out_roughness = clamp(hm_sample(metallic_roughness_tex, hm_material_uv(v_material, TEX_METALLIC_ROUGHNESS, uvs)).g * m.roughness_factor, 0.0, 1.0);
}

#endif
