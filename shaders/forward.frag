#version 460
#extension GL_GOOGLE_include_directive : require
// Forward PBR: five material textures, direct light from every directional light (Cook-Torrance
// specular + Lambert diffuse), cascaded PCF shadows for the shadow-casting light, emissive,
// double-sided surfaces lit from behind, and the debug render modes (which bypass lighting).
// Depth test EQUAL against the prepass, no depth write, HDR RGBA16F output.
// Image-based light: split-sum IBL (prefiltered cube + BRDF LUT) and SH irradiance, occluded
// by GTAO (bent normal, multi-bounce colour, specular occlusion by Lagarde or GTSO); contact
// shadows modulate the primary light. Each term is present only when its pass ran.
#include "bindings.glsl"
#include "brdf.glsl"
#include "normal.glsl"
#include "shadow.glsl"
#include "tonemap.glsl"
#include "ibl.glsl"
#include "gtao.glsl"

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec4 v_tangent;
layout(location = 3) in vec2 v_uv;
layout(location = 4) in vec4 v_color;
layout(location = 5) flat in uint v_material;
layout(location = 6) in vec2 v_uv1;

layout(location = 0) out vec4 out_color;

const vec3 kCascadeColors[4] = vec3[4](vec3(1.0, 0.2, 0.2), vec3(0.2, 1.0, 0.2), vec3(0.2, 0.4, 1.0), vec3(1.0, 1.0, 0.2));

uint view_cascade() {
    float view_depth = -hm_mul(global.view, vec4(v_world, 1.0)).z;
    return hm_select_cascade(view_depth, global.cascade_splits, uint(global.shadow_params.w));
}

float shadow_factor(vec3 N, vec3 L, uint cascade) {
    // Normal offset (in texels of this cascade) grows at grazing light angles, where acne is worst.
    float NdotL = clamp(hm_dot(N, L), 0.0, 1.0);
    float offset = global.shadow_params.x * global.cascade_texel_world[cascade] * (1.2 - NdotL);
    vec3 coord = hm_shadow_coord(global.cascade_view_projection[cascade], v_world, N, offset);
    return hm_pcf(coord, float(cascade), int(global.shadow_params.y), global.shadow_params.z);
}

void main() {
    GPUMaterialData m = materials[v_material];
    vec4 base = texture(base_color_tex, hm_material_uv(v_material, TEX_BASE_COLOR, v_uv, v_uv1)) * m.base_color_factor * v_color;
    vec4 mr = texture(metallic_roughness_tex, hm_material_uv(v_material, TEX_METALLIC_ROUGHNESS, v_uv, v_uv1));
    float metallic = clamp(mr.b * m.metallic_factor, 0.0, 1.0);
    float roughness = clamp(mr.g * m.roughness_factor, 0.0, 1.0);
    float ao = hm_mixf(1.0, texture(occlusion_tex, hm_material_uv(v_material, TEX_OCCLUSION, v_uv, v_uv1)).r, m.occlusion_strength);
    vec3 emissive = texture(emissive_tex, hm_material_uv(v_material, TEX_EMISSIVE, v_uv, v_uv1)).rgb * m.emissive_factor.rgb;

    vec3 N = hm_normalize(v_normal);
    if ((m.flags & MATERIAL_DOUBLE_SIDED) != 0u && !gl_FrontFacing) N = -N;
    if ((m.flags & MATERIAL_HAS_NORMAL_MAP) != 0u)
        N = hm_perturb_normal(N, v_tangent, hm_sample_normal(m, hm_material_uv(v_material, TEX_NORMAL, v_uv, v_uv1)));
    if (hm_dot(N, N) == 0.0) N = vec3(0.0, 1.0, 0.0);  // zero normal in the mesh: keep shading finite

    vec3 V = hm_normalize(global.camera_position.xyz - v_world);
    float NdotV = max(hm_dot(N, V), HM_MIN_NDOTV);
    float a = hm_alpha(roughness);
    vec3 f0 = hm_mix(vec3(0.04), base.rgb, metallic);
    vec3 diffuse_color = base.rgb * (1.0 - metallic);

    uint debug = global.debug_mode;
    uint cascade = view_cascade();
    vec3 diffuse = vec3(0.0), specular = vec3(0.0);
    for (uint i = 0u; i < global.light_count; ++i) {
        GPUDirectionalLight light = global.lights[i];
        vec3 L = -hm_normalize(light.direction_intensity.xyz);
        float NdotL = hm_dot(N, L);
        if (NdotL <= 0.0) continue;
        float visibility = 1.0;
        if ((global.feature_flags & FEATURE_SHADOWS) != 0u && i == global.shadow_light && light.color_shadow.w > 0.5) {
            visibility = shadow_factor(N, L, cascade);
        }
        if ((global.feature_flags & FEATURE_CONTACT_SHADOWS) != 0u && i == global.shadow_light)
            visibility *= texelFetch(contact_shadow, ivec2(gl_FragCoord.xy), 0).r;
        if (visibility <= 0.0) continue;
        vec3 H = hm_normalize(V + L);
        float NdotH = clamp(hm_dot(N, H), 0.0, 1.0);
        float VdotH = clamp(hm_dot(V, H), 0.0, 1.0);
        vec3 radiance = light.color_shadow.rgb * light.direction_intensity.w * (NdotL * visibility);
        diffuse += diffuse_color * Fd_Lambert() * radiance;
        specular += hm_specular_brdf(NdotV, NdotL, NdotH, VdotH, a, f0) * radiance;
    }
    // Ambient occlusion: the material's baked AO and GTAO (smaller wins), bent normal for the
    // diffuse lookup, coloured multi-bounce compensation so bright albedo is not over-darkened.
    vec3 bent = N;
    if ((global.feature_flags & FEATURE_AO) != 0u) {
        vec4 t = texelFetch(ao_bent, ivec2(gl_FragCoord.xy), 0);
        ao = min(ao, t.a);
        vec3 b = hm_normalize(fma(t.rgb, vec3(2.0), vec3(-1.0)));
        bent = hm_dot(b, b) > 0.0 ? b : N;
    }
    vec3 ao_diffuse = global.ao_params.y > 0.5 ? gtao_multibounce(ao, diffuse_color) : vec3(ao);
    precise vec3 R = N * (2.0 * hm_dot(N, V)) - V;  // reflect() is not bit-identical across front ends
    float spec_occlusion = global.ao_params.x > 0.5 ? hm_specular_occlusion_gtso(bent, R, ao, roughness)
                                                    : hm_specular_occlusion_lagarde(NdotV, ao, roughness);
    vec3 ambient_diffuse, ambient_specular;
    if ((global.feature_flags & FEATURE_IBL) != 0u) {
        vec3 irradiance = hm_sh_irradiance(global.ibl_sh, hm_rotate_y(bent, global.ibl_rotation));
        vec3 prefiltered = textureLod(prefiltered_env, hm_rotate_y(R, global.ibl_rotation), roughness * global.ao_params.z).rgb;
        vec2 dfg = texture(brdf_lut, vec2(NdotV, roughness)).rg;
        ambient_diffuse = diffuse_color * irradiance * global.ibl_intensity;
        ambient_specular = prefiltered * fma(f0, vec3(dfg.x), vec3(dfg.y)) * global.ibl_intensity;
    } else {
        ambient_diffuse = global.ambient.rgb * diffuse_color;
        ambient_specular = global.ambient.rgb * f0 * 0.25;
    }
    vec3 ambient = ambient_diffuse * ao_diffuse + ambient_specular * spec_occlusion;

    vec3 color;
    switch (debug) {
        case DEBUG_NORMALS: color = fma(N, vec3(0.5), vec3(0.5)); break;
        case DEBUG_BASE_COLOR: color = base.rgb; break;
        case DEBUG_METALLIC: color = vec3(metallic); break;
        case DEBUG_ROUGHNESS: color = vec3(roughness); break;
        case DEBUG_AO: color = vec3(ao); break;
        case DEBUG_SHADOW_CASCADES: color = kCascadeColors[min(cascade, 3u)] * (0.3 + 0.7 * base.rgb); break;
        case DEBUG_DIFFUSE_ONLY: color = diffuse + ambient_diffuse * ao_diffuse; break;
        case DEBUG_SPECULAR_ONLY: color = specular + ambient_specular * spec_occlusion; break;
        case DEBUG_BENT_NORMALS: color = fma(bent, vec3(0.5), vec3(0.5)); break;
        case DEBUG_SPECULAR_OCCLUSION: color = vec3(spec_occlusion); break;
        case DEBUG_CONTACT_SHADOWS:
            color = vec3((global.feature_flags & FEATURE_CONTACT_SHADOWS) != 0u ? texelFetch(contact_shadow, ivec2(gl_FragCoord.xy), 0).r : 1.0);
            break;
        case DEBUG_EMISSIVE: color = emissive; break;
        case DEBUG_UV: color = vec3(fract(v_uv), 0.0); break;
        default: color = diffuse + specular + ambient + emissive; break;
    }
    out_color = vec4(hm_sanitize(color), base.a);  // alpha used only by the blended pipeline
}
