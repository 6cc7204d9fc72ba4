#version 460
#extension GL_GOOGLE_include_directive : require
// The path-traced reference: a progressive, unidirectional path tracer in compute, on every
// backend and device (no ray-tracing extension). Each invocation adds up to `counts.y` samples
// to its pixel's running sums (until the pixel holds `counts.x`) (RGBA32F: radiance and luminance, and luminance squared for the
// variance) and writes the mean into "hdr" for the tonemap pass.
// It shades with the raster path's material model through the same shaders/common functions:
// GGX + height-correlated Smith + Schlick specular with the LUT's multiple-scattering
// compensation, Lambert diffuse weighted by 1 - F (glTF Appendix B), normal maps, emission,
// alpha mask and blend, double-sided surfaces, every directional light (a shadow ray each where
// the light casts shadows), KHR_lights_punctual point and spot lights (one per vertex, picked
// uniformly, with a shadow ray to the light) and the environment, importance-sampled and combined with BSDF
// sampling by multiple importance sampling (balance heuristic). Russian roulette from bounce 3.
// Texture level of detail from a ray cone of the camera pixel's spread (Akenine-Moeller et al.
// 2019); the cone does not widen at bounces, so indirect texture lookups are never blurrier
// than the pixel footprint (unbiased, at the cost of some noise).
layout(local_size_x = 8, local_size_y = 8) in;

// Before the includes: pt_scene.glsl finds its tables through pc.bases.
layout(push_constant, std140) uniform PtPush {
    vec4 camera;      // x: pixel spread angle (rad), y: orthographic pixel size (world), z: near distance, w: 1 perspective
    vec4 background;  // rgb: camera rays that leave the scene without a seen environment; a: 0 none, 1 seen, 2 lights only
    uvec4 counts;     // x: samples every pixel should hold after this dispatch, y: at most this many per invocation, z: view, w: max bounces
    uvec4 env;        // x: environment face size, y: environment texels, z: seed, w: 1 = restart
    vec4 params;      // x: AO radius, y: the sentinel loop's trip count (2), z: 1 = rays through pixel centres (PixelFilter::Centre)
    uvec4 bases;      // pt_scene.glsl's second tables: x triangles, y environment CDF, z texels, w images
    // The probe atlas (camera.w == 2, ReferenceSettings::probes): the image is tiles of
    // PT_PROBE_TILE^2 pixels, one per probe of a grid, each pixel a cell of equal solid angle.
    vec4 probe_origin;  // xyz: the first probe's position, w: probes along y
    vec4 probe_step;    // xyz: the spacing of the grid, w: unused
} pc;

#include "bindings.glsl"
#include "parity.glsl"
#include "brdf.glsl"
#include "normal.glsl"
#include "ibl.glsl"
#include "pt_scene.glsl"
#include "pt_sampling.glsl"
#include "punctual.glsl"
#ifdef HM_MATERIAL_EXT  // the KHR_materials variant (path_trace_ext.comp): its records at set 3, binding 15
#define HM_MATERIAL_EXT_SET 3
#define HM_MATERIAL_EXT_BINDING 15
#endif
#include "material_ext.glsl"
#ifdef HM_MATERIAL_EXT
// The extension textures (docs/material-extensions.md, "Extension textures"), from the same
// slots, channels and transforms as the forward pass's set 3, read from the texel buffer:
// surface_at fills pt_ext_texel in the loop that samples the core textures (one pt_sample call
// site: every call is inlined), then hm_ext_textures reads it.
vec4 pt_ext_texel[15];
vec4 pt_ext_row(uint material, uint slot, uint k) { return uintBitsToFloat(pt_tables[material * PT_TEX_STRIDE + PT_EXT_ROW + 2u * slot + k]); }
#define HM_EXT_TEXEL(tex, slot, fallback) pt_ext_texel[slot]
#define HM_EXT_ROW(slot, k) pt_ext_row(material, slot, k)
#include "material_ext_texture_values.glsl"
#endif

// The running sums, one r32f layer per value: layers 0-3 the sum (rgb: radiance, a: luminance),
// 4-7 the second sum (x: luminance^2, y: the pixel's samples, z: probe rays whose first hit was
// a back face, w: rejected samples). WebGPU core
// reads and writes storage images only in r32 formats; float32 layers hold the same values as
// the two rgba32f images they replace.
layout(set = 3, binding = 11, r32f) uniform image2DArray pt_accum;
layout(set = 3, binding = 13, rgba32f) uniform writeonly image2D pt_hdr;
// x: rays traced by this dispatch (benchmarks); y: invocations whose loops Mesa's limiter cut.
layout(set = 3, binding = 14, std430) buffer PtStats { uint pt_rays; uint pt_cut; };


// The probe atlas's tile: PT_PROBE_TILE x PT_PROBE_TILE cells of equal solid angle, x along
// the azimuth about +Y and y along cos(theta) from +1 to -1 (renderer/orchestrator/src/probe_volume.cpp
// projects the cells' means with the same directions).
#define PT_PROBE_TILE 16

#define VIEW_FULL 0u
#define VIEW_SHADOW 1u
#define VIEW_AO 2u
#define VIEW_IBL 3u

const vec3 kLuminance = vec3(0.2126, 0.7152, 0.0722);

struct Surface {
    vec3 p;        // world position
    vec3 ng;       // geometric normal, on the side the ray came from
    vec3 n;        // shading normal (interpolated, normal-mapped), same side
    vec3 base;     // base colour (linear)
    float metallic, roughness, a;
    vec3 f0, diffuse, emissive;
    vec3 compensation;  // multiple-scattering energy compensation of this view
    float NdotV;
    vec2 dfg;
#ifdef HM_MATERIAL_EXT
    HmExtSurface ext;
    bool front;    // the ray hit the triangle's front side (entering a volume)
    float p_t;     // probability of sampling the transmission lobe (0: none)
    float p_cc;    // of a reflection sample, the probability of the clearcoat's VNDF (0: no coat)
    float a_cc;    // the coat's GGX alpha
    float p_dt;    // of a reflection-lobe sample, the probability of the diffuse BTDF's (0: none)
#endif
};

vec3 bary_vec3(vec3 a, vec3 b, vec3 c, vec3 w) { return a * w.x + b * w.y + c * w.z; }


// Everything the shading needs at a hit, with texture LOD from the ray cone's width there and
// the material textures read at the barycentrics `uv_bary` (the hit's own, or at the camera hit
// a point of the pixel's footprint on the triangle's plane: see trace_sample).
Surface surface_at(PtRay ray, PtHit hit, float cone_width, vec3 uv_bary) {
    Surface s;
    uint tri = hit.tri;
    vec4 t0 = pt_geometry[PT_TRIANGLES + tri * 3u], t1 = pt_geometry[PT_TRIANGLES + tri * 3u + 1u], t2 = pt_geometry[PT_TRIANGLES + tri * 3u + 2u];
    GPUInstanceData inst = pt_instances[floatBitsToUint(t0.w)];
    uint material = inst.material_index;
    GPUMaterialData m = materials[material];
    uint i0 = pt_vertex_index(tri, 0u), i1 = pt_vertex_index(tri, 1u), i2 = pt_vertex_index(tri, 2u);
    vec3 w = hit.bary;
    s.p = bary_vec3(t0.xyz, t1.xyz, t2.xyz, w);
    vec3 e1 = t1.xyz - t0.xyz, e2 = t2.xyz - t0.xyz;
    vec3 ng = hm_normalize(hm_cross(e1, e2)) * inst.det_sign;  // the front side (CCW, mirrored instances flipped)
    bool front = hm_dot(ng, ray.dir) < 0.0;
    vec3 n_obj = bary_vec3(pt_vertex_vec3(i0, 3u), pt_vertex_vec3(i1, 3u), pt_vertex_vec3(i2, 3u), w);
    vec4 tan_obj = pt_vertex_vec4(i0, 6u) * w.x + pt_vertex_vec4(i1, 6u) * w.y + pt_vertex_vec4(i2, 6u) * w.z;
    vec4 color = pt_vertex_vec4(i0, 14u) * w.x + pt_vertex_vec4(i1, 14u) * w.y + pt_vertex_vec4(i2, 14u) * w.z;
    vec3 N = hm_normalize(hm_mul3(inst.normal_matrix, n_obj));
    if (hm_dot(N, N) == 0.0) N = ng;
    vec4 tangent = vec4(hm_mul3(mat3(inst.model), tan_obj.xyz), tan_obj.w * inst.det_sign);

    // Ray cone footprint -> uv gradients per uv set: footprint width over |cos| on the
    // surface, times the triangle's uv-to-world length ratio.
    HmUvInputs uvs;
    pt_hit_uvs(tri, uv_bary, uvs.uv0, uvs.uv1);
    float world_area = length(hm_cross(e1, e2));
    float cos_t = max(abs(hm_dot(ng, ray.dir)), 1e-4);
    vec2 a0 = pt_vertex_vec2(i0, 10u), b0 = pt_vertex_vec2(i1, 10u), c0 = pt_vertex_vec2(i2, 10u);
    vec2 a1 = pt_vertex_vec2(i0, 12u), b1 = pt_vertex_vec2(i1, 12u), c1 = pt_vertex_vec2(i2, 12u);
    float uv0_area = abs((b0.x - a0.x) * (c0.y - a0.y) - (c0.x - a0.x) * (b0.y - a0.y));
    float uv1_area = abs((b1.x - a1.x) * (c1.y - a1.y) - (c1.x - a1.x) * (b1.y - a1.y));
    float g0 = world_area > 0.0 ? cone_width / cos_t * sqrt(uv0_area / world_area) : 0.0;
    float g1 = world_area > 0.0 ? cone_width / cos_t * sqrt(uv1_area / world_area) : 0.0;
    uvs.dx0 = vec2(g0, 0.0);
    uvs.dy0 = vec2(0.0, g0);
    uvs.dx1 = vec2(g1, 0.0);
    uvs.dy1 = vec2(0.0, g1);

    // One pt_sample call site for all material textures (every call is inlined): the five core
    // ones, then (extension variant) the extension textures the material samples.
    vec4 texel[5];
#ifdef HM_MATERIAL_EXT
    GPUMaterialExt ext_rec = material_ext[material];
    const uint ext_bits = ext_rec.textures;
    const uint n_tex = ext_bits != 0u ? PT_EXT_SLOT + EXTTEX_COUNT : 5u;
#else
    const uint n_tex = 5u;
#endif
    for (uint t = 0u; t < n_tex; ++t) {
        if (t < 5u) {
            texel[t] = t == TEX_OCCLUSION ? vec4(1.0) : pt_sample(material, t, hm_material_uv(material, t, uvs));
            continue;
        }
#ifdef HM_MATERIAL_EXT
        uint slot = t - PT_EXT_SLOT;
        pt_ext_texel[slot] = vec4(1.0);
        if ((ext_bits & (1u << slot)) != 0u)
            pt_ext_texel[slot] = pt_sample(material, t, hm_transform_uv(pt_ext_row(material, slot, 0u), pt_ext_row(material, slot, 1u), uvs));
#endif
    }
    vec4 base = texel[TEX_BASE_COLOR] * m.base_color_factor * color;
    vec4 mr = texel[TEX_METALLIC_ROUGHNESS];
    s.metallic = clamp(mr.b * m.metallic_factor, 0.0, 1.0);
    s.roughness = clamp(mr.g * m.roughness_factor, 0.0, 1.0);
    s.emissive = texel[TEX_EMISSIVE].rgb * m.emissive_factor.rgb;
    if (!front) {  // only double-sided triangles are hit from behind (pt_accept)
        N = -N;
        ng = -ng;
    }
    const vec3 n_interp = N;  // before the normal map: the clearcoat's normal
    if ((m.flags & MATERIAL_HAS_NORMAL_MAP) != 0u) N = hm_perturb_normal(N, tangent, hm_decode_normal_rgb(texel[TEX_NORMAL].rgb, m.normal_scale));
    s.ng = ng;
    s.n = N;
    s.base = base.rgb;
    s.a = hm_alpha(s.roughness);
    s.f0 = hm_mix(vec3(HM_DIELECTRIC_F0), base.rgb, s.metallic);
    s.diffuse = base.rgb * (1.0 - s.metallic);
    s.NdotV = max(hm_dot(N, -ray.dir), HM_MIN_NDOTV);
    s.dfg = textureLod(pt_brdf_lut, hm_dfg_lut_uv(vec2(s.NdotV, s.roughness), vec2(textureSize(pt_brdf_lut, 0))), 0.0).rg;
#ifdef HM_MATERIAL_EXT
    vec3 Nc = n_interp;  // the coat's normal: before normal mapping, or its own texture in the same frame
    if (ext_bits != 0u) {
        HmExtTextureValues ext_tex = hm_ext_textures(material, ext_bits, uvs);
        float thickness = ext_rec.thickness;
        hm_apply_ext_textures(ext_rec, ext_tex);
        ext_rec.thickness = thickness;  // the volume text: ray tracers ignore the thickness texture (they trace the distance)
        if (ext_tex.has_clearcoat_normal) Nc = hm_perturb_normal(n_interp, tangent, ext_tex.clearcoat_normal);
    }
    s.ext = hm_ext_surface(ext_rec, base.rgb, s.metallic, Nc, -ray.dir);
    hm_ext_anisotropy_frame(s.ext, N, tangent, vec3(1.0, 0.5, 1.0));  // the anisotropic lobe's tangent frame
    s.front = front;
    // KHR_materials_transmission: the dielectric's transmitted share, sampled on its own (no
    // MIS); the reflection lobes get the rest of the samples (bsdf_pdf).
    float t_share = (s.ext.ext.flags & MATEXT_TRANSMISSION) != 0u ? s.ext.ext.transmission * (1.0 - s.metallic) : 0.0;
    s.p_t = t_share > 0.0 && pc.counts.z == VIEW_FULL ? clamp(t_share, 0.05, 0.9) : 0.0;  // the truth views reflect only
    // The coat's lobe is narrower than the base's: sampled by its own VNDF in proportion to its
    // view-dependent weight (at least 0.1 of the reflection samples, at most half).
    s.p_cc = s.ext.cc_weight > 0.0 ? clamp(4.0 * s.ext.cc_weight, 0.1, 0.5) : 0.0;
    s.a_cc = hm_alpha(s.ext.ext.clearcoat_roughness);
    // KHR_materials_diffuse_transmission: the Lambertian BTDF is cosine-sampled about -n in
    // proportion to its share of the dielectric's diffuse (held in [0.05, 0.9]).
    float dt_share = hm_ext_diffuse_transmission(s.ext) * (1.0 - s.metallic);
    s.p_dt = dt_share > 0.0 && (s.ext.ext.flags & MATEXT_UNLIT) == 0u ? clamp(dt_share, 0.05, 0.9) : 0.0;
    s.f0 = hm_mix(s.ext.dielectric_f0, base.rgb, s.metallic);
    if ((s.ext.ext.flags & MATEXT_UNLIT) != 0u) s.emissive = base.rgb;  // unlit: the base colour, no scattering (brdf_cos is 0)
#endif
    s.compensation = (global.feature_flags & FEATURE_MULTISCATTER) != 0u ? hm_energy_compensation(s.f0, s.dfg) : vec3(1.0);
    return s;
}

// BRDF x cos(theta_L): the forward pass's direct-light expression for one direction.
vec3 brdf_cos(Surface s, vec3 V, vec3 L) {
    float NdotL = hm_dot(s.n, L);
#ifdef HM_MATERIAL_EXT
    // KHR_materials_diffuse_transmission: a direction behind the surface (both normals) meets
    // the diffuse BTDF (the forward pass's hm_ext_diffuse_transmission_light).
    if (s.p_dt > 0.0 && NdotL < 0.0 && hm_dot(s.ng, L) < 0.0) return hm_ext_diffuse_transmission_light(s.ext, s.n, V, L, s.NdotV, vec3(1.0));
#endif
    if (NdotL <= 0.0 || hm_dot(s.ng, L) <= 0.0) return vec3(0.0);
#ifdef HM_MATERIAL_EXT
    vec3 d = vec3(0.0), sp = vec3(0.0);
    hm_ext_light(s.ext, s.n, V, L, s.NdotV, NdotL, s.a, s.diffuse, s.compensation, vec3(1.0), d, sp);
    return d + sp;
#endif
    vec3 H = hm_normalize(V + L);
    float NdotH = clamp(hm_dot(s.n, H), 0.0, 1.0);
    float VdotH = clamp(hm_dot(V, H), 0.0, 1.0);
    vec3 diffuse = s.diffuse * ((1.0 - F_Schlick_dielectric(VdotH)) * Fd_Lambert());
    vec3 specular = hm_specular_brdf(s.NdotV, NdotL, NdotH, VdotH, s.a, s.f0) * s.compensation;
    return (diffuse + specular) * NdotL;
}

// Probability of sampling the specular lobe: its albedo against the diffuse lobe's.
float specular_probability(Surface s) {
    float spec = dot(hm_specular_albedo(s.f0, s.dfg, s.compensation), kLuminance);
    float diff = dot(s.diffuse, kLuminance) * (1.0 - HM_DIELECTRIC_F0);
    if (diff <= 0.0) return 1.0;
    if (spec <= 0.0) return 0.0;
    return clamp(spec / (spec + diff), 0.1, 0.9);
}

float bsdf_pdf(Surface s, vec3 V, vec3 L, float p_spec) {
    float NdotL = hm_dot(s.n, L);
#ifdef HM_MATERIAL_EXT
    if (s.p_dt > 0.0 && NdotL < 0.0) return (1.0 - s.p_t) * s.p_dt * -NdotL / HM_PI;  // the diffuse BTDF's cosine lobe about -n
#endif
    if (NdotL <= 0.0) return 0.0;
    vec3 H = hm_normalize(V + L);
    float NdotH = clamp(hm_dot(s.n, H), 0.0, 1.0);
#ifndef HM_MATERIAL_EXT
    return p_spec * pt_vndf_pdf(s.NdotV, NdotH, s.a) + (1.0 - p_spec) * NdotL / HM_PI;
#else
    float pdf = p_spec * pt_vndf_pdf(s.NdotV, NdotH, s.a) + (1.0 - p_spec) * NdotL / HM_PI;
    if (s.p_cc > 0.0) {
        float NcdotL = hm_dot(s.ext.Nc, L);
        float coat = NcdotL > 0.0 ? pt_vndf_pdf(max(hm_dot(s.ext.Nc, V), HM_MIN_NDOTV), clamp(hm_dot(s.ext.Nc, H), 0.0, 1.0), s.a_cc) : 0.0;
        pdf = mix(pdf, coat, s.p_cc);
    }
    pdf *= (1.0 - s.p_t) * (1.0 - s.p_dt);  // the reflection lobes' share of the samples
    return pdf;
#endif
}

#ifdef HM_MATERIAL_EXT
// The sampled wavelength of a path through a dispersive volume (KHR_materials_dispersion): one
// colour channel per path, at these dominant wavelengths of the sRGB primaries (nm).
const vec3 kChannelWavelength = vec3(611.0, 549.0, 464.0);

// The text's IOR at wavelength lambda from the central IOR (n_d) and the Abbe number 20 / dispersion.
float dispersion_ior(float nd, float dispersion, float lambda) {
    return max(nd + (nd - 1.0) * dispersion / 20.0 * (523655.0 / (lambda * lambda) - 1.5168), 1.0);
}

float smith_g1(float NdotX, float a) {
    float a2 = a * a;
    return 2.0 * NdotX / (NdotX + sqrt(a2 + (1.0 - a2) * NdotX * NdotX));
}

// One sample of the transmission lobe (KHR_materials_transmission, _volume, _dispersion): a
// microfacet normal h from the base's VNDF, then
// - thin-walled (no volume): the reflection about h mirrored through the surface: the ray goes
//   on without bending, blurred by the roughness (the text's H_T = normalize(V - 2 (N.L) N + L));
// - volume: refraction about h by Snell's law with the IOR (entering: 1 -> ior, leaving: ior ->
//   1), the text's Fresnel F_TR (Schlick on the dense side, 1 at total internal reflection);
//   the share (1 - F_d(V.h)) the reflection lobe leaves is refracted with probability
//   (1 - F_TR) / (1 - F_d) and reflected otherwise, so reflection totals F_TR.
// `weight`: BTDF x |cos| / pdf = tint x (1 - metallic) x transmission x (1 - max F_d) x G2 / G1(V)
// x the layers over it (sheen scaling, 1 - clearcoat weight), over p_t. `crossed`: the ray went
// through the surface. `channel`: the path's colour channel (3: not chosen yet), chosen at the
// first dispersive refraction (throughput x 3 for the chosen channel, 0 for the others).
struct TransmissionSample {
    vec3 L, weight;  // weight 0: no sample
    bool crossed;
};
// (A struct, not out parameters: SPIRV-Cross made one inout, and Mesa's GL compiler warned
// about the caller's uninitialized copy.)
TransmissionSample sample_transmission(Surface s, vec3 V, vec4 u, inout uint channel, inout vec3 throughput) {
    TransmissionSample r = TransmissionSample(vec3(0.0), vec3(0.0), false);
    GPUMaterialExt e = s.ext.ext;
    vec3 t, b;
    hm_basis(s.n, t, b);
    vec3 v_local = vec3(hm_dot(V, t), hm_dot(V, b), max(hm_dot(V, s.n), HM_MIN_NDOTV));
    vec3 h = hm_to_world(pt_sample_vndf(normalize(v_local), s.a, u.xy), s.n);
    float VdotH = hm_dot(V, h);
    if (VdotH <= 0.0) return r;
    vec3 F_d = hm_fresnel_f90(s.ext.dielectric_f0, s.ext.dielectric_f90, VdotH);
    vec3 tint = s.base;
    bool volume = (e.flags & MATEXT_VOLUME) != 0u && e.thickness > 0.0;
    if (!volume) {
        vec3 R = h * (2.0 * VdotH) - V;
        float NdotR = hm_dot(s.n, R);
        if (NdotR <= 0.0) return r;
        r.L = R - s.n * (2.0 * NdotR);
        r.crossed = true;
    } else {
        float nd = e.ior == 0.0 ? 1.5 : e.ior;
        if ((e.flags & MATEXT_DISPERSION) != 0u && e.dispersion > 0.0) {
            if (channel > 2u) {
                channel = min(uint(u.w * 3.0), 2u);
                vec3 mask = vec3(0.0);
                mask[channel] = 3.0;
                throughput *= mask;
            }
            nd = dispersion_ior(nd, e.dispersion, kChannelWavelength[channel]);
        }
        float eta = s.front ? 1.0 / nd : nd;  // eta_i / eta_o
        float sin2_o = eta * eta * (1.0 - VdotH * VdotH);
        float F_tr = 1.0;  // total internal reflection (f90 not scaled by specularFactor, as the volume text says)
        if (sin2_o < 1.0) {
            float cos_o = sqrt(1.0 - sin2_o);
            F_tr = hm_max3(hm_fresnel_f90(s.ext.dielectric_f0, s.ext.dielectric_f90, eta <= 1.0 ? VdotH : cos_o));
        }
        float q = clamp((1.0 - F_tr) / max(1.0 - hm_max3(F_d), 1e-6), 0.0, 1.0);
        if (u.z < q) {
            float cos_o = sqrt(max(1.0 - sin2_o, 0.0));
            r.L = hm_normalize(h * (eta * VdotH - cos_o) - V * eta);
            if (hm_dot(r.L, s.n) >= 0.0 || hm_dot(r.L, h) >= 0.0) return r;
            r.crossed = true;
        } else {  // reflected inside the share: not tinted
            r.L = h * (2.0 * VdotH) - V;
            if (hm_dot(s.n, r.L) <= 0.0) return r;
            tint = vec3(1.0);
        }
    }
    float NdotL = abs(hm_dot(s.n, r.L));
    float g = V_SmithGGXCorrelated(s.NdotV, NdotL, s.a) * 4.0 * s.NdotV * NdotL / smith_g1(s.NdotV, s.a);
    float layers = 1.0 - s.ext.cc_weight;
    if ((e.flags & MATEXT_SHEEN) != 0u) layers *= hm_sheen_scaling(e.sheen.rgb, s.NdotV, max(NdotL, HM_MIN_NDOTV), e.sheen.a);
    r.weight = tint * ((1.0 - s.metallic) * e.transmission * (1.0 - hm_max3(F_d)) * g * layers / s.p_t);
    return r;
}
#endif

vec3 sample_bsdf(Surface s, vec3 V, float p_spec, vec3 u) {
#ifdef HM_MATERIAL_EXT
    if (u.x < s.p_dt) return hm_to_world(pt_cosine_sample(u.yz), -s.n);  // the diffuse BTDF (bsdf_pdf)
    u.x = (u.x - s.p_dt) / (1.0 - s.p_dt);
    if (u.x < s.p_cc) {  // the clearcoat's VNDF about its own normal
        vec3 t, b;
        hm_basis(s.ext.Nc, t, b);
        vec3 v_local = vec3(hm_dot(V, t), hm_dot(V, b), max(hm_dot(V, s.ext.Nc), HM_MIN_NDOTV));
        vec3 h = hm_to_world(pt_sample_vndf(normalize(v_local), s.a_cc, u.yz), s.ext.Nc);
        return h * (2.0 * hm_dot(V, h)) - V;
    }
    u.x = (u.x - s.p_cc) / (1.0 - s.p_cc);
#endif
    if (u.x < p_spec) {
        vec3 t, b;
        hm_basis(s.n, t, b);
        vec3 v_local = vec3(hm_dot(V, t), hm_dot(V, b), max(hm_dot(V, s.n), HM_MIN_NDOTV));
        vec3 h = hm_to_world(pt_sample_vndf(normalize(v_local), s.a, u.yz), s.n);
        return h * (2.0 * hm_dot(V, h)) - V;
    }
    return hm_to_world(pt_cosine_sample(u.yz), s.n);
}

vec4 rand4(inout uint st) { return vec4(pt_rand(st), pt_rand(st), pt_rand(st), pt_rand(st)); }

// Barycentrics (possibly outside [0, 1]: the triangle's plane extends) where `ray` meets the
// plane of triangle `tri`; `fallback` if it runs parallel to it.
vec3 pt_plane_bary(uint tri, PtRay ray, vec3 fallback) {
    vec3 p0 = pt_tri_vertex(tri, 0u), e1 = pt_tri_vertex(tri, 1u) - p0, e2 = pt_tri_vertex(tri, 2u) - p0;
    vec3 n = hm_cross(e1, e2);
    float dn = hm_dot(ray.dir, n);
    if (abs(dn) < 1e-12) return fallback;
    vec3 q = ray.org + ray.dir * (hm_dot(p0 - ray.org, n) / dn) - p0;
    float d00 = hm_dot(e1, e1), d01 = hm_dot(e1, e2), d11 = hm_dot(e2, e2), d20 = hm_dot(q, e1), d21 = hm_dot(q, e2);
    float den = d00 * d11 - d01 * d01;
    if (!(abs(den) > 0.0)) return fallback;
    float v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
    return vec3(1.0 - v - w, v, w);
}

// The camera ray through a jittered point of the pixel (box filter), as the raster camera
// projects: perspective rays from the eye, starting at the near plane; orthographic rays
// parallel to the view axis.
PtRay camera_ray(vec2 pixel, out float t_near) {
    vec2 ndc = pixel * global.screen_size.zw * 2.0 - 1.0;
    mat4 P = global.projection;
    mat3 to_world = transpose(mat3(global.view));  // the view matrix is rigid
    vec3 origin, dir;
    if (pc.camera.w > 0.5) {
        vec3 d = vec3((ndc.x + P[2][0]) / P[0][0], (ndc.y + P[2][1]) / P[1][1], -1.0);
        dir = hm_normalize(to_world * d);
        origin = global.camera_position.xyz;
        t_near = pc.camera.z * length(d);
    } else {
        vec3 o = vec3((ndc.x - P[3][0]) / P[0][0], (ndc.y - P[3][1]) / P[1][1], 0.0);
        origin = global.camera_position.xyz + to_world * o;
        dir = hm_normalize(to_world * vec3(0.0, 0.0, -1.0));
        t_near = pc.camera.z;
    }
    return pt_make_ray(origin, dir);
}

// The probe atlas's ray through a jittered point of pixel px's cell: from its tile's probe, in
// the cell's direction (equal-area: uniform in azimuth and in cos(theta) about +Y).
PtRay probe_ray(ivec2 px, vec2 jitter) {
    ivec2 tile = px / PT_PROBE_TILE, cell = px - tile * PT_PROBE_TILE;
    int ny = int(pc.probe_origin.w);
    vec3 index = vec3(float(tile.x), float(tile.y % ny), float(tile.y / ny));
    float phi = 6.28318530718 * (float(cell.x) + jitter.x) / float(PT_PROBE_TILE);
    float z = 1.0 - 2.0 * (float(cell.y) + jitter.y) / float(PT_PROBE_TILE);
    float r = sqrt(max(0.0, 1.0 - z * z));
    return pt_make_ray(pc.probe_origin.xyz + index * pc.probe_step.xyz, vec3(r * cos(phi), z, r * sin(phi)));
}

// A probe ray's first hit, back faces of single-sided triangles counted, was a back face (main() counts them).
bool pt_probe_back = false;

// One path as a state machine with a single traversal call site in a single loop: each
// iteration traces one ray, either the path's next segment or the shadow ray of one
// next-event candidate. SwiftShader's compiler (Subzero) grows with the nesting of loops
// around the traversal; the bounce loop with a light loop inside it never finished compiling.
vec3 trace_sample(ivec2 px, uint sample_index, inout uint rays) {
    uint st = pt_hash(uint(px.x) + pt_hash(uint(px.y) + pt_hash(sample_index + pt_hash(pc.env.z))));
    vec2 jitter = vec2(pt_rand(st), pt_rand(st));  // drawn either way: the rest of the sequence stays
    // The pixel's texture footprint: a truth pixel is the pixel's area, filtered by supersampling
    // (the raster's mips and anisotropic taps approximate that integral). So the camera hit reads
    // its textures at level 0 (no ray cone there) at a uniform point of the pixel: with the box
    // filter the ray's own point; through the pixel centre (PixelFilter::Centre) the point where
    // the ray through the jittered position meets the hit triangle's plane, so geometry stays at
    // the centre and textures are still the footprint's average. (A cone of the pixel's width
    // there, before issue 35, blurred them a second time, isotropically by the footprint's long
    // axis: 70 % of the image light's error on the demo was its blur of the checker torus.)
    const vec2 tex_jitter = jitter;
    if (pc.params.z > 0.5) jitter = vec2(0.5);
    float t_near;
    const bool probe = pc.camera.w > 1.5;
    PtRay ray;
    if (probe) {
        ray = probe_ray(px, jitter);
    } else {
        ray = camera_ray(vec2(px) + jitter, t_near);
        // Primary hits start at the near plane: move the origin there (t_min of a watertight test is 0).
        ray = pt_make_ray(ray.org + ray.dir * t_near, ray.dir);
    }
    bool has_env = pc.background.a > 0.5;
    uint view = pc.counts.z;
    float cone_width = pc.camera.y, cone_spread = pc.camera.x;

    vec3 radiance = vec3(0.0), throughput = vec3(1.0);
    float last_pdf = 0.0;
    uint n = pc.env.x;
    uint bounce = 0u;
    uint alpha_seed = pt_hash(st);
    // The shadow ray in flight (shadow = true): its length and what it adds when unoccluded.
    bool shadow = false;
    float t_max = PT_FAR;
    vec3 pending = vec3(0.0);
    // The surface whose next-event candidates are being traced, and the next candidate.
    Surface s;
    vec3 V = vec3(0.0);
    float p_spec = 0.0;
    uint k = 0u, candidates = 0u, lights = 0u, punctual = 0u;
#ifdef HM_MATERIAL_EXT
    uint channel = 3u;  // the colour channel of a dispersive path; 3: all
    bool in_medium = false;
    vec3 medium_sigma = vec3(0.0);  // KHR_materials_volume's attenuation coefficient inside
    vec4 medium_scatter = vec4(0.0);  // KHR_materials_volume_scatter: rgb single-scatter albedo, a: g
#endif
    // The probe atlas first traces its ray once with back faces counted (the one traversal
    // call site: SwiftShader's compiler grows with each), to find probes inside closed meshes.
    bool probe_check = probe;
    for (;;) {
        ray.back_faces = probe_check;
        PtHit hit = pt_trace(ray, t_max, shadow, alpha_seed);
        ++rays;
        if (probe_check) {
            probe_check = false;
            pt_probe_back = hit.tri != PT_NO_HIT && pt_is_back(ray, hit.tri);
            continue;
        }
#ifdef HM_MATERIAL_EXT
        // Along a segment inside a volume (a shadow ray from inside is occluded by the volume's
        // own boundary, so only path segments are attenuated): Beer-Lambert, or with
        // KHR_materials_volume_scatter a free flight. The distance is sampled from one channel's
        // sigma_t, the channel picked in proportion to the throughput (the one-sample model over
        // the three channels' exponentials: pdf = sum_c w_c sigma_c exp(-sigma_c t)); short of
        // the boundary the path scatters there (weight sigma_s exp(-sigma_t t) / pdf, then a
        // Henyey-Greenstein direction), else it reaches the boundary (exp(-sigma_t d) / P(t > d)).
        if (!shadow && in_medium) {
            float d = hit.tri == PT_NO_HIT ? PT_FAR : hit.t;
            float wsum = throughput.x + throughput.y + throughput.z;
            if (medium_scatter.rgb != vec3(0.0) && wsum > 0.0) {
                vec3 w = throughput / wsum;
                float uc = pt_rand(st), uf = pt_rand(st);
                uint c = uc < w.x ? 0u : uc < w.x + w.y ? 1u : 2u;
                float t = medium_sigma[c] > 0.0 ? -log(1.0 - uf) / medium_sigma[c] : PT_FAR;
                if (t < d) {
                    vec3 tr = exp(-medium_sigma * t);
                    throughput *= medium_sigma * medium_scatter.rgb * tr / dot(w, medium_sigma * tr);
                    if (view != VIEW_FULL || bounce > pc.counts.w) break;  // a scattering event is a path vertex
                    vec3 dir = pt_sample_hg(ray.dir, medium_scatter.a, vec2(pt_rand(st), pt_rand(st)));
                    ray = pt_make_ray(ray.org + ray.dir * t, dir);
                    last_pdf = -1.0;  // next-event estimation does not reach into a volume: the light found counts in full
                    if (bounce >= 3u) {
                        float q = clamp(max(throughput.x, max(throughput.y, throughput.z)), 0.05, 0.95);
                        if (pt_rand(st) >= q) break;
                        throughput /= q;
                    }
                    t_max = PT_FAR;
                    ++bounce;
                    alpha_seed = pt_hash(st);
                    continue;
                }
                vec3 tr = exp(-medium_sigma * d);
                float p_pass = dot(w, tr);
                throughput = p_pass > 0.0 ? throughput * tr / p_pass : vec3(0.0);
            } else {
                throughput *= exp(-medium_sigma * d);
            }
        }
#endif
        if (shadow) {
            if (hit.tri == PT_NO_HIT) radiance += pending;
        } else {
            if (hit.tri == PT_NO_HIT) {
                if (bounce == 0u) {
                    if (view == VIEW_SHADOW || view == VIEW_AO) return vec3(1.0);
                    if (probe) return has_env ? pt_env_radiance(ray.dir) : global.ambient.rgb;  // what lights the probe
                    return has_env && pc.background.a < 1.5 ? pt_env_radiance(ray.dir) : pc.background.rgb;
                }
                if (has_env) {
                    float pe = pt_env_pdf(ray.dir, n);
#ifdef HM_MATERIAL_EXT
                    // last_pdf < 0: a transmission sample, which next-event estimation does not cover
                    radiance += throughput * pt_env_radiance(ray.dir) * (last_pdf < 0.0 ? 1.0 : last_pdf / (last_pdf + pe));
#else
                    radiance += throughput * pt_env_radiance(ray.dir) * (last_pdf / (last_pdf + pe));
#endif
                } else {
                    radiance += throughput * global.ambient.rgb;
                }
                break;
            }
            cone_width += cone_spread * hit.t;
            if (bounce == 0u) {  // (the probe atlas: PixelFilter::Box, the hit's own barycentrics)
                float unused;
                vec3 uv_bary = pc.params.z > 0.5 ? pt_plane_bary(hit.tri, camera_ray(vec2(px) + tex_jitter, unused), hit.bary) : hit.bary;
                s = surface_at(ray, hit, 0.0, uv_bary);
            } else {
                s = surface_at(ray, hit, cone_width, hit.bary);
            }
            V = -ray.dir;
            if (view == VIEW_FULL) radiance += throughput * s.emissive;
            if (view == VIEW_FULL && bounce > pc.counts.w) break;  // this vertex only closes the previous one's light paths
            // Next-event estimation: every directional light (delta lights, no MIS), one
            // punctual light chosen uniformly (its value divided by the choice's probability
            // 1 / count: exact for one light, unbiased and noisier for many; a loop over all of
            // them would spend Mesa's loop budget), then the environment, weighted against
            // BSDF sampling. The two truth views use the same
            // candidates: the shadow light's visibility, or cosine-weighted visibility within
            // the AO radius.
            p_spec = specular_probability(s);
            lights = view == VIEW_FULL ? global.light_count : 0u;
            punctual = view == VIEW_FULL && global.punctual.x > 0u ? 1u : 0u;
            candidates = view == VIEW_SHADOW ? min(global.light_count, 1u)
                         : view == VIEW_AO   ? 1u
                                             : lights + punctual + (has_env ? 1u : 0u);
            k = 0u;
        }

        // The next candidate that needs a shadow ray; the others add their value now.
        shadow = false;
        for (; k < candidates && !shadow;) {
            vec3 L, value;
            float t_light = PT_FAR;
            bool test = true;
            if (view == VIEW_SHADOW) {
                L = -hm_normalize(global.lights[global.shadow_light].direction_intensity.xyz);
                value = vec3(hm_dot(s.ng, L) > 0.0 ? 1.0 : 0.0);
            } else if (view == VIEW_AO) {
                L = hm_to_world(pt_cosine_sample(rand4(st).xy), s.n);
                value = vec3(hm_dot(s.ng, L) > 0.0 ? 1.0 : 0.0);
                t_light = pc.params.x;
            } else if (k < lights) {
                GPUDirectionalLight light = global.lights[k];
                L = -hm_normalize(light.direction_intensity.xyz);
                value = throughput * brdf_cos(s, V, L) * light.color_shadow.rgb * light.direction_intensity.w;
                test = light.color_shadow.w > 0.5;
            } else if (k < lights + punctual) {
                uint count = global.punctual.x;
                uint pick = min(uint(pt_rand(st) * float(count)), count - 1u);
                HmPunctualSample ls = hm_punctual_irradiance(punctual_lights[pick], s.p);
                L = ls.L;
                value = throughput * brdf_cos(s, V, L) * ls.irradiance * float(count);
                t_light = ls.dist;  // the shadow ray ends at the light
            } else {
                float pe;
                L = pt_env_sample(rand4(st), n, pe);
                vec3 f = brdf_cos(s, V, L);
                value = pe > 0.0 && f != vec3(0.0) ? throughput * f * pt_env_radiance(L) * (1.0 / (pe + bsdf_pdf(s, V, L, p_spec))) : vec3(0.0);
                test = view != VIEW_IBL;  // one bounce, no visibility
            }
            ++k;
            if (value == vec3(0.0)) continue;
            if (!test) {
                radiance += value;
                continue;
            }
            shadow = true;
            pending = value;
            t_max = t_light;
#ifdef HM_MATERIAL_EXT
            ray = pt_make_ray(pt_offset(s.p, hm_dot(s.ng, L) < 0.0 ? -s.ng : s.ng), L);  // behind: the diffuse BTDF's side
#else
            ray = pt_make_ray(pt_offset(s.p, s.ng), L);
#endif
        }
        if (shadow) continue;
        if (view == VIEW_SHADOW || view == VIEW_AO) return candidates == 0u ? vec3(1.0) : radiance;

        // Continue the path by sampling the BSDF.
        vec4 u = rand4(st);
#ifdef HM_MATERIAL_EXT
        if (view == VIEW_FULL && s.p_t > 0.0) {
            vec4 ut = rand4(st);
            if (ut.x < s.p_t) {
                TransmissionSample ts = sample_transmission(s, V, vec4(ut.yzw, u.w), channel, throughput);
                if (ts.weight == vec3(0.0)) break;
                bool crossed = ts.crossed;
                throughput *= ts.weight;
                last_pdf = -1.0;
                if (crossed && (s.ext.ext.flags & MATEXT_VOLUME) != 0u && s.ext.ext.thickness > 0.0) {
                    in_medium = s.front;
                    vec4 att = s.ext.ext.attenuation;
                    medium_sigma = att.a > 0.0 ? -log(max(att.rgb, vec3(1e-6))) / att.a : vec3(0.0);
                    bool scatters = (s.ext.ext.flags & MATEXT_VOLUME_SCATTER) != 0u;
                    medium_scatter = scatters ? vec4(hm_single_scatter_albedo(s.ext.ext.scatter.rgb), s.ext.ext.scatter.a) : vec4(0.0);
                }
                if (bounce >= 3u) {
                    float q = clamp(max(throughput.x, max(throughput.y, throughput.z)), 0.05, 0.95);
                    if (u.x >= q) break;
                    throughput /= q;
                }
                ray = pt_make_ray(pt_offset(s.p, crossed ? -s.ng : s.ng), ts.L);
                t_max = PT_FAR;
                ++bounce;
                alpha_seed = pt_hash(st);
                continue;
            }
        }
#endif
        vec3 L = sample_bsdf(s, V, p_spec, u.xyz);
        float pdf = bsdf_pdf(s, V, L, p_spec);
        vec3 f = brdf_cos(s, V, L);
        if (pdf <= 0.0 || f == vec3(0.0)) break;
        throughput *= f / pdf;
        last_pdf = pdf;
        if (view == VIEW_IBL) {  // one bounce, no visibility: the BSDF-sampled half of the MIS estimate
            if (has_env) radiance += throughput * pt_env_radiance(L) * (pdf / (pdf + pt_env_pdf(L, n)));
            else radiance += throughput * global.ambient.rgb;
            break;
        }
        if (bounce >= 3u) {
            float q = clamp(max(throughput.x, max(throughput.y, throughput.z)), 0.05, 0.95);
            if (u.w >= q) break;
            throughput /= q;
        }
#ifdef HM_MATERIAL_EXT
        ray = pt_make_ray(pt_offset(s.p, hm_dot(s.ng, L) < 0.0 ? -s.ng : s.ng), L);  // a diffuse BTDF sample leaves behind
        // A volume (KHR_materials_volume) entered or left through the diffuse BTDF, as through
        // the transmission lobe: Beer-Lambert inside (its scattering only with transmission).
        if (s.p_dt > 0.0 && hm_dot(s.ng, L) < 0.0 && (s.ext.ext.flags & MATEXT_VOLUME) != 0u && s.ext.ext.thickness > 0.0) {
            in_medium = s.front;
            vec4 att = s.ext.ext.attenuation;
            medium_sigma = att.a > 0.0 ? -log(max(att.rgb, vec3(1e-6))) / att.a : vec3(0.0);
            bool scatters = (s.ext.ext.flags & MATEXT_VOLUME_SCATTER) != 0u;
            medium_scatter = scatters ? vec4(hm_single_scatter_albedo(s.ext.ext.scatter.rgb), s.ext.ext.scatter.a) : vec4(0.0);
        }
#else
        ray = pt_make_ray(pt_offset(s.p, s.ng), L);
#endif
        t_max = PT_FAR;
        ++bounce;
        alpha_seed = pt_hash(st);
    }
    return radiance;
}

// Mesa's gallivm (lavapipe, llvmpipe) ends every loop of an invocation once all of its loops
// together have run 65535 iterations (LP_MAX_TGSI_LOOP_ITERATIONS, one counter per shader
// invocation, silently): a pixel that needs more (many samples, bounces and traversal steps)
// would keep a truncated, biased sum. So each invocation runs a sentinel loop last: if it is
// cut short, the limiter fired somewhere in this invocation, and the pixel's sums stay as they
// were (the host retries with fewer samples per dispatch). The sum_sq image's y holds how many
// samples the pixel has, so pixels may advance by different amounts between dispatches.
vec4 pt_load_sums(ivec2 px, int layer) {
    return vec4(imageLoad(pt_accum, ivec3(px, layer)).x, imageLoad(pt_accum, ivec3(px, layer + 1)).x,
                imageLoad(pt_accum, ivec3(px, layer + 2)).x, imageLoad(pt_accum, ivec3(px, layer + 3)).x);
}

void pt_store_sums(ivec2 px, int layer, vec4 v) {
    for (int k = 0; k < 4; ++k) imageStore(pt_accum, ivec3(px, layer + k), vec4(v[k]));
}

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (px.x >= int(global.screen_size.x) || px.y >= int(global.screen_size.y)) return;
    uint rays = 0u;
    vec4 sum = vec4(0.0), sq = vec4(0.0);
    if (pc.env.w == 0u) {
        sum = pt_load_sums(px, 0);
        sq = pt_load_sums(px, 4);
    }
    uint have = uint(sq.y);
    uint todo = pc.counts.x > have ? min(pc.counts.x - have, pc.counts.y) : 0u;
    vec4 new_sum = sum, new_sq = sq;
    for (uint k = 0u; k < todo; ++k) {
        pt_probe_back = false;
        vec3 c = trace_sample(px, have + k, rays);
        if (pt_probe_back) new_sq.z += 1.0;  // the probe atlas: first hits on a back face
        if (any(isnan(c)) || any(isinf(c))) {
            c = vec3(0.0);
            new_sq.w += 1.0;
        }
        float l = dot(c, kLuminance);
        new_sum += vec4(c, l);
        new_sq.x += l * l;
    }
    uint trips = uint(pc.params.y), sentinel = 0u;
    for (uint i = 0u; i < trips; ++i) ++sentinel;
    atomicAdd(pt_rays, rays);
    if (sentinel == trips) {
        new_sq.y = float(have + todo);
        sum = new_sum;
        sq = new_sq;
    } else {
        atomicAdd(pt_cut, 1u);
    }
    pt_store_sums(px, 0, sum);
    pt_store_sums(px, 4, sq);
    imageStore(pt_hdr, px, vec4(sq.y > 0.0 ? sum.rgb / sq.y : vec3(0.0), 1.0));
}
