#version 460
// Fullscreen triangle for post-processing: covers the viewport after clipping; uv in [0,1]
// with v = 0 on the top row (the RHI's row order on every backend).
layout(location = 0) out vec2 v_uv;

void main() {
    vec2 uv = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
    v_uv = uv;
    gl_Position = vec4(uv * 2.0 - 1.0, 0.0, 1.0);
}
