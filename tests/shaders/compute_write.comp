#version 460
// Writes a storage buffer (data[i] = 2i + 1) and an RGBA16F image with a coordinate pattern.
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, std430) buffer Data { uint data[]; };
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2D u_image;
layout(push_constant, std140) uniform Push { uvec4 size; } pc;
void main() {
    uvec2 p = gl_GlobalInvocationID.xy;
    if (p.x >= pc.size.x || p.y >= pc.size.y) return;
    uint i = p.y * pc.size.x + p.x;
    data[i] = 2u * i + 1u;
    imageStore(u_image, ivec2(p), vec4(float(p.x) / 16.0, float(p.y) / 16.0, 0.5, 1.0));
}
