#version 460
// GPU skinning and morph targets (renderer/passes/skinning_pass.h): one invocation per posed
// vertex, each workgroup inside one job (the group table says which job and where in it), so
// every branch on the job's influence and target counts is uniform across the group. The same equations as the CPU reference scene::deformed_vertices, in its order:
// morph deltas first (targets with a zero weight skipped), then the weighted sum of the joint
// matrices (influences in file order, 4 or 8), the position by it, the normal by its linear
// part's inverse transpose, the tangent by its linear part (w kept); then the normal is
// normalised (a zero normal becomes +Z) and a non-zero tangent too. Only position, normal and
// tangent are written: the posed range starts as a copy of the rest vertices (uvs, colours).

layout(local_size_x = 64) in;  // kSkinGroupSize

struct GPUSkinJob {
    uint vertex_count;
    uint src_vertex;
    uint dst_vertex;
    uint influence_offset;
    uint influences;
    uint joint_offset;
    uint target_offset;
    uint target_count;
    uint weight_offset;
    uint pad0;
    uint pad1;
    uint pad2;
};

// scene::Vertex as 18 floats: position 0..2, normal 3..5, tangent 6..9, uv0, uv1, colour.
layout(set = 0, binding = 0, std430) buffer SkinVertices { float vertex_data[]; };
layout(set = 0, binding = 1, std430) readonly buffer SkinJobs { GPUSkinJob jobs[]; };
layout(set = 0, binding = 2, std430) readonly buffer SkinInfluences { uint influence_data[]; };
layout(set = 0, binding = 3, std430) readonly buffer MorphDeltas { float delta_data[]; };
layout(set = 0, binding = 4, std430) readonly buffer JointMatrices { mat4 joint_matrices[]; };
layout(set = 0, binding = 5, std430) readonly buffer MorphWeights { float morph_weights[]; };
// Per workgroup: x the job, y its first vertex within the job.
layout(set = 0, binding = 6, std430) readonly buffer SkinGroups { uvec2 skin_groups[]; };

layout(push_constant, std430) uniform GPUSkinPush {
    uint groups;  // entries of skin_groups
    uint pad0;
    uint pad1;
    uint pad2;
} pc;

vec3 read3(uint at) { return vec3(vertex_data[at], vertex_data[at + 1u], vertex_data[at + 2u]); }
vec3 delta3(uint at) { return vec3(delta_data[at], delta_data[at + 1u], delta_data[at + 2u]); }

void main() {
    // Dispatched as x * y groups when one row of groups would pass 65535 (SkinningPass).
    const uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    if (group >= pc.groups) return;
    const uvec2 entry = skin_groups[group];
    const GPUSkinJob job = jobs[entry.x];
    const uint v = entry.y + gl_LocalInvocationID.x;
    if (v >= job.vertex_count) return;
    const uint src = (job.src_vertex + v) * 18u;
    vec3 p = read3(src);
    vec3 n = read3(src + 3u);
    vec4 t = vec4(read3(src + 6u), vertex_data[src + 9u]);
    for (uint k = 0u; k < job.target_count; ++k) {
        const float w = morph_weights[job.weight_offset + k];
        if (w == 0.0) continue;
        const uint d = job.target_offset + (k * job.vertex_count + v) * 9u;
        p += w * delta3(d);
        n += w * delta3(d + 3u);
        t.xyz += w * delta3(d + 6u);
    }
    if (job.influences > 0u) {
        const uint base = (job.influence_offset + v) * 12u;
        mat4 m = mat4(0.0);
        for (uint k = 0u; k < job.influences; ++k) {
            const uint packed = influence_data[base + k / 2u];
            const uint joint = (k % 2u) == 0u ? (packed & 0xffffu) : (packed >> 16u);
            m += uintBitsToFloat(influence_data[base + 4u + k]) * joint_matrices[job.joint_offset + joint];
        }
        p = vec3(m * vec4(p, 1.0));
        const mat3 linear = mat3(m);
        n = transpose(inverse(linear)) * n;
        t.xyz = linear * t.xyz;
    }
    const float len = length(n);
    n = len > 0.0 ? n / len : vec3(0.0, 0.0, 1.0);
    if (length(t.xyz) > 0.0) t.xyz = normalize(t.xyz);
    const uint dst = (job.dst_vertex + v) * 18u;
    vertex_data[dst] = p.x;
    vertex_data[dst + 1u] = p.y;
    vertex_data[dst + 2u] = p.z;
    vertex_data[dst + 3u] = n.x;
    vertex_data[dst + 4u] = n.y;
    vertex_data[dst + 5u] = n.z;
    vertex_data[dst + 6u] = t.x;
    vertex_data[dst + 7u] = t.y;
    vertex_data[dst + 8u] = t.z;
    vertex_data[dst + 9u] = t.w;
}
