#version 460
#extension GL_GOOGLE_include_directive : require
// Light culling per screen tile (renderer/passes/light_cull_pass.h): one workgroup per
// HM_LIGHT_TILE x HM_LIGHT_TILE tile. The tile's depth bounds come from the prepass depth
// (reverse-Z: larger is nearer; background pixels, depth 0, do not count); a tile with blended
// geometry in the scene reaches to the near plane (blended surfaces are not in the prepass).
// The tile's view-space box (the eight unprojected corners of its depth slice) is tested
// against every light's range sphere (infinite range: always kept). The tile's block of the
// grid holds the true count in texel 0 and up to HM_LIGHT_TILE_CAPACITY indices; the forward
// pass shades a tile whose count exceeds that from the whole light list instead.
#include "bindings.glsl"
#include "parity.glsl"

layout(local_size_x = HM_LIGHT_TILE, local_size_y = HM_LIGHT_TILE) in;

layout(set = 3, binding = 0) uniform sampler2D cull_depth;
layout(set = 3, binding = 1, r32ui) uniform writeonly uimage2D cull_grid;

layout(push_constant, std140) uniform CullPush {
    mat4 inv_projection;
    uvec4 params;  // x: 1 = the scene has blended surfaces (depth range to the near plane)
} pc;

shared uint s_depth_min;  // float bits: depth >= 0, so bit order is value order
shared uint s_depth_max;
shared uint s_count;
const uint kGroupSize = uint(HM_LIGHT_TILE * HM_LIGHT_TILE);
shared uint s_scan[kGroupSize];

vec3 unproject(vec2 ndc, float depth) {
    vec4 v = hm_mul(pc.inv_projection, vec4(ndc, depth, 1.0));
    return v.xyz / v.w;
}

void main() {
    uint lid = gl_LocalInvocationIndex;
    if (lid == 0u) {
        s_depth_min = floatBitsToUint(1.0);
        s_depth_max = 0u;
        s_count = 0u;
    }
    barrier();
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = ivec2(global.screen_size.xy);
    if (p.x < size.x && p.y < size.y) {
        float d = texelFetch(cull_depth, p, 0).r;
        if (d > 0.0) {
            atomicMin(s_depth_min, floatBitsToUint(d));
            atomicMax(s_depth_max, floatBitsToUint(d));
        }
    }
    barrier();
    float dmin = uintBitsToFloat(s_depth_min), dmax = uintBitsToFloat(s_depth_max);
    bool blended = pc.params.x != 0u;
    if (blended) {
        dmax = 1.0;                 // the near plane
        dmin = min(dmin, 1e-6);     // as far as the projection reaches (infinite far: depth 0)
    }
    // An empty tile keeps no light, but runs the loop below like every tile: WebGPU (WGSL)
    // allows barrier() only in uniform control flow, and to WGSL a value read from shared
    // memory is not uniform (Tint: "workgroupBarrier must only be called from uniform control
    // flow"). The stores are the same as with an early exit: none, and a count of 0.
    bool empty = s_depth_max == 0u && !blended;
    {
        dmin = max(dmin, 1e-6);  // depth 0 of an infinite projection unprojects to w = 0
        ivec2 tile = ivec2(gl_WorkGroupID.xy);
        vec2 lo = vec2(tile * HM_LIGHT_TILE) * 2.0 * global.screen_size.zw - 1.0;
        vec2 hi = min(vec2((tile + 1) * HM_LIGHT_TILE) * 2.0 * global.screen_size.zw - 1.0, vec2(1.0));
        vec3 bmin = vec3(1e30), bmax = vec3(-1e30);
        for (int c = 0; c < 8; ++c) {
            vec2 ndc = vec2((c & 1) != 0 ? hi.x : lo.x, (c & 2) != 0 ? hi.y : lo.y);
            vec3 v = unproject(ndc, (c & 4) != 0 ? dmax : dmin);
            bmin = min(bmin, v);
            bmax = max(bmax, v);
        }
        // Batches of one light per invocation; an inclusive prefix sum over the batch's hits
        // gives each kept light its slot, so a tile lists its lights in ascending index order
        // (the order the unculled loop adds them in: both paths sum the same terms alike).
        uint n = global.punctual.x;
        uint count = 0u;
        for (uint base = 0u; base < n; base += kGroupSize) {
            uint i = base + lid;
            uint hit = 0u;
            if (i < n && !empty) {
                GPUPunctualLight l = punctual_lights[i];
                float range = l.position_range.w;
                hit = 1u;
                if (range > 0.0) {
                    vec3 c = hm_mul(global.view, vec4(l.position_range.xyz, 1.0)).xyz;
                    vec3 q = clamp(c, bmin, bmax) - c;
                    hit = hm_dot(q, q) <= range * range ? 1u : 0u;
                }
            }
            s_scan[lid] = hit;
            barrier();
            for (uint offset = 1u; offset < kGroupSize; offset <<= 1u) {
                uint v = lid >= offset ? s_scan[lid - offset] : 0u;
                barrier();
                s_scan[lid] += v;
                barrier();
            }
            uint slot = count + s_scan[lid];  // 1-based: texel 0 is the count
            if (hit != 0u && slot <= uint(HM_LIGHT_TILE_CAPACITY))
                imageStore(cull_grid, tile * HM_LIGHT_TILE + ivec2(slot % uint(HM_LIGHT_TILE), slot / uint(HM_LIGHT_TILE)), uvec4(i));
            count += s_scan[kGroupSize - 1u];
            barrier();  // every invocation has read the sums before the next batch writes them
        }
        if (lid == 0u) s_count = count;
    }
    barrier();
    if (lid == 0u) imageStore(cull_grid, ivec2(gl_WorkGroupID.xy) * HM_LIGHT_TILE, uvec4(s_count));
}
