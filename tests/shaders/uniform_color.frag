#version 460
// Colour from a uniform buffer in a bind group (set 1) on top of the texture group (set 0).
layout(set = 0, binding = 0) uniform sampler2D u_texture;
layout(set = 1, binding = 0, std140) uniform Params { vec4 color; } params;
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 out_color;
void main() { out_color = params.color * texture(u_texture, v_uv); }
