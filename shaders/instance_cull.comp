#version 460
// GPU culling of instanced draws (issue 31, renderer/foundations gpu_cull.h). One dispatch per
// view, one invocation per cluster (at most 64 consecutive instances of one draw), 64 clusters
// per workgroup: the invocation tests each of its instances' world boxes against the view's
// planes and range sphere and whether it covers a pixel centre (the tests of
// CullVolume::outside and covers_no_sample, both conservative, so an instance dropped here can
// produce no fragment), keeps the results as a 64-bit mask, takes a slice of the view's part of
// the visible list with one atomic, writes its visible instances into it in instance order and
// the cluster's DrawIndexedIndirectArgs into the view's records. No shared memory and no
// barrier: one workgroup per cluster with a barrier-separated compaction cost lavapipe about
// 8.5 us a workgroup whatever its work (bench/results/instances-gpu-cull-cpu.md). The count is
// clamped to the view's capacity here: no slot at or past `capacity` is ever written and the
// records' instance counts add up to min(visible, capacity). The records stay in cluster order,
// so the draws (and so the image) do not depend on which invocation ran first.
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
    uint sample_test;  // 1: covers_no_sample may drop its instances (triangles; not points or lines)
    uint pad1, pad2;
};
layout(set = 0, binding = 0, std430) readonly buffer Boxes { Box boxes[]; };
layout(set = 0, binding = 1, std430) readonly buffer Clusters { Cluster clusters[]; };
layout(set = 0, binding = 2, std430) writeonly buffer Visible { uint visible[]; };
layout(set = 0, binding = 3, std430) writeonly buffer Args { uint args[]; };  // 5 words per cluster and view
layout(set = 0, binding = 4, std430) buffer Counter { uint counters[]; };     // 2 per view: [2 * view + parity]
layout(set = 0, binding = 5, std430) readonly buffer ClusterBoxes { Box cluster_boxes[]; };  // the union of each cluster's boxes

layout(push_constant, std140) uniform Push {
    mat4 view_projection;  // the view's (CullVolume::view_projection): its clip planes
    vec4 sphere;           // w < 0: none
    vec4 viewport;         // xy: pixels (0: no sub-pixel test); z: 1 = the near plane bounds the view (a camera); w: CullVolume::snap
    uvec4 counts;          // x: capacity per view, y: clusters, z: view | parity << 16
} pc;

// CullVolume's planes (culling.cpp clip_planes / add_plane): x >= -w, x <= w, y >= -w, y <= w,
// z >= 0 (reverse-Z: far), z <= w (near, cameras only: (0, 0, 0, 1) otherwise, which nothing is
// outside); normalised; an infinite far plane left out (also (0, 0, 0, 1)). Always six, so the
// loops below have a constant trip count and unroll (no per-invocation indexed array).
vec4 plane(uint i) {
    const mat4 t = transpose(pc.view_projection);
    const vec4 p = i == 0u ? t[3] + t[0] : i == 1u ? t[3] - t[0] : i == 2u ? t[3] + t[1] : i == 3u ? t[3] - t[1] : i == 4u ? t[2] : t[3] - t[2];
    const float len = length(p.xyz);
    return len > 0.0 && (i < 5u || pc.viewport.z > 0.5) ? p / len : vec4(0.0, 0.0, 0.0, 1.0);
}

// CullVolume::outside: the planes and the range sphere (conservative: false when unsure).
bool outside(Box b, const vec4 view_planes[6]) {
    const vec3 c = 0.5 * (b.lo.xyz + b.hi.xyz), e = 0.5 * (b.hi.xyz - b.lo.xyz);
    for (uint i = 0u; i < 6u; ++i) {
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

// CullVolume::covers_no_sample (culling.cpp, the same operations): the box's projection, each
// corner widened by a bound of its clip position's float error and the whole by the snapping
// margin, contains no pixel centre (false without a viewport, or when it reaches behind the eye).
bool covers_no_sample(Box b) {
    if (pc.viewport.x <= 0.0) return false;
    const vec3 c = 0.5 * (b.lo.xyz + b.hi.xyz), e = 0.5 * (b.hi.xyz - b.lo.xyz);
    const mat4 m = pc.view_projection;
    const vec4 cc = m * vec4(c, 1.0), ax = m[0] * e.x, ay = m[1] * e.y, az = m[2] * e.z;
    const vec3 mag = abs(c) + e;
    const vec4 err = (1.0 / 262144.0) * (abs(m[0]) * mag.x + abs(m[1]) * mag.y + abs(m[2]) * mag.z + abs(m[3]));
    vec2 lo = vec2(1e30), hi = vec2(-1e30);
    for (int k = 0; k < 8; ++k) {
        const vec4 v = cc + ((k & 1) != 0 ? ax : -ax) + ((k & 2) != 0 ? ay : -ay) + ((k & 4) != 0 ? az : -az);
        if (!(v.w > 2.0 * err.w + 1e-6)) return false;
        const vec2 ndc = v.xy / v.w;
        const vec2 d = (err.xy + abs(ndc) * err.w) / (v.w - err.w) + 1.0 / 1048576.0;
        lo = min(lo, ndc - d);
        hi = max(hi, ndc + d);
    }
    const float snap = pc.viewport.w;
    const vec2 plo = (lo * 0.5 + 0.5) * pc.viewport.xy - snap, phi = (hi * 0.5 + 0.5) * pc.viewport.xy + snap;
    return floor(phi.x - 0.5) < ceil(plo.x - 0.5) || floor(phi.y - 0.5) < ceil(plo.y - 0.5);
}

void main() {
    const uint c = (gl_WorkGroupID.y * 65535u + gl_WorkGroupID.x) * 64u + gl_LocalInvocationID.x;  // gpu_cull.cpp: kMaxGroupsX
    const uint view = pc.counts.z & 0xffffu, parity = pc.counts.z >> 16;
    if (c == 0u) counters[2u * view + (1u - parity)] = 0u;
    if (c >= pc.counts.y) return;
    vec4 view_planes[6];
    for (uint i = 0u; i < 6u; ++i) view_planes[i] = plane(i);
    const Cluster cl = clusters[c];
    const bool samples = cl.sample_test != 0u;
    // A box outside a plane or the sphere, or whose projection holds no pixel centre, has every
    // box it contains so too: a cluster whose union box is either is culled whole without
    // reading its instances' boxes (most clusters of a large scene in most views; a far row of
    // grazing quads in a camera or a shadow face).
    const Box cb = cluster_boxes[c];
    const uint count = outside(cb, view_planes) || (samples && covers_no_sample(cb)) ? 0u : min(cl.instance_count, 64u);
    uint lo = 0u, hi = 0u;  // bit i of (hi, lo): instance first_instance + i is visible
    for (uint i = 0u; i < count; ++i) {
        const Box b = boxes[cl.first_instance + i];
        const uint bit = !outside(b, view_planes) && !(samples && covers_no_sample(b)) ? 1u << (i & 31u) : 0u;
        if (i < 32u)
            lo |= bit;
        else
            hi |= bit;
    }
    const uint n = uint(bitCount(lo) + bitCount(hi));
    const uint cap = pc.counts.x, slots = view * cap, record = (view * pc.counts.y + c) * 5u;
    const uint base = n > 0u ? atomicAdd(counters[2u * view + parity], n) : 0u;
    const uint keep = base >= cap ? 0u : min(n, cap - base);
    args[record + 0u] = cl.index_count;
    args[record + 1u] = keep;
    args[record + 2u] = cl.first_index;
    args[record + 3u] = uint(cl.vertex_offset);
    args[record + 4u] = keep > 0u ? slots + base : 0u;
    uint k = 0u;
    for (uint w = 0u; w < 2u; ++w) {
        uint bits = w == 0u ? lo : hi;
        while (bits != 0u && k < keep) {
            const uint i = uint(findLSB(bits));
            bits &= bits - 1u;
            visible[slots + base + k] = cl.first_instance + 32u * w + i;
            ++k;
        }
    }
}
