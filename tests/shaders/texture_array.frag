#version 460
#extension GL_EXT_nonuniform_qualifier : require
// A runtime-sized texture array (BindingLayoutEntry::array_count), indexed per fragment: the
// left third of the target reads element 0, the middle third element 2, the right third
// element 5 (elements 1, 3, 4 and the rest are never written and never read).
layout(set = 0, binding = 0) uniform sampler2D u_textures[];
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 out_color;
void main() {
    const uint element = v_uv.x < 1.0 / 3.0 ? 0u : v_uv.x < 2.0 / 3.0 ? 2u : 5u;
    out_color = texture(u_textures[nonuniformEXT(element)], vec2(0.5));
}
