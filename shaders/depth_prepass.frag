#version 460
#extension GL_GOOGLE_include_directive : require
// Opaque prepass: no discard anywhere, so early depth testing always applies.
#include "bindings.glsl"
#include "prepass_output.glsl"

void main() {
    HmUvInputs uvs = hm_uv_inputs(v_uv, v_uv1);  // before any storage-buffer read (bindings.glsl)
    hm_write_prepass(materials[v_material], uvs);
}
