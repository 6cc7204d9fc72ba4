#version 460
// Each workgroup of a dispatch writes 1 + x + 10 y at [y * 4 + x] (conformance_indirect.cpp:
// the groups a dispatch_indirect ran are the entries that are not 0).
layout(local_size_x = 1) in;
layout(set = 0, binding = 0, std430) writeonly buffer Out { uint ids[]; };
void main() {
    const uvec3 g = gl_WorkGroupID;
    ids[g.y * 4u + g.x] = 1u + g.x + 10u * g.y + 100u * g.z;
}
