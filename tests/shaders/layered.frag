#version 460
// Samples a 2D array (layer from push constant) and a cube map (face direction by screen half).
layout(set = 0, binding = 0) uniform sampler2DArray u_array;
layout(set = 0, binding = 1) uniform samplerCube u_cube;
layout(push_constant, std140) uniform Push { vec4 params; } pc;
layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 out_color;
void main() {
    if (v_uv.x < 0.5) {
        out_color = texture(u_array, vec3(v_uv.x * 2.0, v_uv.y, pc.params.x));
    } else {
        // One cube face per horizontal band: +X, -X, +Y, -Y, +Z, -Z.
        int face = min(int(v_uv.y * 6.0), 5);
        vec3 dirs[6] = vec3[6](vec3(1, 0, 0), vec3(-1, 0, 0), vec3(0, 1, 0), vec3(0, -1, 0), vec3(0, 0, 1), vec3(0, 0, -1));
        out_color = texture(u_cube, dirs[face]);
    }
}
