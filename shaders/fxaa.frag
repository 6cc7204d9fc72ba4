#version 460
#extension GL_GOOGLE_include_directive : require
// FXAA on the tonemapped image (renderer/passes/fxaa_pass.h), from the algorithm's published
// description (Lottes 2009/2011): a local luma contrast test, the edge's orientation from
// second differences, a walk along the edge to both of its ends, and a resample toward the
// other side of the edge by the pixel's distance from the nearer end, or by a sub-pixel blend
// where that is larger. The input is sampled bilinearly (set 2, binding 1: the tonemap input slot).
#include "bindings.glsl"

layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 out_color;

// Contrast below max(kEdgeMin, kEdgeRel * local max luma) is not an edge.
const float kEdgeRel = 0.125;
const float kEdgeMin = 0.0312;
// Share of the sub-pixel blend (0 = none, 1 = the full neighbourhood average).
const float kSubpix = 0.75;
// The walk: step sizes in texels, growing with distance so long edges stay affordable.
const int kSteps = 10;
const float kStep[kSteps] = float[](1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 4.0, 8.0);

// Perceptual luma: the target holds linear values (an sRGB target decodes on sampling), and the
// edge thresholds are made for gamma-encoded luma; sqrt is close to the sRGB curve.
float luma(vec3 c) { return sqrt(max(dot(c, vec3(0.299, 0.587, 0.114)), 0.0)); }
float luma_at(vec2 uv) { return luma(textureLod(hdr_color, uv, 0.0).rgb); }
float luma_off(vec2 uv, vec2 texel, int x, int y) { return luma_at(uv + vec2(x, y) * texel); }

void main() {
    const vec2 texel = 1.0 / vec2(textureSize(hdr_color, 0));
    const vec2 uv = (floor(gl_FragCoord.xy) + 0.5) * texel;
    const vec4 center = textureLod(hdr_color, uv, 0.0);
    const float m = luma(center.rgb);
    // Rows grow downward (v = 0 is the top row): "north" is -y.
    const float n = luma_off(uv, texel, 0, -1), s = luma_off(uv, texel, 0, 1);
    const float w = luma_off(uv, texel, -1, 0), e = luma_off(uv, texel, 1, 0);
    const float lo = min(m, min(min(n, s), min(w, e)));
    const float hi = max(m, max(max(n, s), max(w, e)));
    const float range = hi - lo;
    if (range < max(kEdgeMin, hi * kEdgeRel)) {
        out_color = center;
        return;
    }
    const float nw = luma_off(uv, texel, -1, -1), ne = luma_off(uv, texel, 1, -1);
    const float sw = luma_off(uv, texel, -1, 1), se = luma_off(uv, texel, 1, 1);

    // Sub-pixel aliasing: how far the pixel stands out from its 3x3 neighbourhood's low-pass.
    const float average = (2.0 * (n + s + w + e) + (nw + ne + sw + se)) / 12.0;
    const float contrast = clamp(abs(average - m) / range, 0.0, 1.0);
    const float smooth_contrast = smoothstep(0.0, 1.0, contrast);
    const float subpix_offset = smooth_contrast * smooth_contrast * kSubpix;

    // Orientation: the second differences across rows say a horizontal edge, across columns a
    // vertical one (weighted 1-2-1 along the edge).
    const float across_rows = abs(nw - 2.0 * w + sw) + 2.0 * abs(n - 2.0 * m + s) + abs(ne - 2.0 * e + se);
    const float across_cols = abs(nw - 2.0 * n + ne) + 2.0 * abs(w - 2.0 * m + e) + abs(sw - 2.0 * s + se);
    const bool horizontal = across_cols >= across_rows;  // the edge runs along x: step across it in y

    // Which side of the pixel the edge lies on: the neighbour with the larger luma step.
    const float l1 = horizontal ? n : w, l2 = horizontal ? s : e;
    const float g1 = abs(l1 - m), g2 = abs(l2 - m);
    const bool first_side = g1 >= g2;
    const float gradient = 0.25 * max(g1, g2);
    float step_across = horizontal ? texel.y : texel.x;
    float side_luma;
    if (first_side) {
        step_across = -step_across;
        side_luma = 0.5 * (l1 + m);
    } else {
        side_luma = 0.5 * (l2 + m);
    }

    // Walk along the edge from the point halfway to the neighbour, in both directions, until the
    // luma there leaves the edge's average by more than a quarter of its gradient.
    vec2 edge_uv = uv;
    if (horizontal)
        edge_uv.y += 0.5 * step_across;
    else
        edge_uv.x += 0.5 * step_across;
    const vec2 along = horizontal ? vec2(texel.x, 0.0) : vec2(0.0, texel.y);
    vec2 uv_neg = edge_uv - along, uv_pos = edge_uv + along;
    float end_neg = luma_at(uv_neg) - side_luma, end_pos = luma_at(uv_pos) - side_luma;
    bool done_neg = abs(end_neg) >= gradient, done_pos = abs(end_pos) >= gradient;
    for (int i = 1; i < kSteps && !(done_neg && done_pos); ++i) {
        if (!done_neg) {
            uv_neg -= along * kStep[i];
            end_neg = luma_at(uv_neg) - side_luma;
            done_neg = abs(end_neg) >= gradient;
        }
        if (!done_pos) {
            uv_pos += along * kStep[i];
            end_pos = luma_at(uv_pos) - side_luma;
            done_pos = abs(end_pos) >= gradient;
        }
    }
    const float dist_neg = horizontal ? uv.x - uv_neg.x : uv.y - uv_neg.y;
    const float dist_pos = horizontal ? uv_pos.x - uv.x : uv_pos.y - uv.y;
    const bool neg_nearer = dist_neg < dist_pos;
    const float dist = min(dist_neg, dist_pos);
    const float span = dist_neg + dist_pos;
    // The nearer end must step the way the centre does relative to the edge's average;
    // otherwise the pixel lies on the far side of the edge's end and is left unshifted.
    const bool centre_below = m - side_luma < 0.0;
    const bool end_ok = ((neg_nearer ? end_neg : end_pos) < 0.0) != centre_below;
    const float edge_offset = end_ok ? 0.5 - dist / span : 0.0;

    const float offset = max(edge_offset, subpix_offset);
    vec2 final_uv = uv;
    if (horizontal)
        final_uv.y += offset * step_across;
    else
        final_uv.x += offset * step_across;
    out_color = vec4(textureLod(hdr_color, final_uv, 0.0).rgb, center.a);
}
