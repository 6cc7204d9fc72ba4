#version 460
#extension GL_GOOGLE_include_directive : require
// Opaque prepass: no discard anywhere, so early depth testing always applies.
#include "bindings.glsl"
#include "prepass_output.glsl"

void main() { hm_write_prepass(materials[v_material]); }
