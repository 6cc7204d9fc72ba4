#version 460
#extension GL_GOOGLE_include_directive : require
// Shadow caster: light-space transform of one cascade, or of one layer of the punctual shadow
// map (spot light, point light cube face), chosen by push constant; instanced.
#include "bindings.glsl"
#include "vertex_input.glsl"

layout(push_constant, std140) uniform ShadowPush { uvec4 cascade; } pc;  // x: cascade or layer, y: 1 = punctual layer

layout(location = 0) out vec2 v_uv;
layout(location = 1) flat out uint v_material;
layout(location = 2) out vec2 v_uv1;
layout(location = 5) out vec4 v_color;  // as depth_prepass.vert: COLOR_0 for the alpha test

void main() {
    GPUInstanceData inst = instances[HM_INSTANCE_INDEX];
    mat4 vp = pc.cascade.y != 0u ? global.punctual_shadow_vp[pc.cascade.x] : global.cascade_view_projection[pc.cascade.x];
    gl_Position = hm_mul(vp, hm_world_position(inst));
    v_uv = in_uv0;
    v_uv1 = in_uv1;
    v_material = inst.material_index;
    v_color = in_color;
}
