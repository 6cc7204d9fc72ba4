#version 460
// Writes one coordinate pattern into storage images of the formats WebGPU core cannot store
// (r8, rg8, r16f, rg16f: the WebGPU backend allocates rgba8 / rgba16f and narrows readbacks).
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, r8) uniform writeonly image2D u_r8;
layout(set = 0, binding = 1, rg8) uniform writeonly image2D u_rg8;
layout(set = 0, binding = 2, r16f) uniform writeonly image2D u_r16f;
layout(set = 0, binding = 3, rg16f) uniform writeonly image2D u_rg16f;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    // Exact in 8-bit unorm and in half floats: multiples of 1/255 and of 1/16.
    vec4 unorm = vec4(float(p.x * 8) / 255.0, float(p.y * 8) / 255.0, 0.0, 1.0);
    vec4 half_value = vec4(float(p.x) / 16.0, float(p.y) / 16.0 + 2.0, 0.0, 1.0);
    imageStore(u_r8, p, unorm);
    imageStore(u_rg8, p, unorm);
    imageStore(u_r16f, p, half_value);
    imageStore(u_rg16f, p, half_value);
}
