// Procedural shapes and the per-primitive fix-ups (flat normals, tangents, bounds).
#include "hm/scene/geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <glm/gtc/constants.hpp>

namespace hm::scene {
namespace {

// Below this a triangle's uv parallelogram or a tangent length is treated as zero. The values
// are relative to unit-ish meshes; real assets at millimetre scale still clear them by far.
constexpr float kDegenerateUvArea = 1e-12f;
constexpr float kDegenerateLength = 1e-8f;
// An accumulated tangent shorter than this after Gram-Schmidt has no usable direction (it was
// parallel to the normal, or contributions cancelled, e.g. at a uv mirror seam).
constexpr float kMinTangentLength = 1e-6f;

// Emits the two triangles of every cell of a (rows + 1) x (cols + 1) vertex grid starting at
// `base`, then drops zero-area triangles (collapsed poles) and orients each remaining triangle
// so its geometric normal agrees with the vertex normals. Doing the orientation numerically
// keeps each shape's parametrisation free to choose its uv directions.
void add_grid_triangles(Primitive& p, uint32_t base, uint32_t rows, uint32_t cols) {
    const uint32_t stride = cols + 1;
    for (uint32_t i = 0; i < rows; ++i) {
        for (uint32_t j = 0; j < cols; ++j) {
            const uint32_t a = base + i * stride + j;
            const uint32_t b = a + stride;
            const uint32_t c = b + 1;
            const uint32_t d = a + 1;
            for (const auto& tri : {std::array<uint32_t, 3>{a, b, c}, std::array<uint32_t, 3>{a, c, d}}) {
                const glm::vec3 p0 = p.vertices[tri[0]].position;
                const glm::vec3 face = glm::cross(p.vertices[tri[1]].position - p0, p.vertices[tri[2]].position - p0);
                if (face == glm::vec3(0.0f)) continue;
                const glm::vec3 n = p.vertices[tri[0]].normal + p.vertices[tri[1]].normal + p.vertices[tri[2]].normal;
                if (glm::dot(face, n) >= 0.0f) {
                    p.indices.insert(p.indices.end(), {tri[0], tri[1], tri[2]});
                } else {
                    p.indices.insert(p.indices.end(), {tri[0], tri[2], tri[1]});
                }
            }
        }
    }
}

void finish(Primitive& p) {
    generate_tangents(p, 0);
    compute_primitive_bounds(p);
}

}  // namespace

void compute_primitive_bounds(Primitive& primitive) {
    if (primitive.vertices.empty()) {
        primitive.bounds_min = primitive.bounds_max = glm::vec3(0.0f);
        return;
    }
    glm::vec3 lo(std::numeric_limits<float>::max());
    glm::vec3 hi(std::numeric_limits<float>::lowest());
    for (const Vertex& v : primitive.vertices) {
        lo = glm::min(lo, v.position);
        hi = glm::max(hi, v.position);
    }
    primitive.bounds_min = lo;
    primitive.bounds_max = hi;
}

void make_flat_normals(Primitive& primitive) {
    std::vector<Vertex> flat;
    flat.reserve(primitive.indices.size());
    for (size_t t = 0; t + 2 < primitive.indices.size(); t += 3) {
        Vertex v[3] = {primitive.vertices[primitive.indices[t]], primitive.vertices[primitive.indices[t + 1]],
                       primitive.vertices[primitive.indices[t + 2]]};
        const glm::vec3 face = glm::cross(v[1].position - v[0].position, v[2].position - v[0].position);
        const float len = glm::length(face);
        const glm::vec3 n = len > 0.0f ? face / len : glm::vec3(0.0f, 0.0f, 1.0f);
        for (Vertex& corner : v) {
            corner.normal = n;
            flat.push_back(corner);
        }
    }
    primitive.vertices = std::move(flat);
    primitive.indices.resize(primitive.vertices.size());
    for (uint32_t i = 0; i < primitive.indices.size(); ++i) primitive.indices[i] = i;
}

uint32_t generate_tangents(Primitive& primitive, int texcoord) {
    const size_t n = primitive.vertices.size();
    std::vector<glm::vec3> tan(n, glm::vec3(0.0f));
    std::vector<glm::vec3> bit(n, glm::vec3(0.0f));
    auto uv_of = [texcoord](const Vertex& v) { return texcoord == 1 ? v.uv1 : v.uv0; };

    for (size_t t = 0; t + 2 < primitive.indices.size(); t += 3) {
        const uint32_t idx[3] = {primitive.indices[t], primitive.indices[t + 1], primitive.indices[t + 2]};
        const Vertex* v[3] = {&primitive.vertices[idx[0]], &primitive.vertices[idx[1]], &primitive.vertices[idx[2]]};
        const glm::vec3 e1 = v[1]->position - v[0]->position;
        const glm::vec3 e2 = v[2]->position - v[0]->position;
        const glm::vec2 d1 = uv_of(*v[1]) - uv_of(*v[0]);
        const glm::vec2 d2 = uv_of(*v[2]) - uv_of(*v[0]);
        const float det = d1.x * d2.y - d2.x * d1.y;
        if (std::abs(det) < kDegenerateUvArea) continue;  // no uv gradient: contributes nothing
        // dP/du and dP/dv of the triangle. glTF's v runs down the image while a normal map's
        // green (+Y) points up it, so the bitangent the shader reconstructs as cross(n, t) * w
        // must match -dP/dv; accumulating -dP/dv here makes w = +1 for an unmirrored mapping
        // (the same convention as MikkTSpace with the sign negated, as three.js and the
        // Khronos sample viewer do for glTF).
        const glm::vec3 sdir = (e1 * d2.y - e2 * d1.y) / det;
        const glm::vec3 tdir = -(e2 * d1.x - e1 * d2.x) / det;
        const float ls = glm::length(sdir);
        const float lt = glm::length(tdir);
        if (ls < kDegenerateLength || lt < kDegenerateLength) continue;
        // Weight each corner by its angle, as MikkTSpace does, so a vertex's result does not
        // depend on how a fan around it was triangulated.
        for (int c = 0; c < 3; ++c) {
            const glm::vec3 a = v[(c + 1) % 3]->position - v[c]->position;
            const glm::vec3 b = v[(c + 2) % 3]->position - v[c]->position;
            const float la = glm::length(a), lb = glm::length(b);
            if (la < kDegenerateLength || lb < kDegenerateLength) continue;
            const float angle = std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0f, 1.0f));
            tan[idx[c]] += sdir / ls * angle;
            bit[idx[c]] += tdir / lt * angle;
        }
    }

    uint32_t degenerate = 0;
    for (size_t i = 0; i < n; ++i) {
        Vertex& v = primitive.vertices[i];
        const glm::vec3 nrm = v.normal;
        glm::vec3 t = tan[i] - nrm * glm::dot(nrm, tan[i]);  // Gram-Schmidt against the normal
        const float len = glm::length(t);
        if (!(len > kMinTangentLength) || !std::isfinite(len)) {
            v.tangent = glm::vec4(0.0f);
            ++degenerate;
            continue;
        }
        t /= len;
        const float w = glm::dot(glm::cross(nrm, t), bit[i]) < 0.0f ? -1.0f : 1.0f;
        v.tangent = glm::vec4(t, w);
    }
    return degenerate;
}

void uv_sphere_resolution_for(uint32_t triangles, uint32_t& segments, uint32_t& rings) {
    // Square-ish cells (segments ~ 2 * rings) keep triangles close to equilateral at the equator.
    const double target = std::max<double>(triangles, 8.0);
    uint32_t best_s = 4, best_r = 2;
    double best_err = std::numeric_limits<double>::max();
    const uint32_t r0 = std::max<uint32_t>(2, static_cast<uint32_t>(std::sqrt(target / 4.0)));
    for (uint32_t r = std::max<uint32_t>(2, r0 > 2 ? r0 - 2 : 2); r <= r0 + 2; ++r) {
        const uint32_t s = std::max<uint32_t>(3, static_cast<uint32_t>(std::lround(target / (2.0 * (r - 1)))));
        const double err = std::abs(2.0 * s * (r - 1) - target);
        if (err < best_err) {
            best_err = err;
            best_s = s;
            best_r = r;
        }
    }
    segments = best_s;
    rings = best_r;
}

Primitive make_uv_sphere(float radius, uint32_t segments, uint32_t rings) {
    segments = std::max<uint32_t>(segments, 3);
    rings = std::max<uint32_t>(rings, 2);
    Primitive p;
    p.vertices.reserve(size_t(rings + 1) * (segments + 1));
    for (uint32_t i = 0; i <= rings; ++i) {
        const float theta = glm::pi<float>() * float(i) / float(rings);
        // Exact poles: sin(pi) is not 0 in float, and the collapsed pole triangles are
        // recognised (and dropped) by having exactly coincident corners.
        const float sin_theta = (i == 0 || i == rings) ? 0.0f : std::sin(theta);
        const float cos_theta = i == 0 ? 1.0f : (i == rings ? -1.0f : std::cos(theta));
        for (uint32_t j = 0; j <= segments; ++j) {
            // The seam column is duplicated so u can run 0..1 without wrapping.
            const float phi = glm::two_pi<float>() * float(j) / float(segments);
            Vertex v;
            v.normal = glm::vec3(sin_theta * std::cos(phi), cos_theta, -sin_theta * std::sin(phi));
            v.position = v.normal * radius;
            v.uv0 = v.uv1 = glm::vec2(float(j) / float(segments), float(i) / float(rings));
            p.vertices.push_back(v);
        }
    }
    add_grid_triangles(p, 0, rings, segments);
    finish(p);
    return p;
}

Primitive make_box(glm::vec3 h) {
    struct Face {
        glm::vec3 n, up;
    };
    const Face faces[6] = {{{1, 0, 0}, {0, 1, 0}},  {{-1, 0, 0}, {0, 1, 0}}, {{0, 1, 0}, {0, 0, -1}},
                           {{0, -1, 0}, {0, 0, 1}}, {{0, 0, 1}, {0, 1, 0}},  {{0, 0, -1}, {0, 1, 0}}};
    Primitive p;
    for (const Face& f : faces) {
        const glm::vec3 right = glm::cross(f.up, f.n);
        const uint32_t base = static_cast<uint32_t>(p.vertices.size());
        for (int row = 0; row < 2; ++row) {      // row 0 = top of the face (v = 0)
            for (int col = 0; col < 2; ++col) {  // col 0 = left (u = 0)
                Vertex v;
                v.normal = f.n;
                v.position = (f.n + right * float(col * 2 - 1) + f.up * float(1 - row * 2)) * h;
                v.uv0 = v.uv1 = glm::vec2(float(col), float(row));
                p.vertices.push_back(v);
            }
        }
        add_grid_triangles(p, base, 1, 1);
    }
    finish(p);
    return p;
}

Primitive make_plane(glm::vec2 size, uint32_t subdivisions, float uv_repeat) {
    subdivisions = std::max<uint32_t>(subdivisions, 1);
    Primitive p;
    for (uint32_t i = 0; i <= subdivisions; ++i) {      // along +Z (down the texture)
        for (uint32_t j = 0; j <= subdivisions; ++j) {  // along +X
            const float s = float(j) / float(subdivisions), t = float(i) / float(subdivisions);
            Vertex v;
            v.position = glm::vec3((s - 0.5f) * size.x, 0.0f, (t - 0.5f) * size.y);
            v.normal = glm::vec3(0.0f, 1.0f, 0.0f);
            v.uv0 = v.uv1 = glm::vec2(s, t) * uv_repeat;
            p.vertices.push_back(v);
        }
    }
    add_grid_triangles(p, 0, subdivisions, subdivisions);
    finish(p);
    return p;
}

Primitive make_torus(float major_radius, float minor_radius, uint32_t major_segments, uint32_t minor_segments) {
    major_segments = std::max<uint32_t>(major_segments, 3);
    minor_segments = std::max<uint32_t>(minor_segments, 3);
    Primitive p;
    for (uint32_t i = 0; i <= minor_segments; ++i) {
        const float theta = glm::two_pi<float>() * float(i) / float(minor_segments);
        for (uint32_t j = 0; j <= major_segments; ++j) {
            const float phi = glm::two_pi<float>() * float(j) / float(major_segments);
            const glm::vec3 radial(std::cos(phi), 0.0f, -std::sin(phi));
            Vertex v;
            v.normal = radial * std::cos(theta) - glm::vec3(0.0f, 1.0f, 0.0f) * std::sin(theta);
            v.position = radial * major_radius + v.normal * minor_radius;
            v.uv0 = v.uv1 = glm::vec2(float(j) / float(major_segments), float(i) / float(minor_segments));
            p.vertices.push_back(v);
        }
    }
    add_grid_triangles(p, 0, minor_segments, major_segments);
    finish(p);
    return p;
}

}  // namespace hm::scene
