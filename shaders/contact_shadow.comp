#version 460
#extension GL_GOOGLE_include_directive : require
// Screen-space contact shadows: from each pixel's surface point (prepass depth, reverse-Z) a
// ray marches `steps` jittered steps toward the primary light (against the direction it
// travels) over `length` world units. At each step the ray point is projected to the screen;
// if the depth buffer there holds a surface in front of the ray point by more than a small
// bias (plus the receiver's own depth slope times the distance marched on screen) and less than
// `thickness` (view-space distance) beyond it, the pixel is shadowed. Output R8:
// 1 = lit, 0 = shadowed; background is 1. All arithmetic precise (backend parity).
layout(local_size_x = 8, local_size_y = 8) in;

#include "bindings.glsl"
#include "parity.glsl"
#include "gtao.glsl"

layout(set = 3, binding = 0) uniform sampler2D contact_depth;
layout(set = 3, binding = 1, r8) uniform writeonly image2D contact_out;

layout(push_constant, std140) uniform ContactPush {
    mat4 inv_projection;
    vec4 params;   // x: length (world), y: thickness (world), z: bias (fraction of view depth), w: start offset (fraction of a step)
    uvec4 counts;  // x: steps
} pc;

vec3 view_position(ivec2 p, float depth) {
    precise vec2 ndc = fma(vec2(p) + 0.5, 2.0 * global.screen_size.zw, vec2(-1.0));
    vec4 v = hm_mul(pc.inv_projection, vec4(ndc, depth, 1.0));
    precise vec3 r = v.xyz / v.w;
    return r;
}

void main() {
    const ivec2 size = ivec2(global.screen_size.xy);
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= size.x || p.y >= size.y) return;
    const float depth = texelFetch(contact_depth, p, 0).r;
    if (depth <= 0.0) {
        imageStore(contact_out, p, vec4(1.0));
        return;
    }
    const vec3 P = view_position(p, depth);
    const vec3 L = hm_normalize(hm_mul3(mat3(global.view), -global.lights[global.shadow_light].direction_intensity.xyz));
    // The receiver's own depth slope per pixel (view z): per axis the smaller one-sided
    // difference, so a depth edge beside the pixel does not count. A hit must lie behind the
    // depth buffer by more than the receiver's surface changes over the distance marched on
    // screen, or a steep receiver (a sphere near its silhouette) shadows itself: its neighbour
    // pixels' centres are nearer the camera than the ray that leaves it.
    float slope = 0.0;
    for (int axis = 0; axis < 2; ++axis) {
        float one_sided = 1e30;
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            const ivec2 n = p + (axis == 0 ? ivec2(sgn, 0) : ivec2(0, sgn));
            if (n.x < 0 || n.y < 0 || n.x >= size.x || n.y >= size.y) continue;
            const float dn = texelFetch(contact_depth, n, 0).r;
            if (dn <= 0.0) continue;
            precise float dz = abs(P.z - view_position(n, dn).z);
            one_sided = min(one_sided, dz);
        }
        if (one_sided < 1e29) slope = max(slope, one_sided);
    }
    const uint steps = max(pc.counts.x, 1u);
    precise float step_len = pc.params.x / float(steps);
    const float jitter = gtao_noise(p);
    float lit = 1.0;
    for (uint i = 0u; i < steps; ++i) {
        precise float t = (float(i) + fma(jitter, 1.0 - pc.params.w, pc.params.w)) * step_len;
        precise vec3 Q = fma(L, vec3(t), P);
        vec4 clip = hm_mul(global.projection, vec4(Q, 1.0));
        if (!(clip.w > 0.0)) break;
        precise vec2 uv = fma(clip.xy / clip.w, vec2(0.5), vec2(0.5));
        const ivec2 q = ivec2(floor(uv * global.screen_size.xy));
        if (q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y) break;  // left the screen
        if (q == p) continue;
        const float dq = texelFetch(contact_depth, q, 0).r;
        if (dq <= 0.0) continue;
        precise float scene_z = -view_position(q, dq).z;
        precise float ray_z = -Q.z;
        precise float delta = ray_z - scene_z;  // > 0: the surface there is in front of the ray
        precise vec2 moved = vec2(q - p);
        precise float bias = fma(slope, length(moved), pc.params.z * ray_z);
        if (delta > bias && delta < pc.params.y + bias) {
            lit = 0.0;
            break;
        }
    }
    imageStore(contact_out, p, vec4(lit));
}
