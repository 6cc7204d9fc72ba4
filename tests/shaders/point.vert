#version 460
// color.vert with a point size: the vertex shader of every topology in the primitive-topology
// conformance case (PointList pipelines must write gl_PointSize; the others ignore it).
layout(location = 0) in vec2 in_position;
layout(location = 1) in vec3 in_color;
layout(push_constant, std140) uniform Push { vec4 offset_depth; vec4 tint; } pc;
layout(location = 0) out vec3 v_color;
void main() {
    v_color = in_color;
    gl_Position = vec4(in_position + pc.offset_depth.xy, pc.offset_depth.z, 1.0);
    gl_PointSize = 1.0;
}
