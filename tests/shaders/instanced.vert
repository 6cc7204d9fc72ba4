#version 460
// Per-instance data from a storage buffer indexed by gl_InstanceIndex, which includes
// first_instance on both APIs (GL: gl_BaseInstance through SPIRV-Cross).
struct InstanceData { vec4 offset; vec4 color; };
layout(set = 0, binding = 0, std430) readonly buffer Instances { InstanceData instances[]; };
layout(location = 0) in vec2 in_position;
layout(location = 0) out vec3 v_color;
void main() {
    InstanceData inst = instances[gl_InstanceIndex];
    v_color = inst.color.rgb;
    gl_Position = vec4(in_position + inst.offset.xy, 0.5, 1.0);
}
