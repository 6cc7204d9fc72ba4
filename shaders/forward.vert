#version 460
#extension GL_GOOGLE_include_directive : require
// Forward pass vertex shader: gl_Position is computed exactly as in depth_prepass.vert
// (invariant, shared helpers), which the EQUAL depth test relies on.
#include "bindings.glsl"
#include "vertex_input.glsl"

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec4 v_tangent;
layout(location = 3) out vec2 v_uv;
layout(location = 4) out vec4 v_color;
layout(location = 5) flat out uint v_material;
layout(location = 6) out vec2 v_uv1;
layout(location = 7) flat out vec3 v_model_scale;  // KHR_materials_volume: thickness is in the mesh's space
layout(location = 8) flat out uint v_instance_flags;  // INSTANCE_UNLIT: a point or line without NORMAL

invariant gl_Position;

void main() {
    GPUInstanceData inst = instances[HM_INSTANCE_INDEX];
    vec4 world = hm_world_position(inst);
    gl_Position = hm_mul(global.view_projection, world);
    v_world = world.xyz;
    v_normal = hm_mul3(inst.normal_matrix, in_normal);
    v_tangent = vec4(hm_mul3(mat3(inst.model), in_tangent.xyz), in_tangent.w * inst.det_sign);
    v_uv = in_uv0;
    v_uv1 = in_uv1;
    v_color = in_color;
    v_material = inst.material_index;
    v_model_scale = vec3(length(inst.model[0].xyz), length(inst.model[1].xyz), length(inst.model[2].xyz));
    v_instance_flags = inst.flags;
    gl_PointSize = 1.0;  // points are one pixel (glTF 2.0 recommends 1px); ignored by lines and triangles
}
