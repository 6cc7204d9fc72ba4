#version 460
// Reads and writes one rgba32f storage image in place (the path tracer's accumulators do):
// each texel becomes 2x + 1. WebGPU core reads and writes only r32 formats in one image.
layout(local_size_x = 4, local_size_y = 4) in;
layout(set = 0, binding = 0, rgba32f) uniform image2D u_image;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    imageStore(u_image, p, imageLoad(u_image, p) * 2.0 + 1.0);
}
