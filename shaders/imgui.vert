#version 460
// The viewer's panel (Dear ImGui draw lists, drawn through the RHI by renderer/foundations/src/imgui_pass.cpp):
// pixel positions -> clip space. Clip y = -1 is the top row on every backend (the RHI's clip
// convention), so pixel y = 0 maps to -1 with no flip.
layout(location = 0) in vec2 in_pos;
layout(location = 1) in vec2 in_uv;
layout(location = 2) in vec4 in_color;  // UByte4Norm, sRGB-encoded (ImGui's colours)

layout(push_constant, std140) uniform ImguiPush {
    vec4 scale_translate;  // xy: 2 / display size, zw: -1
    vec4 params;           // x: mode (0 = UI, 1 = copy the texture texel for texel), y: 1 = target is sRGB
} pc;

layout(location = 0) out vec2 v_uv;
layout(location = 1) out vec4 v_color;

void main() {
    v_uv = in_uv;
    v_color = in_color;
    gl_Position = vec4(in_pos * pc.scale_translate.xy + pc.scale_translate.zw, 0.0, 1.0);
}
