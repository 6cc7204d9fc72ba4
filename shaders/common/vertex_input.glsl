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

// The instance a vertex belongs to. HM_GPU_CULL (the *_gpu_cull.vert variants, issue 31): the
// draw is one record of the instance-cull pass, whose instances are slots of the visible list
// (set 0 binding 5) holding instance indices; otherwise gl_InstanceIndex is the instance.
#ifdef HM_GPU_CULL
layout(set = 0, binding = 5, std430) readonly buffer VisibleInstances { uint visible_instances[]; };
#define HM_INSTANCE_INDEX visible_instances[gl_InstanceIndex]
#else
#define HM_INSTANCE_INDEX gl_InstanceIndex
#endif

vec4 hm_world_position(GPUInstanceData inst) { return hm_mul(inst.model, vec4(in_position, 1.0)); }

#endif
