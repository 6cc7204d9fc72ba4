// The one vertex layout (renderer::Vertex, 72 bytes) and the transform every geometry pass
// shares, so depth prepass, forward and shadow positions are computed by identical code.
#ifndef HM_VERTEX_INPUT_GLSL
#define HM_VERTEX_INPUT_GLSL

#include "parity.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_tangent;
layout(location = 3) in vec2 in_uv0;
layout(location = 4) in vec2 in_uv1;
layout(location = 5) in vec4 in_color;

vec4 hm_world_position(GPUInstanceData inst) { return hm_mul(inst.model, vec4(in_position, 1.0)); }

#endif
