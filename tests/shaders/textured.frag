#version 460
layout(set = 0, binding = 0) uniform sampler2D u_texture;
// x: uv scale, y: lod (< 0: implicit lod), zw: uv offset.
layout(push_constant, std140) uniform Push { vec4 params; } pc;
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 out_color;
void main() {
    vec2 uv = v_uv * pc.params.x + pc.params.zw;
    out_color = pc.params.y < 0.0 ? texture(u_texture, uv) : textureLod(u_texture, uv, pc.params.y);
}
