#version 460
#extension GL_GOOGLE_include_directive : require
// Depth prepass: same transform as forward.vert, bit for bit (invariant + shared helpers), so
// the forward pass can test EQUAL against this depth.
#include "bindings.glsl"
#include "vertex_input.glsl"

// uv, material and uv1 first: shadow_masked.frag (alpha test only) reads just these, so the
// prepass reuses it when no pass needs the normal/roughness outputs.
layout(location = 0) out vec2 v_uv;
layout(location = 1) flat out uint v_material;
layout(location = 2) out vec2 v_uv1;
layout(location = 3) out vec3 v_normal;
layout(location = 4) out vec4 v_tangent;
layout(location = 5) out vec4 v_color;  // COLOR_0: its alpha is part of the alpha test

invariant gl_Position;

void main() {
    GPUInstanceData inst = instances[HM_INSTANCE_INDEX];
    gl_Position = hm_mul(global.view_projection, hm_world_position(inst));
    v_normal = hm_mul3(inst.normal_matrix, in_normal);
    v_tangent = vec4(hm_mul3(mat3(inst.model), in_tangent.xyz), in_tangent.w * inst.det_sign);
    v_uv = in_uv0;
    v_uv1 = in_uv1;
    v_material = inst.material_index;
    v_color = in_color;
    gl_PointSize = 1.0;  // as forward.vert: a point covers the same pixel in both passes
}
