#version 460
// The viewer's panel: textured, vertex-coloured triangles with alpha blending. Mode 1 copies
// the bound texture texel for texel (the rendered scene behind the panel).
layout(set = 0, binding = 0) uniform sampler2D ui_texture;

layout(push_constant, std140) uniform ImguiPush {
    vec4 scale_translate;
    vec4 params;
} pc;

layout(location = 0) in vec2 v_uv;
layout(location = 1) in vec4 v_color;
layout(location = 0) out vec4 out_color;

vec3 srgb_to_linear(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}

void main() {
    if (pc.params.x > 0.5) {
        out_color = vec4(texelFetch(ui_texture, ivec2(gl_FragCoord.xy), 0).rgb, 1.0);
        return;
    }
    vec4 c = v_color;
    // ImGui's colours are sRGB values; an sRGB target encodes on write, so decode them first.
    if (pc.params.y > 0.5) c.rgb = srgb_to_linear(c.rgb);
    out_color = c * texture(ui_texture, v_uv);
}
