#version 460
#extension GL_GOOGLE_include_directive : require
// Numerics harness (tests/numerics): the KHR_materials_iridescence and _anisotropy functions of
// shaders/common/material_ext.glsl over an input grid, and hm_ext_light with both (N = +Z).
// Input per case 7 vec4:
//   0: V.xyz, cos_theta1     1: L.xyz, roughness      2: film IOR, thickness min, max, texel G
//   3: base colour (= base f0 of the film tests), metallic
//   4: anisotropyStrength, cos / sin anisotropyRotation, iridescenceFactor
//   5: tangent (xyz, w)      6: anisotropy texel rgb, 0
// output 7 vec4:
//   0: hm_iridescent_fresnel(1, film, base, thickness, cos_theta1), hm_iridescence_weight(factor, thickness)
//   1: hm_iridescence_sensitivity(2 thickness, (0, pi, 4 pi)), hm_anisotropy_alpha_t(alpha, strength)
//   2: hm_schlick_to_f0(output 0, 0.7, cos_theta1), HmExtSurface.anisotropy
//   3: D_GGX_anisotropic, V_GGX_anisotropic in the frame, both with alpha_t = alpha_b = alpha
//   4: HmExtSurface.aniso_t, hm_ext_specular_dv
//   5: hm_ext_light specular (light 1, no compensation), 0
//   6: hm_ext_light diffuse, 0
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
#define HM_SHEEN_ALBEDO(k) 0.0  // the sheen is not on this grid
#include "material_ext.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };
layout(push_constant, std140) uniform Push { uvec4 count; } pc;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count.x) return;
    vec4 in_v = inputs[7u * i], in_l = inputs[7u * i + 1u], film = inputs[7u * i + 2u], base = inputs[7u * i + 3u];
    vec4 an = inputs[7u * i + 4u], tangent = inputs[7u * i + 5u], texel = inputs[7u * i + 6u];
    GPUMaterialExt e;
    e.specular_color = vec4(1.0);
    e.sheen = vec4(0.0);
    e.ior = 1.5;
    e.clearcoat = 0.0;
    e.clearcoat_roughness = 0.0;
    e.flags = (an.w > 0.0 ? MATEXT_IRIDESCENCE : 0u) | (an.x > 0.0 ? MATEXT_ANISOTROPY : 0u);
    e.attenuation = vec4(1.0, 1.0, 1.0, 0.0);
    e.transmission = 0.0;
    e.thickness = 0.0;
    e.dispersion = 0.0;
    e.iridescence = an.w;
    e.iridescence_ior = film.x;
    e.iridescence_thickness_min = film.y;
    e.iridescence_thickness_max = film.z;
    e.anisotropy = an.x;
    e.anisotropy_direction = an.yz;
    e.textures = 0u;
    e._pad0 = 0u;
    e.diffuse_transmission = vec4(1.0, 1.0, 1.0, 0.0);

    vec3 N = vec3(0.0, 0.0, 1.0), V = in_v.xyz, L = in_l.xyz;
    float a = hm_alpha(in_l.w);
    HmExtSurface s = hm_ext_surface(e, base.rgb, base.w, N, V);
    hm_ext_iridescence(s, 1.0, film.w);
    hm_ext_anisotropy_frame(s, N, tangent, texel.rgb);

    float d = hm_iridescence_thickness(e, film.w);
    vec3 F = hm_iridescent_fresnel(1.0, film.x, base.rgb, d, in_v.w);
    outputs[7u * i] = vec4(F, hm_iridescence_weight(an.w, d));
    outputs[7u * i + 1u] = vec4(hm_iridescence_sensitivity(2.0 * d, vec3(0.0, HM_PI, 4.0 * HM_PI)), hm_anisotropy_alpha_t(a, an.x));
    outputs[7u * i + 2u] = vec4(hm_schlick_to_f0(F, 0.7, in_v.w), s.anisotropy);

    vec3 H = hm_normalize(V + L);
    float NdotV = max(hm_dot(N, V), HM_MIN_NDOTV), NdotL = hm_dot(N, L), NdotH = clamp(hm_dot(N, H), 0.0, 1.0);
    float at = hm_anisotropy_alpha_t(a, an.x);
    vec3 t = s.aniso_t, b = s.aniso_b;
    outputs[7u * i + 3u] = vec4(D_GGX_anisotropic(NdotH, hm_dot(t, H), hm_dot(b, H), at, a),
                                V_GGX_anisotropic(NdotV, NdotL, hm_dot(t, V), hm_dot(b, V), hm_dot(t, L), hm_dot(b, L), at, a),
                                D_GGX_anisotropic(NdotH, hm_dot(t, H), hm_dot(b, H), a, a),
                                V_GGX_anisotropic(NdotV, NdotL, hm_dot(t, V), hm_dot(b, V), hm_dot(t, L), hm_dot(b, L), a, a));
    outputs[7u * i + 4u] = vec4(t, hm_ext_specular_dv(s, V, L, H, NdotV, NdotL, NdotH, a));

    vec3 diffuse = vec3(0.0), specular = vec3(0.0);
    hm_ext_light(s, N, V, L, NdotV, NdotL, a, base.rgb * (1.0 - base.w), vec3(1.0), vec3(1.0), diffuse, specular);
    outputs[7u * i + 5u] = vec4(specular, 0.0);
    outputs[7u * i + 6u] = vec4(diffuse, 0.0);
}
