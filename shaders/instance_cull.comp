#version 460
// GPU culling of instanced draws (issue 31, renderer/foundations gpu_cull.h). One workgroup per
// cluster (at most 64 consecutive instances of one draw): each invocation tests its instance's
// world box against the view's planes and range sphere (the same test as CullVolume::outside),
// the workgroup compacts its visible instances in instance order into a slice of the visible
// list that one atomic hands out, and writes the cluster's DrawIndexedIndirectArgs. The count is
// clamped to the list's capacity here: no slot at or past `capacity` is ever written and the
// records' instance counts add up to min(visible, capacity). The records stay in cluster order,
// so the draws (and so the image) do not depend on which workgroup ran first.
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
layout(set = 0, binding = 3, std430) writeonly buffer Args { uint args[]; };  // 5 words per cluster
layout(set = 0, binding = 4, std430) buffer Counter { uint counter; };

layout(push_constant, std140) uniform Push {
    vec4 planes[6];
    vec4 sphere;   // w < 0: none
    uvec4 counts;  // x: planes, y: capacity, z: clusters, w: 0 = reset the counter, 1 = cull
} pc;

shared uint offsets[64];
shared uint slice_base;
shared uint slice_keep;

bool outside(Box b) {
    const vec3 c = 0.5 * (b.lo.xyz + b.hi.xyz), e = 0.5 * (b.hi.xyz - b.lo.xyz);
    for (uint i = 0u; i < pc.counts.x; ++i) {
        const vec4 p = pc.planes[i];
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

void main() {
    const uint c = gl_WorkGroupID.y * 65535u + gl_WorkGroupID.x, l = gl_LocalInvocationID.x;  // gpu_cull.cpp: kMaxGroupsX
    if (pc.counts.w == 0u) {
        if (c == 0u && l == 0u) counter = 0u;
        return;
    }
    if (c >= pc.counts.z) return;  // uniform per workgroup: no barrier is skipped by part of it
    const Cluster cl = clusters[c];
    const bool vis = l < cl.instance_count && !outside(boxes[cl.first_instance + l]);
    offsets[l] = vis ? 1u : 0u;
    barrier();
    if (l == 0u) {
        uint n = 0u;
        for (uint i = 0u; i < 64u; ++i) {
            const uint f = offsets[i];
            offsets[i] = n;
            n += f;
        }
        const uint base = n > 0u ? atomicAdd(counter, n) : 0u;
        const uint cap = pc.counts.y;
        const uint keep = base >= cap ? 0u : min(n, cap - base);
        slice_base = base;
        slice_keep = keep;
        args[c * 5u + 0u] = cl.index_count;
        args[c * 5u + 1u] = keep;
        args[c * 5u + 2u] = cl.first_index;
        args[c * 5u + 3u] = uint(cl.vertex_offset);
        args[c * 5u + 4u] = keep > 0u ? base : 0u;
    }
    barrier();
    if (vis && offsets[l] < slice_keep) visible[slice_base + offsets[l]] = cl.first_instance + l;
}
