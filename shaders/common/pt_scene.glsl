// The path tracer's scene (set 3 of shaders/path_trace.comp; C++: renderer/passes/path_trace_pass.cpp):
// a BVH of world-space triangles (renderer/foundations/include/hm/renderer/bvh.h), the object-space
// vertices and indices they came from, per-instance transforms and materials, every material
// texel for software filtering, and the environment's sampling distribution.
// Traversal is a stack walk that fits GL 4.5 compute and lavapipe (no ray-tracing extension);
// intersection is watertight (Woop, Benthin and Wald, JCGT 2013).
#ifndef HM_PT_SCENE_GLSL
#define HM_PT_SCENE_GLSL

#include "bindings.glsl"
#include "parity.glsl"

#define PT_STACK 48              // renderer::kBvhMaxDepth
#define PT_TRI_CULL_BACK (1u << 0)
#define PT_TRI_MIRRORED (1u << 1)
#define PT_TRI_ALPHA_MASK (1u << 2)
#define PT_TRI_ALPHA_BLEND (1u << 3)
#define PT_NO_TEXTURE 0xFFFFFFFFu
#define PT_NO_HIT 0xFFFFFFFFu

// Four buffers by element type, each holding two tables (the second from a base in the push
// block's `bases`, which the including shader declares before this file): WebGPU binds at most
// 10 storage buffers per stage (Dawn's maxStorageBuffersPerShaderStage), and one table per
// buffer with the frame group's took 14. Only addressing changed: every value read is the same.
layout(set = 3, binding = 0, std430) readonly buffer PtGeometry { vec4 pt_geometry[]; };  // BVH nodes (2 per node: (min, first), (max, count)), then triangles (3 each: (p0, instance), (p1, first index), (p2, flags))
layout(set = 3, binding = 1, std430) readonly buffer PtFloats { float pt_floats[]; };     // vertices (scene::Vertex, 18 floats), then the environment CDF (rows (6n), then each row's texels (n))
layout(set = 3, binding = 2, std430) readonly buffer PtWords { uint pt_words[]; };        // indices, then texels (RGBA8)
layout(set = 3, binding = 3, std430) readonly buffer PtTables { uvec4 pt_tables[]; };     // material textures (5 per material: (image, sampler bits)), then images ((first texel, width, height, mips | srgb << 16))
layout(set = 3, binding = 4, std430) readonly buffer PtInstances { GPUInstanceData pt_instances[]; };
// pt_tables per material: the 5 core textures' (image, sampler bits); the material-extension variant
// (path_trace_ext.comp) then has the 15 extension textures' (PT_EXT_SLOT + slot, the
// EXTTEX_* slots of material_ext_texture_values.glsl) and their 30 GPUExtTextureTransforms rows
// as float bits (PT_EXT_ROW + row): 50 entries a material (renderer/passes/path_trace_pass.cpp).
#ifdef HM_MATERIAL_EXT
#define PT_TEX_STRIDE 50u
#else
#define PT_TEX_STRIDE 5u
#endif
#define PT_EXT_SLOT 5u
#define PT_EXT_ROW 20u
#define PT_TRIANGLES (pc.bases.x)  // first triangle vec4 in pt_geometry
#define PT_ENV_CDF (pc.bases.y)    // first CDF float in pt_floats
#define PT_TEXELS (pc.bases.z)     // first texel in pt_words
#define PT_IMAGES (pc.bases.w)     // first image record in pt_tables
layout(set = 3, binding = 9) uniform samplerCube pt_env;   // the environment cube the skybox shows (mip 0)
layout(set = 3, binding = 10) uniform sampler2D pt_brdf_lut;  // split-sum DFG: the energy compensation

struct PtRay {
    vec3 org, dir, inv_dir;
    int kx, ky, kz;
    vec3 shear;  // Sx, Sy, Sz of the watertight test
    // Single-sided triangles count from behind too (path_trace.comp's probe atlas asks what a
    // probe's ray meets first, to find probes inside closed meshes). pt_make_ray: false.
    bool back_faces;
};

PtRay pt_make_ray(vec3 org, vec3 dir) {
    PtRay r;
    r.org = org;
    r.dir = dir;
    r.back_faces = false;
    vec3 safe = vec3(abs(dir.x) > 1e-30 ? dir.x : 1e-30, abs(dir.y) > 1e-30 ? dir.y : 1e-30, abs(dir.z) > 1e-30 ? dir.z : 1e-30);
    r.inv_dir = 1.0 / safe;
    vec3 ad = abs(dir);
    r.kz = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
    r.kx = (r.kz + 1) % 3;
    r.ky = (r.kx + 1) % 3;
    if (dir[r.kz] < 0.0) {
        int t = r.kx;
        r.kx = r.ky;
        r.ky = t;
    }
    r.shear = vec3(dir[r.kx] / dir[r.kz], dir[r.ky] / dir[r.kz], 1.0 / dir[r.kz]);
    return r;
}

// Watertight ray-triangle test: t in (0, t_max) and the barycentric weights of p0, p1, p2.
// `precise` keeps every edge function a plain difference of rounded products, so the two
// triangles sharing an edge compute exactly opposite values for it (no ray slips through).
bool pt_intersect(PtRay r, vec3 p0, vec3 p1, vec3 p2, float t_max, out float t, out vec3 bary) {
    precise vec3 A = p0 - r.org, B = p1 - r.org, C = p2 - r.org;
    precise float ax = A[r.kx] - r.shear.x * A[r.kz], ay = A[r.ky] - r.shear.y * A[r.kz];
    precise float bx = B[r.kx] - r.shear.x * B[r.kz], by = B[r.ky] - r.shear.y * B[r.kz];
    precise float cx = C[r.kx] - r.shear.x * C[r.kz], cy = C[r.ky] - r.shear.y * C[r.kz];
    precise float u = cx * by - cy * bx;
    precise float v = ax * cy - ay * cx;
    precise float w = bx * ay - by * ax;
    // One exit, the out parameters written once (SPIRV-Cross makes a parameter that is read
    // after a write `inout`, and Mesa's GL compiler then warns that the caller's copy is unset).
    bool ok = !((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0));
    precise float det = u + v + w;
    ok = ok && det != 0.0;
    float inv = 1.0 / (det != 0.0 ? det : 1.0);
    precise float tz = u * (r.shear.z * A[r.kz]) + v * (r.shear.z * B[r.kz]) + w * (r.shear.z * C[r.kz]);
    float tt = tz * inv;
    ok = ok && tt > 0.0 && tt < t_max;
    t = tt;
    bary = vec3(u, v, w) * inv;
    return ok;
}

#define PT_MISS 3.4e38  // larger than any t_max a caller passes (at most PT_FAR)
#define PT_FAR 3.0e38

// Entry distance of the ray into a box, or PT_MISS when it misses (or enters beyond t_max).
// The far distance is widened by 2 ulp-ish (Ize 2013) so a ray along a face is not lost.
float pt_box(vec3 lo, vec3 hi, PtRay r, float t_max) {
    vec3 t0 = (lo - r.org) * r.inv_dir, t1 = (hi - r.org) * r.inv_dir;
    vec3 tn = min(t0, t1), tf = max(t0, t1);
    float a = max(max(tn.x, tn.y), max(tn.z, 0.0));
    float b = min(min(tf.x, tf.y), min(tf.z, t_max)) * 1.0000004;
    return a <= b ? a : PT_MISS;
}

// ---- Material textures, filtered in software --------------------------------------------------
// Same texels (scene::generate_mips) and the same filter rules as the raster's samplers:
// magnification / minification filter, nearest or linear mip selection, wrap per axis, sRGB
// decoded per texel before filtering. Isotropic: the LOD is the longer gradient's.
uint pt_mip_offset(uvec4 img, uint level) {
    uint off = img.x;
    for (uint l = 0u; l < level; ++l) off += max(img.y >> l, 1u) * max(img.z >> l, 1u);
    return off;
}

int pt_wrap(int i, int n, uint mode) {
    if (mode == 2u) return clamp(i, 0, n - 1);
    if (mode == 1u) {
        int m = i % (2 * n);
        if (m < 0) m += 2 * n;
        return m < n ? m : 2 * n - 1 - m;
    }
    int m = i % n;
    return m < 0 ? m + n : m;
}

vec3 pt_srgb_to_linear(vec3 c) {
    vec3 lo = c / 12.92, hi = pow((c + 0.055) / 1.055, vec3(2.4));
    return vec3(c.x <= 0.04045 ? lo.x : hi.x, c.y <= 0.04045 ? lo.y : hi.y, c.z <= 0.04045 ? lo.z : hi.z);
}

vec4 pt_texel(uvec4 img, uint off, uint w, uint h, ivec2 p, uint bits) {
    int x = pt_wrap(p.x, int(w), (bits >> 4) & 3u), y = pt_wrap(p.y, int(h), (bits >> 6) & 3u);
    vec4 c = unpackUnorm4x8(pt_words[PT_TEXELS + off + uint(y) * w + uint(x)]);
    if (((img.w >> 16) & 1u) != 0u) c.rgb = pt_srgb_to_linear(c.rgb);
    return c;
}

// Material texture `tex` of `material` at a coordinate with gradients (hm_material_uv).
// Missing textures read as the raster's stand-ins: white, or a flat normal. Written as loops
// over levels and taps with one texel fetch in the body: SwiftShader and Mesa inline every
// call, and the tracer calls this at every hit and in every alpha test.
vec4 pt_sample(uint material, uint tex, HmTexCoord tc) {
    uvec4 slot = pt_tables[material * PT_TEX_STRIDE + tex];
    if (slot.x == PT_NO_TEXTURE) return tex == TEX_NORMAL ? vec4(0.5, 0.5, 1.0, 1.0) : vec4(1.0);
    uvec4 img = pt_tables[PT_IMAGES + slot.x];
    uint bits = slot.y;
    vec2 size = vec2(img.y, img.z);
    float rho = max(length(tc.dx * size), length(tc.dy * size));
    float lod = rho > 0.0 ? log2(rho) : -100.0;
    uint mips = img.w & 0xFFFFu;
    uint mip_mode = (bits >> 2) & 3u;
    bool linear;
    uint l0 = 0u, l1 = 0u;
    float frac = 0.0;
    if (lod <= 0.0) {  // magnified
        linear = (bits & 1u) != 0u;
    } else {
        linear = (bits & 2u) != 0u;
        float top = float(mips - 1u);
        if (mip_mode == 1u) {
            l0 = l1 = uint(clamp(ceil(lod + 0.5) - 1.0, 0.0, top));
        } else if (mip_mode == 2u) {
            float l = min(lod, top);
            l0 = uint(floor(l));
            l1 = min(l0 + 1u, mips - 1u);
            frac = l - float(l0);
        }
    }
    vec4 acc = vec4(0.0);
    uint levels = frac > 0.0 ? 2u : 1u;
    for (uint li = 0u; li < levels; ++li) {
        uint level = li == 0u ? l0 : l1;
        float wl = levels == 1u ? 1.0 : (li == 0u ? 1.0 - frac : frac);
        uint w = max(img.y >> level, 1u), h = max(img.z >> level, 1u);
        uint off = pt_mip_offset(img, level);
        vec2 st = tc.uv * vec2(w, h) - (linear ? 0.5 : 0.0);
        ivec2 i = ivec2(floor(st));
        vec2 f = linear ? st - vec2(i) : vec2(0.0);
        uint taps = linear ? 4u : 1u;
        for (uint k = 0u; k < taps; ++k) {
            ivec2 o = ivec2(k & 1u, k >> 1u);
            float wt = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
            acc += (wl * wt) * pt_texel(img, off, w, h, i + o, bits);
        }
    }
    return acc;
}

// ---- Hits -------------------------------------------------------------------------------------
struct PtHit {
    float t;
    vec3 bary;
    uint tri;
};

vec3 pt_tri_vertex(uint tri, uint k) { return pt_geometry[PT_TRIANGLES + tri * 3u + k].xyz; }

uint pt_vertex_index(uint tri, uint k) { return pt_words[floatBitsToUint(pt_geometry[PT_TRIANGLES + tri * 3u + 1u].w) + k]; }

float pt_vertex_float(uint v, uint k) { return pt_floats[v * 18u + k]; }
vec2 pt_vertex_vec2(uint v, uint k) { return vec2(pt_floats[v * 18u + k], pt_floats[v * 18u + k + 1u]); }
vec3 pt_vertex_vec3(uint v, uint k) { return vec3(pt_floats[v * 18u + k], pt_floats[v * 18u + k + 1u], pt_floats[v * 18u + k + 2u]); }
vec4 pt_vertex_vec4(uint v, uint k) {
    return vec4(pt_floats[v * 18u + k], pt_floats[v * 18u + k + 1u], pt_floats[v * 18u + k + 2u], pt_floats[v * 18u + k + 3u]);
}

// Interpolated uv sets of a hit (vertex offsets 10 and 12 of scene::Vertex).
void pt_hit_uvs(uint tri, vec3 bary, out vec2 uv0, out vec2 uv1) {
    uint i0 = pt_vertex_index(tri, 0u), i1 = pt_vertex_index(tri, 1u), i2 = pt_vertex_index(tri, 2u);
    uv0 = pt_vertex_vec2(i0, 10u) * bary.x + pt_vertex_vec2(i1, 10u) * bary.y + pt_vertex_vec2(i2, 10u) * bary.z;
    uv1 = pt_vertex_vec2(i0, 12u) * bary.x + pt_vertex_vec2(i1, 12u) * bary.y + pt_vertex_vec2(i2, 12u) * bary.z;
}

// Coverage of an alpha-tested or blended triangle at a hit (level 0, as a hit has no footprint
// here): base colour factor x vertex colour x texture alpha.
float pt_alpha(uint tri, vec3 bary) {
    uint inst = floatBitsToUint(pt_geometry[PT_TRIANGLES + tri * 3u].w);
    uint material = pt_instances[inst].material_index;
    HmUvInputs uvs;
    pt_hit_uvs(tri, bary, uvs.uv0, uvs.uv1);
    uvs.dx0 = uvs.dy0 = uvs.dx1 = uvs.dy1 = vec2(0.0);
    uint i0 = pt_vertex_index(tri, 0u), i1 = pt_vertex_index(tri, 1u), i2 = pt_vertex_index(tri, 2u);
    float vertex_alpha = pt_vertex_float(i0, 17u) * bary.x + pt_vertex_float(i1, 17u) * bary.y + pt_vertex_float(i2, 17u) * bary.z;
    return pt_sample(material, TEX_BASE_COLOR, hm_material_uv(material, TEX_BASE_COLOR, uvs)).a * materials[material].base_color_factor.a * vertex_alpha;
}

uint pt_hash(uint v) {
    uint s = v * 747796405u + 2891336453u;
    uint w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
    return (w >> 22u) ^ w;
}

// Whether a candidate hit counts: single-sided triangles are invisible from behind (as the
// raster culls them), masked ones below their cutoff are holes, blended ones are hit with
// probability alpha (stochastic transparency: in expectation, alpha-over compositing).
// Whether the ray meets triangle tri (its flags `flags`) from behind: the side its normal,
// mirrored or not, turns away from.
bool pt_from_behind(PtRay r, uint tri, uint flags) {
    vec3 p0 = pt_tri_vertex(tri, 0u);
    vec3 ng = hm_cross(pt_tri_vertex(tri, 1u) - p0, pt_tri_vertex(tri, 2u) - p0);
    return hm_dot(ng, r.dir) * ((flags & PT_TRI_MIRRORED) != 0u ? -1.0 : 1.0) >= 0.0;
}

// Whether the ray meets the back of a single-sided triangle tri: from inside a closed mesh. A
// double-sided one has no inside.
bool pt_is_back(PtRay r, uint tri) {
    uint flags = floatBitsToUint(pt_geometry[PT_TRIANGLES + tri * 3u + 2u].w);
    return (flags & PT_TRI_CULL_BACK) != 0u && pt_from_behind(r, tri, flags);
}

bool pt_accept(PtRay r, uint tri, vec3 bary, uint alpha_seed) {
    uint flags = floatBitsToUint(pt_geometry[PT_TRIANGLES + tri * 3u + 2u].w);
    if ((flags & PT_TRI_CULL_BACK) != 0u && !r.back_faces && pt_from_behind(r, tri, flags)) return false;
    if ((flags & (PT_TRI_ALPHA_MASK | PT_TRI_ALPHA_BLEND)) != 0u) {
        float alpha = pt_alpha(tri, bary);
        if ((flags & PT_TRI_ALPHA_MASK) != 0u) {
            uint material = pt_instances[floatBitsToUint(pt_geometry[PT_TRIANGLES + tri * 3u].w)].material_index;
            if (alpha < materials[material].alpha_cutoff) return false;
        } else {
            float u = float(pt_hash(alpha_seed ^ pt_hash(tri)) >> 8) * (1.0 / 16777216.0);
            if (u >= alpha) return false;
        }
    }
    return true;
}

// Traversal stacks of the workgroup (the including shader's local size must be PT_GROUP).
#define PT_GROUP 64
shared uint pt_stack[PT_GROUP * PT_STACK];

// Closest accepted hit in (0, t_max), or (any_hit) the first one found; tri is PT_NO_HIT when
// there is none. Returned by value: an out parameter becomes `inout` in SPIRV-Cross's GLSL, and
// Mesa's compiler then warns that the caller's copy is unset.
PtHit pt_trace(PtRay r, float t_max, bool any_hit, uint alpha_seed) {
    PtHit h = PtHit(t_max, vec3(0.0), PT_NO_HIT);
    if (pt_box(pt_geometry[0].xyz, pt_geometry[1].xyz, r, t_max) >= t_max) return h;
    // The stack lives in shared memory: Mesa lowers a dynamically indexed local array to a
    // ladder of selects per access, which made traversal hundreds of times slower.
    uint base = gl_LocalInvocationIndex * uint(PT_STACK);
    int sp = 0;
    uint node = 0u;
    for (;;) {
        vec4 a = pt_geometry[2u * node], b = pt_geometry[2u * node + 1u];
        uint first = floatBitsToUint(a.w), count = floatBitsToUint(b.w);
        // A leaf; or the root of an empty tree (an interior node's children come after it, so
        // only an empty root has first = 0 without triangles).
        if (count > 0u || first == 0u) {
            for (uint i = first; i < first + count; ++i) {
                float t;
                vec3 bary;
                if (pt_intersect(r, pt_tri_vertex(i, 0u), pt_tri_vertex(i, 1u), pt_tri_vertex(i, 2u), h.t, t, bary) &&
                    pt_accept(r, i, bary, alpha_seed)) {
                    h.t = t;
                    h.bary = bary;
                    h.tri = i;
                    if (any_hit) return h;
                }
            }
            if (sp == 0) break;
            node = pt_stack[base + uint(--sp)];
            continue;
        }
        float tl = pt_box(pt_geometry[2u * first].xyz, pt_geometry[2u * first + 1u].xyz, r, h.t);
        float tr = pt_box(pt_geometry[2u * first + 2u].xyz, pt_geometry[2u * first + 3u].xyz, r, h.t);
        bool hl = tl < h.t, hr = tr < h.t;
        if (hl && hr) {
            uint near = tl <= tr ? first : first + 1u;
            if (sp < PT_STACK) pt_stack[base + uint(sp++)] = near == first ? first + 1u : first;
            node = near;
        } else if (hl || hr) {
            node = hl ? first : first + 1u;
        } else {
            if (sp == 0) break;
            node = pt_stack[base + uint(--sp)];
        }
    }
    return h;
}

// Offsets a hit point along the geometric normal (toward the side the next ray leaves from) by
// a few ulp of its coordinates (Waechter and Binder, Ray Tracing Gems ch. 6), so the next ray
// does not hit the same surface again at any distance from the origin.
vec3 pt_offset(vec3 p, vec3 n) {
    ivec3 of = ivec3(256.0 * n);
    vec3 pi = intBitsToFloat(floatBitsToInt(p) + ivec3(p.x < 0.0 ? -of.x : of.x, p.y < 0.0 ? -of.y : of.y, p.z < 0.0 ? -of.z : of.z));
    const float origin = 1.0 / 32.0, scale = 1.0 / 65536.0;
    return vec3(abs(p.x) < origin ? fma(scale, n.x, p.x) : pi.x, abs(p.y) < origin ? fma(scale, n.y, p.y) : pi.y,
                abs(p.z) < origin ? fma(scale, n.z, p.z) : pi.z);
}

#endif
