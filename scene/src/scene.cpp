// Scene-wide helpers that belong to no loader.
#include "hm/scene/scene.h"

#include <cmath>
#include <limits>

#include "hm/scene/bounds.h"
#include "hm/scene/geometry.h"

namespace hm::scene {

const char* to_string(Topology t) {
    switch (t) {
        case Topology::Triangles: return "triangles";
        case Topology::Lines: return "lines";
        case Topology::Points: return "points";
    }
    return "?";
}

glm::mat3 TextureTransform::matrix() const {
    // Column-major, written exactly as the KHR_texture_transform README's GLSL so the two can be
    // compared by eye: translation * rotation * scale.
    const float c = std::cos(rotation), s = std::sin(rotation);
    const glm::mat3 translation(1, 0, 0, 0, 1, 0, offset.x, offset.y, 1);
    const glm::mat3 rot(c, s, 0, -s, c, 0, 0, 0, 1);
    const glm::mat3 scl(scale.x, 0, 0, 0, scale.y, 0, 0, 0, 1);
    return translation * rot * scl;
}

void compute_bounds(Scene& scene) {
    for (Mesh& mesh : scene.meshes) {
        for (Primitive& p : mesh.primitives) compute_primitive_bounds(p);
    }
    glm::vec3 lo(std::numeric_limits<float>::max());
    glm::vec3 hi(std::numeric_limits<float>::lowest());
    bool any = false;
    for (const Instance& inst : scene.instances) {
        if (inst.mesh < 0 || size_t(inst.mesh) >= scene.meshes.size() || !inst.visible) continue;
        for (const Primitive& p : scene.meshes[size_t(inst.mesh)].primitives) {
            if (p.vertices.empty()) continue;
            grow_by_box(inst.world, p.bounds_min, p.bounds_max, lo, hi);
            any = true;
        }
    }
    scene.bounds_min = any ? lo : glm::vec3(0.0f);
    scene.bounds_max = any ? hi : glm::vec3(0.0f);
}

}  // namespace hm::scene
