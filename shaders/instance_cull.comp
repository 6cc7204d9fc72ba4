#version 460
// GPU culling of instanced draws (issue 31, renderer/foundations gpu_cull.h). One dispatch per
// view, one workgroup per cluster (at most 64 consecutive instances of one draw): each
// invocation tests its instance's world box against the view's planes and range sphere and
// whether it covers a pixel centre (the tests of CullVolume::outside and covers_no_sample,
// both conservative, so an instance dropped here can produce no fragment), the workgroup compacts its visible instances in instance
// order into a slice of the view's part of the visible list that one atomic hands out, and
// writes the cluster's DrawIndexedIndirectArgs into the view's records. The count is clamped to
// the view's capacity here: no slot at or past `capacity` is ever written and the records'
// instance counts add up to min(visible, capacity). The records stay in cluster order, so the
// draws (and so the image) do not depend on which workgroup ran first.
//
// Each view has two counters used on alternate frames (parity): a dispatch adds to one and
// zeroes the other, which the next frame's dispatch uses after the RHI's barrier between
// passes. So no reset pass is needed, and the count of the last frame stays readable.
layout(local_size_x = 64) in;

struct Box {
    vec4 lo, hi;
};
struct Cluster {
    uint first_instance, instance_count, index_count, first_index;
    int vertex_offset;
    uint pad0, pad1, pad2;
};
layout(set = 0, binding = 0, std430) readonly buffer Boxes { Box boxes[]; };
layout(set = 0, binding = 1, std430) readonly buffer Clusters { Cluster clusters[]; };
layout(set = 0, binding = 2, std430) writeonly buffer Visible { uint visible[]; };
layout(set = 0, binding = 3, std430) writeonly buffer Args { uint args[]; };  // 5 words per cluster and view
layout(set = 0, binding = 4, std430) buffer Counter { uint counters[]; };     // 2 per view: [2 * view + parity]

layout(push_constant, std140) uniform Push {
    mat4 view_projection;  // the view's (CullVolume::view_projection): its clip planes
    vec4 sphere;           // w < 0: none
    vec4 viewport;         // xy: pixels (0: no sub-pixel test); z: 1 = the near plane bounds the view (a camera)
    uvec4 counts;          // x: capacity per view, y: clusters, z: view | parity << 16
} pc;

shared uint offsets[64];
shared uint slice_base;
shared uint slice_keep;
shared vec4 view_planes[6];  // plane(i), made once per workgroup

// CullVolume's planes (culling.cpp clip_planes / add_plane): x >= -w, x <= w, y >= -w, y <= w,
// z >= 0 (reverse-Z: far), z <= w (near, cameras only); normalised; an infinite far plane left out.
vec4 plane(uint i) {
    const mat4 t = transpose(pc.view_projection);
    const vec4 p = i == 0u ? t[3] + t[0] : i == 1u ? t[3] - t[0] : i == 2u ? t[3] + t[1] : i == 3u ? t[3] - t[1] : i == 4u ? t[2] : t[3] - t[2];
    const float len = length(p.xyz);
    return len > 0.0 ? p / len : vec4(0.0, 0.0, 0.0, 1.0);  // (0, 0, 0, 1): nothing is outside it
}

// CullVolume::outside: the planes and the range sphere (conservative: false when unsure).
bool outside(Box b) {
    const vec3 c = 0.5 * (b.lo.xyz + b.hi.xyz), e = 0.5 * (b.hi.xyz - b.lo.xyz);
    const uint planes = pc.viewport.z > 0.5 ? 6u : 5u;
    for (uint i = 0u; i < planes; ++i) {
        const vec4 p = view_planes[i];
        const float d = dot(p.xyz, c) + p.w, r = dot(abs(p.xyz), e);
        if (d + r < -1e-4 * (1.0 + abs(p.w))) return true;
    }
    if (pc.sphere.w >= 0.0) {
        const vec3 q = clamp(pc.sphere.xyz, b.lo.xyz, b.hi.xyz) - pc.sphere.xyz;
        const float r = pc.sphere.w * (1.0 + 1e-4) + 1e-4;
        if (dot(q, q) > r * r) return true;
    }
    return false;
}

// CullVolume::covers_no_sample: the box's projection, widened by a sixteenth of a pixel,
// contains no pixel centre (false without a viewport, or when it reaches behind the eye).
bool covers_no_sample(Box b) {
    if (pc.viewport.x <= 0.0) return false;
    const vec3 c = 0.5 * (b.lo.xyz + b.hi.xyz), e = 0.5 * (b.hi.xyz - b.lo.xyz);
    const mat4 m = pc.view_projection;
    const vec4 cc = m * vec4(c, 1.0), ax = m[0] * e.x, ay = m[1] * e.y, az = m[2] * e.z;
    vec2 lo = vec2(1e30), hi = vec2(-1e30);
    for (int k = 0; k < 8; ++k) {
        const vec4 v = cc + ((k & 1) != 0 ? ax : -ax) + ((k & 2) != 0 ? ay : -ay) + ((k & 4) != 0 ? az : -az);
        if (!(v.w > 1e-6)) return false;
        const vec2 ndc = v.xy / v.w;
        lo = min(lo, ndc);
        hi = max(hi, ndc);
    }
    const float margin = 1.0 / 16.0;
    const vec2 plo = (lo * 0.5 + 0.5) * pc.viewport.xy - margin, phi = (hi * 0.5 + 0.5) * pc.viewport.xy + margin;
    return floor(phi.x - 0.5) < ceil(plo.x - 0.5) || floor(phi.y - 0.5) < ceil(plo.y - 0.5);
}

void main() {
    const uint c = gl_WorkGroupID.y * 65535u + gl_WorkGroupID.x, l = gl_LocalInvocationID.x;  // gpu_cull.cpp: kMaxGroupsX
    const uint view = pc.counts.z & 0xffffu, parity = pc.counts.z >> 16;
    if (c >= pc.counts.y) return;  // uniform per workgroup: no barrier is skipped by part of it
    if (c == 0u && l == 0u) counters[2u * view + (1u - parity)] = 0u;
    if (l < 6u) view_planes[l] = plane(l);
    barrier();
    const Cluster cl = clusters[c];
    bool vis = false;
    if (l < cl.instance_count) {
        const Box b = boxes[cl.first_instance + l];
        vis = !outside(b) && !covers_no_sample(b);
    }
    offsets[l] = vis ? 1u : 0u;
    barrier();
    const uint cap = pc.counts.x, slots = view * cap, record = (view * pc.counts.y + c) * 5u;
    if (l == 0u) {
        uint n = 0u;
        for (uint i = 0u; i < 64u; ++i) {
            const uint f = offsets[i];
            offsets[i] = n;
            n += f;
        }
        const uint base = n > 0u ? atomicAdd(counters[2u * view + parity], n) : 0u;
        const uint keep = base >= cap ? 0u : min(n, cap - base);
        slice_base = base;
        slice_keep = keep;
        args[record + 0u] = cl.index_count;
        args[record + 1u] = keep;
        args[record + 2u] = cl.first_index;
        args[record + 3u] = uint(cl.vertex_offset);
        args[record + 4u] = keep > 0u ? slots + base : 0u;
    }
    barrier();
    if (vis && offsets[l] < slice_keep) visible[slots + slice_base + offsets[l]] = cl.first_instance + l;
}
