#version 460
#extension GL_GOOGLE_include_directive : require
// HDR -> display: exposure and ACES filmic (Narkowicz fit, or Hill's fit), linear output into
// an sRGB target (the hardware encodes). Debug modes pass through untouched (clamped only).
#include "bindings.glsl"
#include "tonemap.glsl"

layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 hdr = texelFetch(hdr_color, ivec2(gl_FragCoord.xy), 0).rgb;
    vec3 ldr = global.debug_mode != DEBUG_NONE ? clamp(hm_sanitize(hdr), 0.0, 1.0)
                                               : hm_tonemap(hdr, global.exposure, global.tonemap_operator);
    out_color = vec4(ldr, 1.0);
}
