#version 460
#extension GL_GOOGLE_include_directive : require
// Environment background: the cubemap along the view ray, rotated around +Y by the
// environment rotation (the same rotation the IBL lookups use), times the IBL intensity.
#include "bindings.glsl"
#include "parity.glsl"
#include "tonemap.glsl"
#include "ibl.glsl"

layout(location = 0) in vec3 v_direction;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 d = hm_rotate_y(hm_normalize(v_direction), global.ibl_rotation);
    out_color = vec4(hm_sanitize(texture(skybox_cube, d).rgb * global.ibl_intensity), 1.0);
}
