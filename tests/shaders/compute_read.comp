#version 460
// Reads what compute_write.comp produced in an earlier pass (buffer visibility between passes)
// and a sampled texture, and writes the sum to a second buffer.
layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer In { uint src[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Out { uint dst[]; };
layout(set = 0, binding = 2) uniform sampler2D u_tex;
void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= 256u) return;
    vec4 t = texelFetch(u_tex, ivec2(i % 16u, i / 16u), 0);
    dst[i] = src[i] + uint(t.x * 16.0 + 0.5);
}
