#version 460
// Depth-only pipeline: no fragment shader; depth from push constant.
layout(location = 0) in vec2 in_position;
layout(push_constant, std140) uniform Push { vec4 offset_depth; vec4 tint; } pc;
void main() { gl_Position = vec4(in_position + pc.offset_depth.xy, pc.offset_depth.z, 1.0); }
