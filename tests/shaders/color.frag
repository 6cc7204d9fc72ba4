#version 460
layout(location = 0) in vec3 v_color;
layout(push_constant, std140) uniform Push { vec4 offset_depth; vec4 tint; } pc;
layout(location = 0) out vec4 out_color;
void main() { out_color = vec4(v_color * pc.tint.rgb, pc.tint.a); }
