#version 460
#extension GL_GOOGLE_include_directive : require
// Shadow caster: light-space transform of one cascade (chosen by push constant), instanced.
#include "bindings.glsl"
#include "vertex_input.glsl"

layout(push_constant, std140) uniform ShadowPush { uvec4 cascade; } pc;

layout(location = 0) out vec2 v_uv;
layout(location = 1) flat out uint v_material;
layout(location = 2) out vec2 v_uv1;

void main() {
    GPUInstanceData inst = instances[gl_InstanceIndex];
    gl_Position = hm_mul(global.cascade_view_projection[pc.cascade.x], hm_world_position(inst));
    v_uv = in_uv0;
    v_uv1 = in_uv1;
    v_material = inst.material_index;
}
