#version 460
// Writes the conformance triangle (three ColorVertex: x, y, r, g, b, as kTriangle in
// conformance_draw.cpp) into a buffer that a later render pass draws as its vertex buffer.
layout(local_size_x = 16) in;
layout(set = 0, binding = 0, std430) buffer Vertices { float vertices[]; };
const float kTriangle[15] = float[](-0.8, -0.7, 1.0, 0.0, 0.0, 0.7, -0.5, 0.0, 1.0, 0.0, -0.2, 0.8, 0.0, 0.0, 1.0);
void main() {
    const uint i = gl_LocalInvocationID.x;
    if (i < 15u) vertices[i] = kTriangle[i];
}
