#version 460
// Position straight in clip space (no matrix: exact on every backend), offset and depth from
// push constants so one vertex buffer serves the depth tests.
layout(location = 0) in vec2 in_position;
layout(location = 1) in vec3 in_color;
layout(push_constant, std140) uniform Push { vec4 offset_depth; vec4 tint; } pc;
layout(location = 0) out vec3 v_color;
void main() {
    v_color = in_color;
    gl_Position = vec4(in_position + pc.offset_depth.xy, pc.offset_depth.z, 1.0);
}
