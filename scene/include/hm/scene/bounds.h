#pragma once
// The box that holds a local box [blo, bhi] once it is transformed by m: the scene's bounds, the
// posed bounds of deformed meshes and the renderer's layout bounds all grow this way.
#include <glm/glm.hpp>

namespace hm::scene {

// Grows [lo, hi] by the eight corners of [blo, bhi] transformed by m.
inline void grow_by_box(const glm::mat4& m, const glm::vec3& blo, const glm::vec3& bhi, glm::vec3& lo, glm::vec3& hi) {
    for (int corner = 0; corner < 8; ++corner) {
        const glm::vec3 local((corner & 1) ? bhi.x : blo.x, (corner & 2) ? bhi.y : blo.y, (corner & 4) ? bhi.z : blo.z);
        const glm::vec3 p = glm::vec3(m * glm::vec4(local, 1.0f));
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
}

}  // namespace hm::scene
