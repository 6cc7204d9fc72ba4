#version 460
#extension GL_GOOGLE_include_directive : require
// Fullscreen triangle from gl_VertexIndex (no vertex buffer), unprojected through the inverse
// view-projection to a world direction; z = 0 is the reverse-Z far plane, so with
// GREATER_OR_EQUAL the sky only covers pixels no geometry wrote.
#include "bindings.glsl"
#include "parity.glsl"

layout(location = 0) out vec3 v_direction;

void main() {
    vec2 ndc = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2)) * 2.0 - 1.0;
    gl_Position = vec4(ndc, 0.0, 1.0);
    // A point on the near plane (z = 1 in reverse-Z) minus the camera gives the view ray.
    vec4 p = hm_mul(global.inv_view_projection, vec4(ndc, 1.0, 1.0));
    v_direction = p.xyz / p.w - global.camera_position.xyz;
}
