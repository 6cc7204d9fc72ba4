// The built-in demo and stress scenes, and the procedural geometry they are made of.
#include <catch2/catch.hpp>

#include <set>

#include "hm/scene/builtin_scenes.h"
#include "hm/scene/geometry.h"

using namespace hm::scene;

namespace {

size_t triangle_count(const Scene& s, int mesh) {
    size_t n = 0;
    for (const Primitive& p : s.meshes[size_t(mesh)].primitives) n += p.indices.size() / 3;
    return n;
}

// Every triangle's geometric normal must agree with its vertex normals (front faces CCW from
// outside) and every index must be in range.
void check_well_formed(const Primitive& p) {
    REQUIRE(p.indices.size() % 3 == 0);
    REQUIRE_FALSE(p.indices.empty());
    size_t disagree = 0;
    for (size_t t = 0; t < p.indices.size(); t += 3) {
        for (int c = 0; c < 3; ++c) REQUIRE(p.indices[t + size_t(c)] < p.vertices.size());
        const Vertex& a = p.vertices[p.indices[t]];
        const Vertex& b = p.vertices[p.indices[t + 1]];
        const Vertex& c = p.vertices[p.indices[t + 2]];
        const glm::vec3 face = glm::cross(b.position - a.position, c.position - a.position);
        if (glm::dot(face, a.normal + b.normal + c.normal) <= 0.0f) ++disagree;
    }
    CHECK(disagree == 0);
    for (const Vertex& v : p.vertices) {
        CHECK(glm::length(v.normal) == Approx(1.0f).margin(1e-4));
        if (v.tangent != glm::vec4(0.0f)) {
            CHECK(std::abs(v.tangent.w) == 1.0f);
            CHECK(std::abs(glm::dot(glm::vec3(v.tangent), v.normal)) < 1e-4f);
        }
    }
}

}  // namespace

TEST_CASE("Vertex layout is the uploaded one", "[scene]") { STATIC_REQUIRE(sizeof(Vertex) == 72); }

TEST_CASE("procedural shapes are well formed", "[geometry]") {
    check_well_formed(make_uv_sphere(1.0f, 16, 8));
    check_well_formed(make_box(glm::vec3(1, 2, 3)));
    check_well_formed(make_plane(glm::vec2(2, 2), 3));
    check_well_formed(make_torus(1.0f, 0.25f, 24, 12));
    const Primitive sphere = make_uv_sphere(2.0f, 16, 8);
    CHECK(sphere.indices.size() / 3 == 2 * 16 * (8 - 1));
    CHECK(sphere.bounds_max.y == Approx(2.0f));
    const Primitive box = make_box(glm::vec3(1, 2, 3));
    CHECK(box.bounds_max == glm::vec3(1, 2, 3));
    for (const Vertex& v : box.vertices) CHECK(v.tangent != glm::vec4(0.0f));  // every face has uv area
}

TEST_CASE("demo scene contents", "[builtin]") {
    const Scene s = make_demo_scene();
    int sphere_materials = 0;
    std::set<float> roughness, metallic;
    int masked = 0;
    for (const Material& m : s.materials) {
        if (m.name.rfind("sphere", 0) == 0) {
            ++sphere_materials;
            roughness.insert(m.roughness);
            metallic.insert(m.metallic);
        }
        if (m.alpha_mode == AlphaMode::Mask) {
            ++masked;
            CHECK(m.double_sided);
            REQUIRE(m.base_color.valid());
            CHECK(s.images[size_t(m.base_color.image)].srgb());
        }
    }
    CHECK(sphere_materials == 25);
    CHECK(roughness.size() == 5);
    CHECK(*roughness.begin() == 0.0f);
    CHECK(*roughness.rbegin() == 1.0f);
    CHECK(metallic.size() == 5);
    CHECK(*metallic.begin() == 0.0f);
    CHECK(*metallic.rbegin() == 1.0f);
    CHECK(masked == 1);
    REQUIRE(s.directional_lights.size() == 1);
    CHECK(s.directional_lights[0].casts_shadows);
    CHECK(s.directional_lights[0].intensity == Approx(3.0f));
    CHECK(s.directional_lights[0].direction.y < -0.5f);
    CHECK(std::abs(s.directional_lights[0].direction.x) > 0.1f);  // tilted
    REQUIRE(s.cameras.size() == 1);
    CHECK(s.cameras[0].perspective);
    CHECK(s.instances.size() == 25 + 3);

    // The normal-mapped object: a linear normal image and non-zero generated tangents.
    const auto torus = std::find_if(s.materials.begin(), s.materials.end(), [](const Material& m) { return m.normal.valid(); });
    REQUIRE(torus != s.materials.end());
    CHECK_FALSE(s.images[size_t(torus->normal.image)].srgb());
    CHECK(s.images[size_t(torus->base_color.image)].srgb());
    for (const Mesh& mesh : s.meshes) {
        for (const Primitive& p : mesh.primitives) {
            check_well_formed(p);
            if (p.material == int(torus - s.materials.begin())) {
                for (const Vertex& v : p.vertices) CHECK(v.tangent != glm::vec4(0.0f));
            }
        }
    }
    for (const Image& img : s.images) CHECK(img.rgba8.size() == size_t(img.width) * img.height * 4);

    // The camera sees the scene centre: it is in front of the camera (camera looks down -Z).
    const glm::vec3 centre = (s.bounds_min + s.bounds_max) * 0.5f;
    const glm::vec3 in_view = glm::vec3(glm::inverse(s.cameras[0].world) * glm::vec4(centre, 1.0f));
    CHECK(in_view.z < 0.0f);
    CHECK(s.bounds_max.x - s.bounds_min.x > 10.0f);
}

TEST_CASE("stress scene triangle and instance counts", "[builtin]") {
    const uint32_t requested = GENERATE(100u, 1000u, 5000u, 20000u, 100000u);
    const Scene s = make_stress_scene(37, requested);
    CHECK(s.instances.size() == 37);
    CHECK(s.materials.size() == 2);
    REQUIRE(s.directional_lights.size() == 1);
    std::set<int> used_meshes;
    for (const Instance& i : s.instances) used_meshes.insert(i.mesh);
    CHECK(used_meshes.size() == 2);
    const double tris = double(triangle_count(s, 0));
    CHECK(std::abs(tris - requested) / requested < 0.10);
    CHECK(triangle_count(s, 1) == triangle_count(s, 0));
}
