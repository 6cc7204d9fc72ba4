#version 460
#extension GL_GOOGLE_include_directive : require
// forward_transmission_tex.frag: the transmission variant with the extension textures.
#ifdef HM_MATERIAL_TRANSMISSION_TEXTURES
#define HM_MATERIAL_TRANSMISSION 1
#define HM_MATERIAL_EXT_TEXTURES 1
#endif
// The transmission variant (forward_transmission.frag) is the extension variant that also
// samples the opaque scene behind the surface (KHR_materials_transmission, _volume, _dispersion).
#ifdef HM_MATERIAL_TRANSMISSION
#define HM_MATERIAL_EXT 1
#endif
#ifdef HM_MATERIAL_EXT_TEXTURES  // forward_ext_tex.frag: the extension variant with set 3 (material_ext_textures.glsl)
#define HM_MATERIAL_EXT 1
#endif
// Forward PBR: five material textures, direct light from every directional light (Cook-Torrance
// specular + Lambert diffuse), cascaded PCF shadows for the shadow-casting light, emissive,
// double-sided surfaces lit from behind, and the debug render modes (which bypass lighting).
// Depth test EQUAL against the prepass, no depth write, HDR RGBA16F output.
// Image-based light: split-sum IBL (prefiltered cube + BRDF LUT) and SH irradiance, occluded
// by GTAO (bent normal, multi-bounce colour, specular occlusion by Lagarde or GTSO); contact
// shadows modulate the primary light. Each term is present only when its pass ran.
// KHR_lights_punctual point and spot lights (common/punctual.glsl) add to the same direct
// diffuse and specular sums: from the light-cull pass's tile list when it ran, else (and for a
// tile whose list overflowed) from the whole light list.
#ifdef HM_MATERIAL_EXT
// The KHR_materials_* lobes this pipeline evaluates: its batch's GPUMaterialExt.flags, set when
// the pipeline is made (ShaderLibrary::get with a specialisation; HM_EXT_HAS in material_ext.glsl).
layout(constant_id = 0) const uint hm_ext_lobes = 0xFFFFFFFFu;
#define HM_EXT_LOBES hm_ext_lobes
#endif
#include "bindings.glsl"
#include "brdf.glsl"
#include "normal.glsl"
#include "shadow.glsl"
#include "tonemap.glsl"
#include "ibl.glsl"
#include "gtao.glsl"
#include "punctual.glsl"
#include "material_ext.glsl"
#ifdef HM_MATERIAL_EXT_TEXTURES
#include "material_ext_textures.glsl"
#endif

layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec4 v_tangent;
layout(location = 3) in vec2 v_uv;
layout(location = 4) in vec4 v_color;
layout(location = 5) flat in uint v_material;
layout(location = 6) in vec2 v_uv1;
layout(location = 8) flat in uint v_instance_flags;  // INSTANCE_UNLIT: a point or line without NORMAL
#ifdef HM_MATERIAL_TRANSMISSION
layout(location = 7) flat in vec3 v_model_scale;  // lengths of the model matrix's columns
// The opaque scene and the sky, copied with a mip chain before the transmissive surfaces draw
// (renderer/passes/transmission_copy_pass.h); never the target this pass writes.
layout(set = 2, binding = 10) uniform sampler2D transmission_copy;
#endif

layout(location = 0) out vec4 out_color;

const vec3 kCascadeColors[4] = vec3[4](vec3(1.0, 0.2, 0.2), vec3(0.2, 1.0, 0.2), vec3(0.2, 0.4, 1.0), vec3(1.0, 1.0, 0.2));

uint view_cascade() {
    float view_depth = -hm_mul(global.view, vec4(v_world, 1.0)).z;
    return hm_select_cascade(view_depth, global.cascade_splits, uint(global.shadow_params.w));
}

// dpdx, dpdy: the receiver's position derivatives across the pixel (taken first in main, in
// uniform control flow): the pixel's footprint in the map.
float shadow_factor(vec3 Ng, vec3 L, uint cascade, vec3 dpdx, vec3 dpdy) {
    const mat4 vp = global.cascade_view_projection[cascade];
    float offset = hm_shadow_normal_offset(hm_dot(Ng, L), global.cascade_texel_world[cascade], global.shadow_params.x, 0);
    vec3 coord = hm_shadow_coord(vp, v_world, Ng, offset);
    // The pixel's extent in the map per axis (uv): the parallelogram of its two screen steps.
    precise vec2 footprint = 0.5 * (abs(hm_mul(vp, vec4(dpdx, 0.0)).xy) + abs(hm_mul(vp, vec4(dpdy, 0.0)).xy));
    return hm_pcf_plane(coord, float(cascade), int(global.shadow_params.y), global.shadow_params.z, hm_shadow_receiver_slope(vp, Ng),
                        footprint);
}

// Visibility of a punctual light from its layer of the punctual shadow map (spot: its own
// layer; point: the cube face of the major axis of light -> surface), receiver pushed along its
// normal by the texel footprint at its distance, PCF like the cascades. 1 without a layer.
float punctual_shadow(GPUPunctualLight l, vec3 Ng, vec3 L, float dist) {
    if ((global.feature_flags & FEATURE_PUNCTUAL_SHADOWS) == 0u || l.cone.z < 0.0) return 1.0;
    uint layer = uint(l.cone.z);
    if (l.direction_type.w < 0.5) {
        vec3 d = -L, m = abs(d);
        uint face = m.x >= m.y && m.x >= m.z ? (d.x > 0.0 ? 0u : 1u) : m.y >= m.z ? (d.y > 0.0 ? 2u : 3u) : (d.z > 0.0 ? 4u : 5u);
        layer += face;
    }
    vec4 sp = global.punctual_shadow_params;
    float texel_world = 2.0 * sp.w * l.cone.w * dist * sp.z;  // the layer's texel at this distance
    float offset = hm_shadow_normal_offset(hm_dot(Ng, L), texel_world, sp.x, int(sp.y));
    vec3 coord = hm_shadow_coord(global.punctual_shadow_vp[layer], v_world, Ng, offset);
    if (any(lessThan(coord.xy, vec2(0.0))) || any(greaterThan(coord.xy, vec2(1.0))) || coord.z <= 0.0 || coord.z > 1.0) return 1.0;
    int radius = int(sp.y);
    float sum = 0.0;
    for (int y = -radius; y <= radius; ++y)
        for (int x = -radius; x <= radius; ++x)
            sum += texture(punctual_shadow_map, vec4(fma(vec2(x, y), vec2(sp.z), coord.xy), float(layer), coord.z));
    return sum / float((2 * radius + 1) * (2 * radius + 1));
}

#ifdef HM_MATERIAL_EXT
// The extension variant passes the material's lobes (material_ext.glsl) to surface_light.
#define HM_EXT_PARAM , HmExtSurface g_ext
#define HM_EXT_ARG , g_ext
#else
#define HM_EXT_PARAM
#define HM_EXT_ARG
#endif

// One light's contribution at the surface, added to `diffuse` and `specular`: `light` is its
// colour x intensity x visibility (cosine not yet applied). The base material is glTF's
// metallic-roughness BRDF (Appendix B); the extension variant adds the KHR_materials layers.
void surface_light(vec3 N, vec3 V, vec3 L, float NdotV, float NdotL, float a, vec3 f0, vec3 diffuse_color, vec3 compensation,
                   vec3 light, inout vec3 diffuse, inout vec3 specular HM_EXT_PARAM) {
#ifndef HM_MATERIAL_EXT
    vec3 H = hm_normalize(V + L);
    float NdotH = clamp(hm_dot(N, H), 0.0, 1.0);
    float VdotH = clamp(hm_dot(V, H), 0.0, 1.0);
    vec3 radiance = light * NdotL;
    // glTF 2.0 Appendix B: the dielectric's diffuse lobe is weighted by 1 - F (defect 4).
    diffuse += diffuse_color * ((1.0 - F_Schlick_dielectric(VdotH)) * Fd_Lambert()) * radiance;
    specular += hm_specular_brdf(NdotV, NdotL, NdotH, VdotH, a, f0) * compensation * radiance;
#else
    hm_ext_light(g_ext, N, V, L, NdotV, NdotL, a, diffuse_color, compensation, light, diffuse, specular);
#endif
}

// Direct light of one light into `acc` (surface_light), where it faces the surface.
struct Direct {
    vec3 diffuse, specular;
#ifdef HM_MATERIAL_TRANSMISSION
    vec3 transmitted;  // light from behind through the thin wall (hm_ext_transmission_light)
    vec3 scattered;    // KHR_materials_volume_scatter: irradiance from both sides, sum of E |N.L|
#endif
};
void add_direct(inout Direct acc, vec3 N, vec3 V, vec3 L, vec3 radiance, float NdotV, float a, vec3 f0, vec3 diffuse_color,
                vec3 compensation HM_EXT_PARAM) {
    float NdotL = hm_dot(N, L);
#ifdef HM_MATERIAL_TRANSMISSION
    if (NdotL <= 0.0) acc.transmitted += hm_ext_transmission_light(g_ext, N, V, L, NdotV, a, radiance);
    if (HM_EXT_HAS(g_ext.ext.flags, MATEXT_VOLUME_SCATTER)) acc.scattered += radiance * abs(NdotL);
#endif
#ifdef HM_MATERIAL_EXT
    // KHR_materials_diffuse_transmission: the Lambertian BTDF's share of a light behind.
    if (NdotL < 0.0) acc.diffuse += hm_ext_diffuse_transmission_light(g_ext, N, V, L, NdotV, radiance);
#endif
    if (NdotL <= 0.0) return;
    surface_light(N, V, L, NdotV, NdotL, a, f0, diffuse_color, compensation, radiance, acc.diffuse, acc.specular HM_EXT_ARG);
}

#ifdef HM_MATERIAL_TRANSMISSION
// Refraction of the view ray into the volume (Snell, eta = 1 / ior); written out because
// refract() is not bit-identical across front ends. Total internal reflection cannot occur
// entering a denser medium (eta <= 1).
vec3 hm_refract_in(vec3 I, vec3 N, float eta) {
    float c = -hm_dot(N, I);
    float k = max(1.0 - eta * eta * (1.0 - c * c), 0.0);
    precise vec3 t = I * eta + N * (eta * c - sqrt(k));
    return t;
}

// The opaque scene behind the surface from the copy, blurred by roughness (the copy's mips),
// per channel. Thin-walled (no volume, or thickness 0): the pixel itself, the view ray going
// straight through. With KHR_materials_volume: the ray refracted by the IOR (per channel with
// KHR_materials_dispersion) leaves after thickness x the model scale; its exit point projected
// to the screen is where the copy is read, attenuated by Beer-Lambert over that length.
// `d_volume`: the length (green channel's), 0 when thin-walled.
vec3 scene_behind(GPUMaterialExt e, vec3 N, vec3 V, float roughness, out float d_volume) {
    vec2 size = vec2(textureSize(transmission_copy, 0));
    float ior = max(e.ior, 1.0);
    float lod = hm_transmission_lod(max(size.x, size.y), roughness, ior);
    d_volume = 0.0;
    if (!HM_EXT_HAS(e.flags, MATEXT_VOLUME) || e.thickness <= 0.0) return textureLod(transmission_copy, gl_FragCoord.xy / size, lod).rgb;
    bool dispersion = HM_EXT_HAS(e.flags, MATEXT_DISPERSION) && e.dispersion > 0.0;
    vec3 iors = dispersion ? hm_dispersion_iors(ior, e.dispersion) : vec3(ior);
    vec3 result = vec3(0.0);
    for (int c = 0; c < (dispersion ? 3 : 1); ++c) {
        vec3 ray = hm_normalize(hm_refract_in(-V, N, 1.0 / iors[c])) * (e.thickness * v_model_scale);
        float d = length(ray);
        vec4 clip = hm_mul(global.view_projection, vec4(v_world + ray, 1.0));
        vec2 uv = fma(clip.xy / clip.w, vec2(0.5), vec2(0.5));
        vec3 through = textureLod(transmission_copy, uv, lod).rgb * hm_volume_attenuation(e.attenuation.rgb, e.attenuation.a, d);
        if (!dispersion) {
            d_volume = d;
            return through;
        }
        result[c] = through[c];
        if (c == 1) d_volume = d;
    }
    return result;
}
#endif

// SH irradiance about the unit normal n for a filtered normal map whose mean normal has length
// `len`: the constant band as it is, the normal-dependent bands scaled by the length (exact for
// the linear band, as the Lambertian mean of N.L is). hm_sh_irradiance's operations in its order.
vec3 filtered_irradiance(vec3 n, float len) {
    const vec4 sh[9] = global.ibl_sh;
    const vec3 d = hm_rotate_y(n, global.ibl_rotation);
    precise vec3 r = sh[0].rgb * 0.282095;
    r = fma(sh[1].rgb, vec3(0.488603 * d.y * len), r);
    r = fma(sh[2].rgb, vec3(0.488603 * d.z * len), r);
    r = fma(sh[3].rgb, vec3(0.488603 * d.x * len), r);
    r = fma(sh[4].rgb, vec3(1.092548 * d.x * d.y * len), r);
    r = fma(sh[5].rgb, vec3(1.092548 * d.y * d.z * len), r);
    r = fma(sh[6].rgb, vec3(0.315392 * fma(3.0 * d.z, d.z, -1.0) * len), r);
    r = fma(sh[7].rgb, vec3(1.092548 * d.x * d.z * len), r);
    r = fma(sh[8].rgb, vec3(0.546274 * fma(d.x, d.x, -d.y * d.y) * len), r);
    return max(r, vec3(0.0));
}

// The irradiance probe grid (RenderSettings::probes, docs/accuracy.md "Irradiance probes"): the
// light a point of the scene receives from everything around it, the environment as the scene
// hides it and the light its surfaces reflect (interreflection), traced by the path tracer
// from a grid of probes and stored as L2 SH of the irradiance (the same convention as
// global.ibl_sh: the cosine lobe and 1/pi folded in, world space, intensities applied).
// probe_grid[0]: xyz the first probe, w probes along x; [1]: xyz spacing, w along y; [2]: w along z.
// Per probe nine vec4 (rgb; w of the first: 1 valid, 0 a probe inside geometry).
layout(set = 2, binding = 11, std430) readonly buffer ProbeBuffer {
    vec4 probe_grid[3];
    vec4 probe_sh[];
};

// The nine L2 SH basis functions at d, the normal-dependent ones scaled by len (filtered_irradiance's).
float[9] sh_basis(vec3 d, float len) {
    return float[9](0.282095, 0.488603 * d.y * len, 0.488603 * d.z * len, 0.488603 * d.x * len, 1.092548 * d.x * d.y * len,
                    1.092548 * d.y * d.z * len, 0.315392 * (3.0 * d.z * d.z - 1.0) * len, 1.092548 * d.x * d.z * len,
                    0.546274 * (d.x * d.x - d.y * d.y) * len);
}

// What the forward pass takes from the probes around a point: the diffuse irradiance about the
// bent normal, and Lazarov's normalisation of the environment's reflection (the probes'
// irradiance about the lobe's dominant direction over the environment's, or the constant
// ambient's, there; per channel, at most 8). The eight probes around p are blended
// trilinearly, each weighted by how far it lies in front of the surface ((1 + cos)^2 / 4 + 0.05 of
// the direction to it against the surface normal n, DDGI's smooth backface weight, so light from
// a probe behind a wall barely leaks), invalid ones left out. The SH is linear, so each probe's
// two irradiances are blended rather than its nine coefficients (fewer live registers in this
// large shader). No valid probe: the environment's irradiance and a scale of 1.
struct ProbeLight {
    vec3 irradiance;
    vec3 reflection_scale;
};
ProbeLight probe_light(vec3 p, vec3 n, vec3 bent, float len, vec3 dominant) {
    const ivec3 dims = ivec3(probe_grid[0].w, probe_grid[1].w, probe_grid[2].w);
    const vec3 step = probe_grid[1].xyz;
    vec3 g = clamp((p - probe_grid[0].xyz) / step, vec3(0.0), vec3(dims - 1));
    ivec3 base = clamp(ivec3(floor(g)), ivec3(0), max(dims - 2, ivec3(0)));
    vec3 f = clamp(g - vec3(base), vec3(0.0), vec3(1.0));
    const float yb[9] = sh_basis(bent, len), yd[9] = sh_basis(dominant, 1.0);
    vec3 e_bent = vec3(0.0), e_dominant = vec3(0.0);
    float wsum = 0.0;
    for (int c = 0; c < 8; ++c) {
        ivec3 o = ivec3(c & 1, (c >> 1) & 1, c >> 2);
        ivec3 q = min(base + o, dims - 1);
        vec3 t = mix(vec3(1.0) - f, f, vec3(o));
        uint idx = uint(q.x + dims.x * (q.y + dims.y * q.z)) * 9u;
        vec3 to_probe = probe_grid[0].xyz + vec3(q) * step - p;
        float d = length(to_probe);
        float facing = d > 0.0 ? (1.0 + dot(to_probe / d, n)) * 0.5 : 1.0;
        float w = t.x * t.y * t.z * (facing * facing + 0.05) * probe_sh[idx].w;
        if (w <= 0.0) continue;
        for (uint i = 0u; i < 9u; ++i) {
            vec3 coefficient = probe_sh[idx + i].rgb * w;
            e_bent += coefficient * yb[i];
            e_dominant += coefficient * yd[i];
        }
        wsum += w;
    }
    ProbeLight l;
    if (wsum <= 0.0) {
        l.irradiance = filtered_irradiance(bent, len) * global.ibl_intensity;
        l.reflection_scale = vec3(1.0);
        return l;
    }
    l.irradiance = max(e_bent / wsum, vec3(0.0));
    vec3 env = (global.feature_flags & FEATURE_IBL) != 0u ? filtered_irradiance(dominant, 1.0) * global.ibl_intensity : global.ambient.rgb;
    vec3 local = max(e_dominant / wsum, vec3(0.0));
    l.reflection_scale = vec3(env.r > 1e-6 ? min(local.r / env.r, 8.0) : 1.0, env.g > 1e-6 ? min(local.g / env.g, 8.0) : 1.0,
                              env.b > 1e-6 ? min(local.b / env.b, 8.0) : 1.0);
    return l;
}


// RenderSettings::ibl_rough_fresnel: f0 + (max(1 - roughness, f0) - f0) (1 - N.V)^5 (`grazing5`).
vec3 hm_image_f0(vec3 f0, bool rough_fresnel, float roughness, float grazing5) {
    return rough_fresnel ? fma(max(vec3(1.0 - roughness), f0) - f0, vec3(grazing5), f0) : f0;
}

void main() {
    // Before any discard or storage read (uniform control flow): the shadow filter's footprint
    // and the face's own normal.
    const vec3 dpdx = dFdx(v_world), dpdy = dFdy(v_world);
    HmUvInputs uvs = hm_uv_inputs(v_uv, v_uv1);  // before any storage-buffer read (bindings.glsl)
    GPUMaterialData m = materials[v_material];
    vec4 base = hm_sample(base_color_tex, hm_material_uv(v_material, TEX_BASE_COLOR, uvs)) * m.base_color_factor * v_color;
    vec4 mr = hm_sample(metallic_roughness_tex, hm_material_uv(v_material, TEX_METALLIC_ROUGHNESS, uvs));
    float metallic = clamp(mr.b * m.metallic_factor, 0.0, 1.0);
    float roughness = clamp(mr.g * m.roughness_factor, 0.0, 1.0);
    float ao = hm_mixf(1.0, hm_sample(occlusion_tex, hm_material_uv(v_material, TEX_OCCLUSION, uvs)).r, m.occlusion_strength);
    vec3 emissive = hm_sample(emissive_tex, hm_material_uv(v_material, TEX_EMISSIVE, uvs)).rgb * m.emissive_factor.rgb;
    // A point or line without NORMAL: "the sum of the base color value (multiplied by COLOR_0
    // when present) and the emissive value", without lighting (glTF 2.0, "Point and Line
    // Materials"). The debug views take the full path with its zero-normal guard.
    if ((v_instance_flags & INSTANCE_UNLIT) != 0u && global.debug_mode == DEBUG_NONE) {
        float unlit_alpha = base.a;
#ifdef HM_MATERIAL_TRANSMISSION
        if ((m.flags & MATERIAL_ALPHA_MASK) != 0u && base.a < m.alpha_cutoff) discard;  // no prepass did the test
        if ((m.flags & MATERIAL_ALPHA_BLEND) == 0u) unlit_alpha = 1.0;
#endif
        out_color = vec4(hm_sanitize(base.rgb + emissive), unlit_alpha);
        return;
    }

    vec3 N = hm_normalize(v_normal);
    if ((m.flags & MATERIAL_DOUBLE_SIDED) != 0u && !gl_FrontFacing) N = -N;
    const vec3 Ng = N;  // interpolated surface normal (before the normal map): shadow offsets
    // The normal map's filtered normal is shorter than 1 where the texels its mip or anisotropic
    // taps average tilt apart (issue 35). A pixel's Lambertian light is the mean of N.L over those
    // texels' normals, which is that length times the cosine of their mean direction, not the
    // cosine alone: the diffuse terms take the length (`normal_length`), 1 without a normal map.
    float normal_length = 1.0;
    if ((m.flags & MATERIAL_HAS_NORMAL_MAP) != 0u) {
        const vec3 ts = hm_sample_normal(m, hm_material_uv(v_material, TEX_NORMAL, uvs));
        N = hm_perturb_normal(N, v_tangent, ts);
        const float s = m.normal_scale != 0.0 ? m.normal_scale : 1.0;
        precise vec3 unscaled = vec3(ts.xy / s, ts.z);
        // hm_dot: the same bits on both front ends; a degenerate tangent frame keeps the surface
        // normal (hm_perturb_normal), so the map's length plays no part there either.
        if (hm_tangent_frame_valid(Ng, v_tangent)) normal_length = clamp(sqrt(hm_dot(unscaled, unscaled)), 0.0, 1.0);
    }
    if (hm_dot(N, N) == 0.0) N = vec3(0.0, 1.0, 0.0);  // zero normal in the mesh: keep shading finite

    vec3 V = hm_normalize(global.camera_position.xyz - v_world);
    float NdotV = max(hm_dot(N, V), HM_MIN_NDOTV);
    float a = hm_alpha(roughness);
    vec3 f0 = hm_mix(vec3(0.04), base.rgb, metallic);
    vec3 diffuse_color = base.rgb * (1.0 - metallic);
#ifdef HM_MATERIAL_EXT
    // The coat's normal: the surface normal before normal mapping, or its clearcoatNormalTexture
    // in the same tangent frame. The extension textures multiply the record's factors
    // (hm_apply_ext_textures) before any lobe reads them; ext_tex keeps the sampled values.
    GPUMaterialExt ext_rec = material_ext[v_material];
    // KHR_materials_unlit: the base colour is the output, so no lobe, light, shadow or image
    // term runs (issue 34: an unlit material costs no more than the core forward pass). The
    // debug views still take the full path below, which shows the same unlit inputs.
    if (HM_EXT_HAS(ext_rec.flags, MATEXT_UNLIT) && global.debug_mode == DEBUG_NONE) {
        float unlit_alpha = base.a;
#ifdef HM_MATERIAL_TRANSMISSION
        if ((m.flags & MATERIAL_ALPHA_MASK) != 0u && base.a < m.alpha_cutoff) discard;  // no prepass did the test
        if ((m.flags & MATERIAL_ALPHA_BLEND) == 0u) unlit_alpha = 1.0;
#endif
        out_color = vec4(hm_sanitize(base.rgb), unlit_alpha);
        return;
    }
    vec3 Nc = Ng;
#ifdef HM_MATERIAL_EXT_TEXTURES
    HmExtTextureValues ext_tex = hm_ext_textures(v_material, ext_rec.textures, uvs);
    hm_apply_ext_textures(ext_rec, ext_tex);
    if (ext_tex.has_clearcoat_normal) Nc = hm_perturb_normal(Ng, v_tangent, ext_tex.clearcoat_normal);
#endif
    HmExtSurface g_ext = hm_ext_surface(ext_rec, base.rgb, metallic, Nc, V);
    // --iridescence-angle view (the Sample Viewer's choice): the film at N.V for every light too.
    if ((global.feature_flags & FEATURE_IRIDESCENCE_VIEW) != 0u) g_ext.film_cos_view = NdotV;
    // The anisotropy texture's direction and strength are folded into ext_rec above: the frame
    // takes the default texel.
    hm_ext_anisotropy_frame(g_ext, N, v_tangent, vec3(1.0, 0.5, 1.0));
    f0 = hm_mix(g_ext.dielectric_f0, base.rgb, metallic);
#endif

    // Split-sum DFG terms of this view (the LUT is baked for every lit frame) and the energy
    // compensation that direct and image-based specular share (defect 5).
    vec2 dfg = textureLod(brdf_lut, hm_dfg_lut_uv(vec2(NdotV, roughness), vec2(textureSize(brdf_lut, 0))), 0.0).rg;
    bool multiscatter = (global.feature_flags & FEATURE_MULTISCATTER) != 0u;
    vec3 compensation = multiscatter ? hm_energy_compensation(f0, dfg) : vec3(1.0);
    vec3 dielectric_compensation = multiscatter ? hm_energy_compensation(vec3(HM_DIELECTRIC_F0), dfg) : vec3(1.0);
    // --multiscatter-model fdez-aguera (the Sample Viewer's): its term, and under image light the
    // dielectric and metal lobes each compensated for its own f0, then mixed by metallic (as the
    // glTF text's mix(dielectric_brdf, metal_brdf, metallic)); the default compensates one lobe of
    // the mixed f0 (the same without compensation: the split sum is linear in f0).
    const bool per_lobe = multiscatter && (global.feature_flags & FEATURE_MULTISCATTER_FDEZ_AGUERA) != 0u;
    vec3 metal_compensation = compensation;
    if (per_lobe) {
        compensation = hm_energy_compensation_fdez_aguera(f0, dfg);
        dielectric_compensation = hm_energy_compensation_fdez_aguera(vec3(HM_DIELECTRIC_F0), dfg);
        metal_compensation = hm_energy_compensation_fdez_aguera(base.rgb, dfg);
    }
    // Direct light takes it too unless --multiscatter image-only (the Sample Viewer's choice).
    vec3 direct_compensation = (global.feature_flags & FEATURE_MULTISCATTER_DIRECT) != 0u ? compensation : vec3(1.0);
    // The image light's split sum takes f0 as it is, or with --ibl-fresnel roughness (the Sample
    // Viewer's choice) Fdez-Aguera's roughness-dependent Schlick term in its place
    // (RenderSettings::ibl_rough_fresnel; f0 at N.V = 1, brighter towards grazing angles).
    const bool rough_fresnel = (global.feature_flags & FEATURE_IBL_ROUGH_FRESNEL) != 0u;
    const float grazing5 = pow(1.0 - NdotV, 5.0);

    uint debug = global.debug_mode;
    uint cascade = view_cascade();
    // The direct diffuse lobe of the filtered normal map (normal_length above).
    const vec3 direct_diffuse_color = diffuse_color * normal_length;
    Direct direct;
    direct.diffuse = vec3(0.0);
    direct.specular = vec3(0.0);
#ifdef HM_MATERIAL_TRANSMISSION
    direct.transmitted = vec3(0.0);
    direct.scattered = vec3(0.0);
#endif
#ifdef HM_MATERIAL_EXT
    // Lights behind the surface shine through it (specular or diffuse transmission).
    const bool back_lit = HM_EXT_HAS(g_ext.ext.flags, MATEXT_TRANSMISSION | MATEXT_DIFFUSE_TRANSMISSION);
#else
    const bool back_lit = false;
#endif
    // GTAO and contact shadows describe the surface in the prepass depth; a BLEND surface is not
    // in it (it lies in front of that surface), so it takes neither.
    bool screen_space = (m.flags & MATERIAL_ALPHA_BLEND) == 0u;
#ifdef HM_MATERIAL_TRANSMISSION
    screen_space = false;  // transmissive surfaces are not in the prepass either (they draw after the copy)
    if ((m.flags & MATERIAL_ALPHA_MASK) != 0u && base.a < m.alpha_cutoff) discard;  // no prepass did the test
#endif
    float shadow_visibility = 1.0;  // DEBUG_SHADOW_VISIBILITY: the shadow light's, 0 where the face faces away
    // The face's own normal (the plane of the position derivatives), on Ng's side: a face turned
    // away from the shadow light is in its mesh's shadow even where the interpolated normal still
    // faces the light (a tessellated sphere's terminator), as in the path tracer (its face normal
    // test). Where the derivatives are not trustworthy (float spacing far from the origin: more
    // than 60 degrees from Ng) Ng stands in.
    vec3 Nf = hm_normalize(hm_cross(dpdx, dpdy));
    if (hm_dot(Nf, Ng) < 0.0) Nf = -Nf;
    if (hm_dot(Nf, Ng) < 0.5) Nf = Ng;
    for (uint i = 0u; i < global.light_count; ++i) {
        GPUDirectionalLight light = global.lights[i];
        vec3 L = -hm_normalize(light.direction_intensity.xyz);
        float NdotL = hm_dot(N, L);
        const bool face_away = hm_dot(Nf, L) <= 0.0;
        if (i == global.shadow_light) shadow_visibility = face_away ? 0.0 : 1.0;
        // Where the face still faces the light and the interpolated normal no longer does (a
        // tessellated terminator), the shadow lookup's offset and receiver plane stand on the
        // face's own normal: along Ng the receiver would be pushed away from the light, into its
        // own mesh's shadow, where the path tracer's ray (offset along the face normal) is lit.
        const vec3 Nlookup = hm_dot(Ng, L) > 0.0 ? Ng : Nf;
        if (NdotL <= 0.0 && !back_lit) {
            // The shading normal turned away: no light, whatever the visibility. The debug view
            // still shows the visibility wherever the face faces the light, as the path tracer's
            // shadow view does (its cosine, not its visibility, is zero here: issue 35).
            if (global.debug_mode == DEBUG_SHADOW_VISIBILITY && i == global.shadow_light && !face_away) {
                if ((global.feature_flags & FEATURE_SHADOWS) != 0u && light.color_shadow.w > 0.5)
                    shadow_visibility = shadow_factor(Nlookup, L, cascade, dpdx, dpdy);
                if (screen_space && (global.feature_flags & FEATURE_CONTACT_SHADOWS) != 0u)
                    shadow_visibility *= texelFetch(contact_shadow, ivec2(gl_FragCoord.xy), 0).r;
            }
            continue;
        }
        float visibility = 1.0;
#ifdef HM_MATERIAL_EXT
        // A light behind a back-lit surface: the receiver is pushed toward the light (its own
        // side of the surface), so the surface does not shadow itself; the screen-space contact
        // shadow marches the front's depth and does not apply.
        const bool behind = hm_dot(Ng, L) < 0.0;
        const vec3 Ns = behind && back_lit ? -Ng : Nlookup;
#else
        const bool behind = false;
        const vec3 Ns = Nlookup;
#endif
        if ((global.feature_flags & FEATURE_SHADOWS) != 0u && i == global.shadow_light && light.color_shadow.w > 0.5) {
            visibility = face_away && !behind ? 0.0 : shadow_factor(Ns, L, cascade, dpdx, dpdy);
        }
        if (screen_space && !behind && (global.feature_flags & FEATURE_CONTACT_SHADOWS) != 0u && i == global.shadow_light)
            visibility *= texelFetch(contact_shadow, ivec2(gl_FragCoord.xy), 0).r;
        if (i == global.shadow_light) shadow_visibility *= visibility;
        if (visibility <= 0.0) continue;
        add_direct(direct, N, V, L, light.color_shadow.rgb * (light.direction_intensity.w * visibility), NdotV, a, f0, direct_diffuse_color,
                   direct_compensation HM_EXT_ARG);
    }
    // Punctual lights: the tile's list from the light grid, or every light where there is no
    // grid or the tile's list overflowed its block (count > capacity: shaded, never dropped).
    uint punctual_count = global.punctual.x;
    uint tile_count = punctual_count;
    ivec2 tile_base = ivec2(0);
    bool from_grid = false;
    if (punctual_count > 0u && global.punctual.y != 0u) {
        tile_base = (ivec2(gl_FragCoord.xy) / HM_LIGHT_TILE) * HM_LIGHT_TILE;
        uint n = texelFetch(light_grid, tile_base, 0).r;
        if (n <= uint(HM_LIGHT_TILE_CAPACITY)) {
            tile_count = n;
            from_grid = true;
        }
    }
    for (uint j = 0u; j < tile_count; ++j) {
        uint slot = j + 1u;
        uint li = from_grid ? texelFetch(light_grid, tile_base + ivec2(slot % uint(HM_LIGHT_TILE), slot / uint(HM_LIGHT_TILE)), 0).r : j;
        GPUPunctualLight pl = punctual_lights[li];
        HmPunctualSample ls = hm_punctual_irradiance(pl, v_world);
        if (ls.irradiance == vec3(0.0) || (hm_dot(N, ls.L) <= 0.0 && !back_lit)) continue;
#ifdef HM_MATERIAL_EXT
        const vec3 Np = back_lit && hm_dot(Ng, ls.L) < 0.0 ? -Ng : Ng;  // as for the directional lights above
#else
        const vec3 Np = Ng;
#endif
        add_direct(direct, N, V, ls.L, ls.irradiance * punctual_shadow(pl, Np, ls.L, ls.dist), NdotV, a, f0, direct_diffuse_color,
                   direct_compensation HM_EXT_ARG);
    }
    vec3 diffuse = direct.diffuse, specular = direct.specular;
    // Ambient occlusion: the material's baked AO and GTAO (smaller wins), bent normal for the
    // diffuse lookup, coloured multi-bounce compensation so bright albedo is not over-darkened.
    vec3 bent = N;
    if (screen_space && (global.feature_flags & FEATURE_AO) != 0u) {
        vec4 t = texelFetch(ao_bent, ivec2(gl_FragCoord.xy), 0);
        ao = min(ao, t.a);
        vec3 b = hm_normalize(fma(t.rgb, vec3(2.0), vec3(-1.0)));
        bent = hm_dot(b, b) > 0.0 ? b : N;
    }
    vec3 ao_diffuse = global.ao_params.y > 0.5 ? gtao_multibounce(ao, diffuse_color) : vec3(ao);
    precise vec3 R = N * (2.0 * hm_dot(N, V)) - V;  // reflect() is not bit-identical across front ends
#ifdef HM_MATERIAL_EXT
    R = hm_ext_reflection(g_ext, N, V, R, roughness);  // anisotropy: the bent normal's reflection
#endif
    float spec_occlusion = global.ao_params.x > 0.5 ? hm_specular_occlusion_gtso(bent, R, ao, roughness)
                                                    : hm_specular_occlusion_lagarde(NdotV, ao, roughness);
    // Image-based (or constant ambient) light: specular gets its lobe's albedo, the dielectric
    // diffuse what the dielectric's specular does not reflect, so a white furnace returns 1.
    vec3 spec_albedo = hm_specular_albedo(hm_image_f0(f0, rough_fresnel, roughness, grazing5), dfg, compensation);
    float diffuse_weight =
        1.0 - hm_specular_albedo(hm_image_f0(vec3(HM_DIELECTRIC_F0), rough_fresnel, roughness, grazing5), dfg, dielectric_compensation).x;
    if (per_lobe) {
        vec3 f0_d = vec3(HM_DIELECTRIC_F0);  // the dielectric's f0 (with the extensions, theirs)
#ifdef HM_MATERIAL_EXT
        f0_d = g_ext.dielectric_f0;
#endif
        spec_albedo = hm_mix(hm_specular_albedo(hm_image_f0(f0_d, rough_fresnel, roughness, grazing5), dfg, hm_energy_compensation_fdez_aguera(f0_d, dfg)),
                             hm_specular_albedo(hm_image_f0(base.rgb, rough_fresnel, roughness, grazing5), dfg, metal_compensation), metallic);
    }
    vec3 ambient_diffuse, ambient_specular;
    const bool probes = (global.feature_flags & FEATURE_PROBES) != 0u;
    ProbeLight probe = ProbeLight(vec3(0.0), vec3(1.0));
    if (probes) probe = probe_light(v_world, N, bent, normal_length, hm_normalize(mix(N, R, (1.0 - roughness) * (sqrt(1.0 - roughness) + roughness))));
    if ((global.feature_flags & FEATURE_IBL) != 0u) {
        vec3 irradiance = filtered_irradiance(bent, normal_length);
        vec3 prefiltered = textureLod(prefiltered_env, hm_rotate_y(R, global.ibl_rotation), roughness * global.ao_params.z).rgb;
        ambient_diffuse = diffuse_color * diffuse_weight * irradiance * global.ibl_intensity;
        ambient_specular = prefiltered * spec_albedo * global.ibl_intensity;
    } else {
        ambient_diffuse = global.ambient.rgb * diffuse_color * diffuse_weight;
        ambient_specular = global.ambient.rgb * spec_albedo;
    }
    if (probes) ambient_diffuse = diffuse_color * diffuse_weight * probe.irradiance;  // in place of the environment's or the ambient's
#ifdef HM_MATERIAL_EXT
    // The layers under uniform or image light (docs/material-extensions.md): the dielectric's
    // split-sum albedo with f90, sheen as its albedo E(NdotV) of the irradiance (the simplified
    // scaling of the base), clearcoat as its GGX albedo (F = 1) of the light along its own mirror
    // direction, weighted by the layer's Fresnel share; unlit is the base colour alone.
    {
        bool ibl = (global.feature_flags & FEATURE_IBL) != 0u;
        vec3 irradiance = probes ? probe.irradiance
                          : ibl  ? filtered_irradiance(bent, normal_length) * global.ibl_intensity
                                 : global.ambient.rgb;
        vec3 prefiltered = ibl ? textureLod(prefiltered_env, hm_rotate_y(R, global.ibl_rotation), roughness * global.ao_params.z).rgb * global.ibl_intensity
                               : global.ambient.rgb;
        float amb_weight = diffuse_weight;  // the share of the diffuse base the dielectric's specular leaves
        if (HM_EXT_HAS(g_ext.ext.flags, MATEXT_IOR | MATEXT_SPECULAR) || g_ext.iridescence > 0.0) {
            vec3 f0_d = g_ext.dielectric_f0, f0_m = base.rgb;
            hm_ext_image_f0(g_ext, NdotV, f0_d, f0_m);  // iridescence: the film's split-sum f0
            f0_d = hm_image_f0(f0_d, rough_fresnel, roughness, grazing5);
            f0_m = hm_image_f0(f0_m, rough_fresnel, roughness, grazing5);
            vec3 dielectric = fma(f0_d, vec3(dfg.x), vec3(g_ext.dielectric_f90 * dfg.y)) * dielectric_compensation;
            spec_albedo = mix(dielectric, hm_specular_albedo(f0_m, dfg, metal_compensation), metallic);
            ambient_diffuse = diffuse_color * (1.0 - hm_max3(dielectric)) * irradiance;
            ambient_specular = prefiltered * spec_albedo;
            amb_weight = 1.0 - hm_max3(dielectric);
        }
        // KHR_materials_diffuse_transmission: the diffuse base mixes in the light arriving at the
        // back (the irradiance about -N), tinted by the transmission colour, with the same share
        // of what the dielectric's specular does not reflect.
        float dt = hm_ext_diffuse_transmission(g_ext);
        if (dt > 0.0) {
            vec3 back_irradiance = ibl ? hm_sh_irradiance(global.ibl_sh, hm_rotate_y(-N, global.ibl_rotation)) * global.ibl_intensity : global.ambient.rgb;
            vec3 through = (1.0 - metallic) * amb_weight * g_ext.ext.diffuse_transmission.rgb * back_irradiance;
            ambient_diffuse = ambient_diffuse * (1.0 - dt) + through * dt;
        }
        vec3 layer = vec3(0.0);
        if (HM_EXT_HAS(g_ext.ext.flags, MATEXT_SHEEN)) {
            float e = hm_sheen_albedo(NdotV, g_ext.ext.sheen.a);
            float scale = 1.0 - hm_max3(g_ext.ext.sheen.rgb) * e;
            ambient_diffuse *= scale;
            ambient_specular *= scale;
            layer = g_ext.ext.sheen.rgb * e * irradiance;
        }
        if (HM_EXT_HAS(g_ext.ext.flags, MATEXT_CLEARCOAT)) {
            float NcdotV = max(hm_dot(g_ext.Nc, V), HM_MIN_NDOTV);
            vec3 Rc = g_ext.Nc * (2.0 * hm_dot(g_ext.Nc, V)) - V;
            vec2 dfg_c = textureLod(brdf_lut, hm_dfg_lut_uv(vec2(NcdotV, g_ext.ext.clearcoat_roughness), vec2(textureSize(brdf_lut, 0))), 0.0).rg;
            vec3 env_c = ibl ? textureLod(prefiltered_env, hm_rotate_y(Rc, global.ibl_rotation), g_ext.ext.clearcoat_roughness * global.ao_params.z).rgb *
                                   global.ibl_intensity
                             : global.ambient.rgb;
            ambient_diffuse *= 1.0 - g_ext.cc_weight;
            ambient_specular *= 1.0 - g_ext.cc_weight;
            layer = layer * (1.0 - g_ext.cc_weight) + g_ext.cc_weight * (dfg_c.x + dfg_c.y) * env_c;
            emissive *= 1.0 - g_ext.cc_weight;  // the coat lies over the emission too
        }
        ambient_specular += layer;  // the layers' ambient is specular-like (DEBUG_SPECULAR_ONLY shows it)
        if (HM_EXT_HAS(g_ext.ext.flags, MATEXT_UNLIT)) {
            diffuse = vec3(0.0);
            specular = vec3(0.0);
            ambient_diffuse = base.rgb;  // KHR_materials_unlit: the base colour is the output
            ambient_specular = vec3(0.0);
            ao_diffuse = vec3(1.0);
            emissive = vec3(0.0);
        }
    }
#endif
#ifdef HM_MATERIAL_TRANSMISSION
    // KHR_materials_transmission: the base's diffuse gives way to the light through the surface
    // in proportion to the factor; what the dielectric's specular does not reflect (1 - max of
    // its split-sum albedo) passes, tinted by the base colour, from the opaque scene behind.
    vec3 transmitted = vec3(0.0);
    if (HM_EXT_HAS(g_ext.ext.flags, MATEXT_TRANSMISSION) && !HM_EXT_HAS(g_ext.ext.flags, MATEXT_UNLIT)) {
        vec3 e = fma(hm_image_f0(g_ext.dielectric_f0, rough_fresnel, roughness, grazing5), vec3(dfg.x), vec3(g_ext.dielectric_f90 * dfg.y)) *
                 dielectric_compensation;
        float d_volume;
        vec3 behind = scene_behind(g_ext.ext, N, V, roughness, d_volume);
        // Direct light from behind crosses the same medium (its length: thickness x model scale).
        vec3 direct_through = direct.transmitted * hm_volume_attenuation(g_ext.ext.attenuation.rgb, g_ext.ext.attenuation.a, d_volume);
        ambient_diffuse *= hm_ext_transmission_weight(g_ext);  // the diffuse transmission's share is in ambient_diffuse already
        transmitted = direct_through + (g_ext.ext.transmission * (1.0 - metallic) * (1.0 - hm_max3(e))) * base.rgb * behind;
        // KHR_materials_volume_scatter (docs/material-extensions.md, a documented approximation):
        // of the light that enters, the share the medium takes from the straight path,
        // 1 - T(d) with T the Beer-Lambert transmittance over the refracted length, comes back
        // out as from a diffuse body whose albedo is the multi-scatter albedo (the text's
        // "perceived color ... after many bounces"), lit from both sides: every light's
        // E |N.L| / pi and the mean of the irradiance about N and -N. Isotropic (the anisotropy
        // washes out over many bounces). In a uniform surround with F = 0 and rho_ms = 1 this
        // returns the surround (T + (1 - T)), as the medium conserves energy.
        if (HM_EXT_HAS(g_ext.ext.flags, MATEXT_VOLUME_SCATTER) && d_volume > 0.0) {
            bool ibl = (global.feature_flags & FEATURE_IBL) != 0u;
            vec3 around = ibl ? (hm_sh_irradiance(global.ibl_sh, hm_rotate_y(N, global.ibl_rotation)) +
                                 hm_sh_irradiance(global.ibl_sh, hm_rotate_y(-N, global.ibl_rotation))) *
                                    (0.5 * global.ibl_intensity)
                              : global.ambient.rgb;
            vec3 T = hm_volume_attenuation(g_ext.ext.attenuation.rgb, g_ext.ext.attenuation.a, d_volume);
            transmitted += (g_ext.ext.transmission * (1.0 - metallic) * (1.0 - hm_max3(e))) * g_ext.ext.scatter.rgb * (vec3(1.0) - T) *
                           (direct.scattered * (1.0 / HM_PI) + around);
        }
    }
#endif
    // With probes the image light's reflection is normalised by the probes (Lazarov's
    // reflection-probe normalisation): the environment seen along the lobe's dominant direction,
    // scaled by what the probes receive about that direction over what the distant environment
    // gives there, so a lobe facing the sunlit ground reflects its light and one facing a
    // hidden sky less of it. (No environment and no ambient: nothing to scale.)
    if (probes) ambient_specular *= probe.reflection_scale;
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
            color = vec3(screen_space && (global.feature_flags & FEATURE_CONTACT_SHADOWS) != 0u ? texelFetch(contact_shadow, ivec2(gl_FragCoord.xy), 0).r : 1.0);
            break;
        case DEBUG_SHADOW_VISIBILITY: color = vec3(shadow_visibility); break;
        case DEBUG_IMAGE_LIGHT: {  // the image light with no occlusion: shading normal, AO 1
            bool ibl = (global.feature_flags & FEATURE_IBL) != 0u;
            vec3 irr = ibl ? filtered_irradiance(N, normal_length) * global.ibl_intensity : global.ambient.rgb;
            vec3 pre = ibl ? textureLod(prefiltered_env, hm_rotate_y(R, global.ibl_rotation), roughness * global.ao_params.z).rgb * global.ibl_intensity
                           : global.ambient.rgb;
            color = diffuse_color * diffuse_weight * irr + pre * spec_albedo;
            break;
        }
        case DEBUG_EMISSIVE: color = emissive; break;
        case DEBUG_UV: color = vec3(fract(v_uv), 0.0); break;
        default: color = diffuse + specular + ambient + emissive; break;
    }
    float alpha = base.a;  // used only by the blended pipeline
#ifdef HM_MATERIAL_TRANSMISSION
    if (debug == DEBUG_NONE || debug == DEBUG_DIFFUSE_ONLY) color += transmitted;
    if ((m.flags & MATERIAL_ALPHA_BLEND) == 0u) alpha = 1.0;  // an OPAQUE or MASK transmissive surface covers what is behind
#endif
    out_color = vec4(hm_sanitize(color), alpha);
}
