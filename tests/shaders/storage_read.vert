#version 460
// A triangle over the whole target from gl_VertexIndex alone (no vertex buffer), for
// storage_read.frag.
void main() {
    const vec2 p = vec2(float((gl_VertexIndex & 1) << 2) - 1.0, float((gl_VertexIndex & 2) << 1) - 1.0);
    gl_Position = vec4(p, 0.0, 1.0);
}
