#version 460
// Writes every word of a push-constant block of mixed member types back as raw bits, at
// words[pc.tag.x ...]: scalars, vectors, a std430 float array and a mat3 (whose columns have
// 16-byte strides), 128 bytes in all. The GL backend sets such a block member by member.
layout(local_size_x = 1) in;
layout(set = 0, binding = 0, std430) buffer Out { uint words[]; };
layout(push_constant, std430) uniform Push {
    float f;     // 0
    int i;       // 4
    uint u;      // 8
    vec2 v2;     // 16
    vec3 v3;     // 32
    float w[3];  // 44, stride 4
    mat3 m;      // 64, columns at 64, 80, 96
    uvec4 tag;   // 112: x = first output word
} pc;
void put(inout uint at, float v) { words[at++] = floatBitsToUint(v); }
void main() {
    uint at = pc.tag.x;
    put(at, pc.f);
    words[at++] = uint(pc.i);
    words[at++] = pc.u;
    put(at, pc.v2.x);
    put(at, pc.v2.y);
    for (int k = 0; k < 3; ++k) put(at, pc.v3[k]);
    for (int k = 0; k < 3; ++k) put(at, pc.w[k]);
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) put(at, pc.m[c][r]);
    for (int k = 0; k < 4; ++k) words[at++] = pc.tag[k];
}
