#version 460
// Depth-compare sampling of a D32F texture (the shadow-map path): reference depth from uv.x.
layout(set = 0, binding = 0) uniform sampler2DShadow u_shadow;
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 out_color;
void main() {
    float lit = texture(u_shadow, vec3(v_uv, v_uv.x));
    out_color = vec4(lit, lit, lit, 1.0);
}
