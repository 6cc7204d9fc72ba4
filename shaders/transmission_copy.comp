#version 460
#extension GL_GOOGLE_include_directive : require
// One mip of the transmission copy (renderer/passes/transmission_copy_pass.h): the box average
// of the single-sample HDR colour (the opaque scene and the sky) over the level's footprint of
// 2^mip x 2^mip source texels, read straight from the source (a level never reads another, so
// no texture is sampled and written in one pass). Up to 8 x 8 texels per output texel: exact
// for mips 0..3; above, an 8 x 8 subsample of the footprint (those levels serve only as blur).
layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(set = 0, binding = 0) uniform sampler2D source;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2D target;
layout(push_constant, std140) uniform Push { uvec4 params; } pc;  // x: mip

void main() {
    ivec2 o = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(target);
    if (o.x >= size.x || o.y >= size.y) return;
    ivec2 src = textureSize(source, 0);
    int s = 1 << int(pc.params.x);
    int n = min(s, 8);
    int stride = s / n;
    vec3 sum = vec3(0.0);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            ivec2 p = min(o * s + ivec2(x, y) * stride + ivec2(stride / 2), src - 1);
            sum += texelFetch(source, p, 0).rgb;
        }
    imageStore(target, o, vec4(sum / float(n * n), 1.0));
}
