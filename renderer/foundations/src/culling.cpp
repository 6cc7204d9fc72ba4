#include "hm/renderer/culling.h"

#include <algorithm>
#include <cmath>

namespace hm::renderer {
namespace {

// The clip-space planes of a view-projection, as world-space planes: x >= -w, x <= w, y >= -w,
// y <= w, z >= 0 (reverse-Z: far), z <= w (near). Normalised, so a margin is a distance.
std::array<glm::vec4, 6> clip_planes(const glm::mat4& vp) {
    const glm::mat4 t = glm::transpose(vp);
    return {t[3] + t[0], t[3] - t[0], t[3] + t[1], t[3] - t[1], t[2], t[3] - t[2]};
}

void add_plane(CullVolume& v, glm::vec4 p) {
    const float len = glm::length(glm::vec3(p));
    if (!(len > 0.0f) || !std::isfinite(len)) return;  // an infinite far plane bounds nothing
    v.planes[v.plane_count++] = p / len;
}

// How far outside a plane may be before a box counts as outside (world units, relative to the
// plane's offset): the CPU's plane test and the GPU's clipping round differently.
float margin(const glm::vec4& p) { return 1e-4f * (1.0f + std::abs(p.w)); }

}  // namespace

bool CullVolume::outside(const Bounds& b) const {
    const glm::vec3 c = 0.5f * (b.lo + b.hi), e = 0.5f * (b.hi - b.lo);
    for (uint32_t i = 0; i < plane_count; ++i) {
        const glm::vec4& p = planes[i];
        const float d = glm::dot(glm::vec3(p), c) + p.w, r = glm::dot(glm::abs(glm::vec3(p)), e);
        if (d + r < -margin(p)) return true;
    }
    if (sphere.w >= 0.0f) {
        const glm::vec3 q = glm::clamp(glm::vec3(sphere), b.lo, b.hi) - glm::vec3(sphere);
        const float r = sphere.w * (1.0f + 1e-4f) + 1e-4f;
        if (glm::dot(q, q) > r * r) return true;
    }
    return false;
}

bool CullVolume::inside(const Bounds& b) const {
    const glm::vec3 c = 0.5f * (b.lo + b.hi), e = 0.5f * (b.hi - b.lo);
    for (uint32_t i = 0; i < plane_count; ++i) {
        const glm::vec4& p = planes[i];
        if (glm::dot(glm::vec3(p), c) + p.w - glm::dot(glm::abs(glm::vec3(p)), e) < margin(p)) return false;
    }
    if (sphere.w >= 0.0f) {
        // Every corner inside the sphere: the farthest corner from its centre.
        const glm::vec3 s(sphere);
        const glm::vec3 far = glm::max(glm::abs(b.lo - s), glm::abs(b.hi - s));
        if (glm::dot(far, far) > sphere.w * sphere.w) return false;
    }
    return true;
}

bool CullVolume::covers_no_sample(const Bounds& b) const {
    if (viewport.x <= 0.0f) return false;
    const glm::vec3 c = 0.5f * (b.lo + b.hi), e = 0.5f * (b.hi - b.lo);
    // The corners' clip positions from the centre's and the three half-extent columns.
    const glm::mat4& m = view_projection;
    const glm::vec4 cc = m * glm::vec4(c, 1.0f);
    const glm::vec4 ax = m[0] * e.x, ay = m[1] * e.y, az = m[2] * e.z;
    // A bound of how far a corner's float clip position may be from the one the vertex shader
    // computes for a vertex in the box (the model transform, then the view-projection, about
    // 20 roundings of at most 2^-24 of the magnitudes summed): kClipError of the sum of the
    // terms' magnitudes, with a margin of three.
    constexpr float kClipError = 1.0f / 262144.0f;  // 2^-18
    const glm::vec3 mag = glm::abs(c) + e;
    const glm::vec4 err = kClipError * (glm::abs(m[0]) * mag.x + glm::abs(m[1]) * mag.y + glm::abs(m[2]) * mag.z + glm::abs(m[3]));
    glm::vec2 lo(1e30f), hi(-1e30f);
    for (int k = 0; k < 8; ++k) {
        const glm::vec4 v = cc + ((k & 1) ? ax : -ax) + ((k & 2) ? ay : -ay) + ((k & 4) ? az : -az);
        // Reaching behind the eye, or too close to it to bound the division: no bound on its projection.
        if (!(v.w > 2.0f * err.w + 1e-6f)) return false;
        const glm::vec2 ndc = glm::vec2(v) / v.w;
        // |x'/w' - x/w| <= (|x' - x| + |x/w| |w' - w|) / (w - |w' - w|), and the viewport
        // transform's rounding (2^-20 of NDC, far more than it).
        const glm::vec2 d = (glm::vec2(err) + glm::abs(ndc) * err.w) / (v.w - err.w) + 1.0f / 1048576.0f;
        lo = glm::min(lo, ndc - d);
        hi = glm::max(hi, ndc + d);
    }
    // Pixel coordinates (the Y flip maps centres to centres), widened by the snapping margin.
    const glm::vec2 plo = (lo * 0.5f + 0.5f) * viewport - snap, phi = (hi * 0.5f + 0.5f) * viewport + snap;
    // A centre k + 0.5 in [plo, phi] exists iff floor(phi - 0.5) >= ceil(plo - 0.5).
    return std::floor(phi.x - 0.5f) < std::ceil(plo.x - 0.5f) || std::floor(phi.y - 0.5f) < std::ceil(plo.y - 0.5f);
}

float snap_margin(uint32_t subpixel_bits) { return std::ldexp(1.0f, -int(std::min(subpixel_bits, 16u))); }

CullVolume camera_volume(const glm::mat4& vp, glm::vec2 viewport) {
    CullVolume v;
    v.view_projection = vp;
    v.viewport = viewport;
    for (const glm::vec4& p : clip_planes(vp)) add_plane(v, p);
    return v;
}

CullVolume caster_volume(const glm::mat4& vp, glm::vec2 viewport, glm::vec3 light, float range) {
    CullVolume v;
    v.view_projection = vp;
    v.viewport = viewport;
    v.near_plane = false;
    const auto planes = clip_planes(vp);
    for (int i = 0; i < 5; ++i) add_plane(v, planes[i]);  // not the near plane (z <= w)
    if (range > 0.0f) v.sphere = glm::vec4(light, range);
    return v;
}

}  // namespace hm::renderer
