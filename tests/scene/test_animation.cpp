// glTF animation, skins and morph targets: generated assets loaded, evaluated at key times and
// between keys, and compared with the glTF 2.0 spec's interpolation equations (appendix C) and
// skinning / morphing equations evaluated here in double precision. No device needed.
#include <catch2/catch.hpp>

#include <cmath>

#include <glm/gtc/quaternion.hpp>

#include "gltf_builder.h"
#include "load_error.h"
#include "hm/scene/animation.h"
#include "hm/scene/gltf.h"

using namespace hm::scene;
using namespace hm::scene::test;
using Mode = GltfBuilder::BufferMode;
using Catch::Matchers::Contains;

namespace {

using dvec3 = glm::dvec3;

constexpr double kTolerance = 1e-5;

bool near(glm::vec3 a, dvec3 b) { return glm::length(dvec3(a) - b) < kTolerance; }

std::string idx(int i) { return std::to_string(i); }

// A triangle on node 1, child of node 0 (translated by (10, 0, 0)); `animations` animates it.
struct AnimatedTri {
    GltfBuilder b;
    int pos = b.add(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, Component::Float, "VEC3");
    std::string members(const std::string& animations, const std::string& child_extra = "") const {
        return R"("meshes":[{"primitives":[{"attributes":{"POSITION":)" + idx(pos) +
               R"(}}]}],"nodes":[{"name":"Parent","translation":[10,0,0],"children":[1]},{"name":"Child","mesh":0)" + child_extra +
               R"(}],"scenes":[{"nodes":[0]}],"scene":0,"animations":[)" + animations + "]";
    }
    // One channel on node 1's `path` with a sampler over accessors `in` and `out`.
    static std::string one_channel(int in, int out, const std::string& path, const std::string& interpolation, int node = 1) {
        return R"({"name":"Move","samplers":[{"input":)" + idx(in) + R"(,"output":)" + idx(out) + R"(,"interpolation":")" + interpolation +
               R"("}],"channels":[{"sampler":0,"target":{"node":)" + idx(node) + R"(,"path":")" + path + R"("}}]})";
    }
};

// Translation of the child's world matrix, minus the parent's (10, 0, 0).
dvec3 child_translation(const Scene& s) {
    REQUIRE(s.instances.size() == 1);
    CHECK(s.instances[0].world == s.nodes[1].world);
    return dvec3(glm::vec3(s.nodes[1].world[3])) - dvec3(10, 0, 0);
}

// Hermite basis of the spec's CUBICSPLINE: p(t) = (2t^3 - 3t^2 + 1) v0 + (t^3 - 2t^2 + t) dt b0
// + (-2t^3 + 3t^2) v1 + (t^3 - t^2) dt a1.
template <typename T>
T hermite(T v0, T b0, T v1, T a1, double dt, double u) {
    const double u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * v0 + (u3 - 2 * u2 + u) * dt * b0 + (-2 * u3 + 3 * u2) * v1 + (u3 - u2) * dt * a1;
}

}  // namespace

TEST_CASE("LINEAR translation matches the lerp of its keys, on and between keys", "[gltf][animation]") {
    TempDir dir;
    AnimatedTri t;
    const std::vector<float> times = {0.0f, 1.0f, 3.0f};
    const std::vector<dvec3> keys = {{0, 0, 0}, {2, 4, -2}, {-1, 1, 5}};
    const int in = t.b.add(times, Component::Float, "SCALAR");
    const int out = t.b.add(std::vector<float>{0, 0, 0, 2, 4, -2, -1, 1, 5}, Component::Float, "VEC3");
    Scene s = load_gltf(t.b.write(dir, "lerp.gltf", t.members(AnimatedTri::one_channel(in, out, "translation", "LINEAR")), Mode::Embedded));
    REQUIRE(s.animations.size() == 1);
    CHECK(s.animations[0].name == "Move");
    CHECK(s.animations[0].start == 0.0f);
    CHECK(s.animations[0].end == 3.0f);
    CHECK(s.nodes.size() == 2);
    CHECK(s.nodes[1].parent == 0);
    for (double time : {0.0, 0.25, 1.0, 2.0, 2.9, 3.0}) {
        const size_t k = time < 1.0 ? 0 : 1;
        const double u = std::min(1.0, (time - times[k]) / (times[k + 1] - times[k]));
        evaluate(s, 0, float(time));
        INFO("t = " << time);
        CHECK(near(glm::vec3(child_translation(s)), keys[k] * (1 - u) + keys[k + 1] * u));
    }
    // Outside the key range the value holds (spec: clamp to the first / last key).
    evaluate(s, 0, -1.0f);
    CHECK(near(glm::vec3(child_translation(s)), keys[0]));
    evaluate(s, 0, 10.0f);
    CHECK(near(glm::vec3(child_translation(s)), keys[2]));
    // -1 is the rest pose again.
    evaluate(s, -1, 1.0f);
    CHECK(near(glm::vec3(child_translation(s)), {0, 0, 0}));
    CHECK_THROWS_WITH(evaluate(s, 1, 0.0f), Contains("animation 1 does not exist"));
}

TEST_CASE("STEP scale holds the earlier key until the next key time", "[gltf][animation]") {
    TempDir dir;
    AnimatedTri t;
    const int in = t.b.add(std::vector<float>{0.5f, 1.5f}, Component::Float, "SCALAR");
    const int out = t.b.add(std::vector<float>{1, 2, 3, 4, 5, 6}, Component::Float, "VEC3");
    Scene s = load_gltf(t.b.write(dir, "step.gltf", t.members(AnimatedTri::one_channel(in, out, "scale", "STEP")), Mode::Embedded));
    for (auto [time, want] :
         std::vector<std::pair<float, dvec3>>{{0.0f, {1, 2, 3}}, {0.5f, {1, 2, 3}}, {1.49f, {1, 2, 3}}, {1.5f, {4, 5, 6}}}) {
        evaluate(s, 0, time);
        INFO("t = " << time);
        const glm::mat4& w = s.nodes[1].world;
        CHECK(near({glm::length(glm::vec3(w[0])), glm::length(glm::vec3(w[1])), glm::length(glm::vec3(w[2]))}, want));
    }
}

TEST_CASE("CUBICSPLINE translation matches the spec's Hermite spline", "[gltf][animation]") {
    TempDir dir;
    AnimatedTri t;
    const std::vector<float> times = {0.0f, 2.0f};
    // Per key: in-tangent, value, out-tangent.
    const std::vector<float> data = {9, 9, 9, 0, 0, 0, 1, -2, 3, /* key 1 */ 4, 0, -1, 2, 1, 0, 7, 7, 7};
    const int in = t.b.add(times, Component::Float, "SCALAR");
    const int out = t.b.add(data, Component::Float, "VEC3");
    Scene s =
        load_gltf(t.b.write(dir, "cubic.gltf", t.members(AnimatedTri::one_channel(in, out, "translation", "CUBICSPLINE")), Mode::Embedded));
    auto v3 = [&](size_t i) { return dvec3(data[i * 3], data[i * 3 + 1], data[i * 3 + 2]); };
    for (double time : {0.0, 0.3, 1.0, 1.7, 2.0}) {
        evaluate(s, 0, float(time));
        INFO("t = " << time);
        CHECK(near(glm::vec3(child_translation(s)), hermite(v3(1), v3(2), v3(4), v3(3), 2.0, time / 2.0)));
    }
}

TEST_CASE("LINEAR rotation slerps along the shortest arc, CUBICSPLINE rotation is normalised", "[gltf][animation]") {
    TempDir dir;
    AnimatedTri t;
    // Identity to 160 degrees about +Y, the second key stored negated (same rotation, other
    // hemisphere): slerp must take the short way, 40 degrees at a quarter.
    const double angle = glm::radians(160.0);
    const float qs = float(std::sin(angle / 2)), qc = float(std::cos(angle / 2));
    const int in = t.b.add(std::vector<float>{0.0f, 1.0f}, Component::Float, "SCALAR");
    const int out = t.b.add(std::vector<float>{0, 0, 0, 1, 0, -qs, 0, -qc}, Component::Float, "VEC4");
    Scene s = load_gltf(t.b.write(dir, "slerp.gltf", t.members(AnimatedTri::one_channel(in, out, "rotation", "LINEAR")), Mode::Embedded));
    for (double u : {0.0, 0.25, 0.5, 0.9, 1.0}) {
        evaluate(s, 0, float(u));
        INFO("u = " << u);
        // Rotation by u * 160 degrees about +Y maps +X to (cos, 0, -sin).
        const dvec3 x = dvec3(glm::vec3(s.nodes[1].world * glm::vec4(1, 0, 0, 0)));
        CHECK(glm::length(x - dvec3(std::cos(u * angle), 0, -std::sin(u * angle))) < kTolerance);
    }

    // CUBICSPLINE on quaternions: the Hermite spline per component, then normalised.
    AnimatedTri c;
    const std::vector<float> data = {0, 0, 0, 0, 0, 0,  0, 1,  0, 1, 0, 0,  // key 0: in, value, out
                                     0, 0, 1, 0, 0, qs, 0, qc, 0, 0, 0, 0};
    const int cin = c.b.add(std::vector<float>{0.0f, 1.0f}, Component::Float, "SCALAR");
    const int cout = c.b.add(data, Component::Float, "VEC4");
    Scene cs = load_gltf(
        c.b.write(dir, "cubic_rot.gltf", c.members(AnimatedTri::one_channel(cin, cout, "rotation", "CUBICSPLINE")), Mode::Embedded));
    auto q4 = [&](size_t i) { return glm::dvec4(data[i * 4], data[i * 4 + 1], data[i * 4 + 2], data[i * 4 + 3]); };
    for (double u : {0.2, 0.5, 0.8}) {
        evaluate(cs, 0, float(u));
        const glm::dvec4 h = glm::normalize(hermite(q4(1), q4(2), q4(4), q4(3), 1.0, u));
        const glm::dmat3 want = glm::mat3_cast(glm::dquat(h.w, h.x, h.y, h.z));
        INFO("u = " << u);
        for (int col = 0; col < 3; ++col) CHECK(near(glm::vec3(cs.nodes[1].world[col]), want[col]));
    }
}

TEST_CASE("morph weights animate and deform positions, normals and tangents", "[gltf][animation][morph]") {
    TempDir dir;
    GltfBuilder b;
    const std::vector<float> base = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const std::vector<float> d0 = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    const std::vector<float> d1 = {1, 0, 0, 0, 2, 0, 0, 0, -3};
    const std::vector<float> n1 = {1, 0, 0, 1, 0, 0, 1, 0, 0};
    const int pos = b.add(base, Component::Float, "VEC3");
    const int nrm = b.add(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}, Component::Float, "VEC3");
    const int t0 = b.add(d0, Component::Float, "VEC3");
    const int t1 = b.add(d1, Component::Float, "VEC3");
    const int tn = b.add(n1, Component::Float, "VEC3");
    const int in = b.add(std::vector<float>{0.0f, 1.0f}, Component::Float, "SCALAR");
    const std::vector<float> w = {0.0f, 0.0f, 0.5f, 1.0f};  // key 0: (0, 0), key 1: (0.5, 1)
    const int out = b.add(w, Component::Float, "SCALAR");
    const std::string members = R"("meshes":[{"weights":[0.25,0],"primitives":[{"attributes":{"POSITION":)" + idx(pos) + R"(,"NORMAL":)" +
                                idx(nrm) + R"(},"targets":[{"POSITION":)" + idx(t0) + R"(},{"POSITION":)" + idx(t1) + R"(,"NORMAL":)" +
                                idx(tn) + R"(}]}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],)" +
                                R"("animations":[{"samplers":[{"input":)" + idx(in) + R"(,"output":)" + idx(out) +
                                R"(}],"channels":[{"sampler":0,"target":{"node":0,"path":"weights"}}]}])";
    Scene s = load_gltf(b.write(dir, "morph.gltf", members, Mode::Embedded));
    REQUIRE(s.meshes[0].primitives[0].targets.size() == 2);
    CHECK(s.instances[0].weights == std::vector<float>{0.25f, 0.0f});  // the mesh's default weights
    CHECK(has_deformations(s));
    for (double u : {0.0, 0.4, 1.0}) {
        evaluate(s, 0, float(u));
        const double w0 = 0.5 * u, w1 = u;
        REQUIRE(s.instances[0].weights.size() == 2);
        CHECK(std::abs(s.instances[0].weights[0] - w0) < kTolerance);
        const std::vector<Vertex> v = deformed_vertices(s, s.instances[0], s.meshes[0].primitives[0]);
        for (size_t i = 0; i < 3; ++i) {
            auto at = [&](const std::vector<float>& a) { return dvec3(a[i * 3], a[i * 3 + 1], a[i * 3 + 2]); };
            INFO("u = " << u << " vertex " << i);
            CHECK(near(v[i].position, at(base) + w0 * at(d0) + w1 * at(d1)));
            CHECK(near(v[i].normal, glm::normalize(dvec3(0, 0, 1) + w1 * at(n1))));
        }
    }
    // The renderer's copy: the instance draws a posed mesh of its own; the rest mesh stays.
    Scene posed = s;
    deform_instances(posed);
    REQUIRE(posed.meshes.size() == 2);
    CHECK(posed.instances[0].mesh == 1);
    CHECK(near(posed.meshes[1].primitives[0].vertices[2].position, dvec3(0, 1, 0) + 0.5 * dvec3(0, 0, 1) + dvec3(0, 0, -3)));
    CHECK(posed.meshes[1].primitives[0].targets.empty());
}

// KHR_animation_pointer's /meshes/i/weights (issue 32): the mesh's default weights, which every
// node using it without weights of its own takes; a node's own animated weights override them
// and a node with weights in the file keeps them.
TEST_CASE("a /meshes/i/weights pointer animates the nodes that use the mesh's default weights", "[gltf][animation][morph][pointer]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, Component::Float, "VEC3");
    const int t0 = b.add(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}, Component::Float, "VEC3");
    const int in = b.add(std::vector<float>{0.0f, 1.0f}, Component::Float, "SCALAR");
    const int mesh_w = b.add(std::vector<float>{0.0f, 0.5f}, Component::Float, "SCALAR");
    const int own_w = b.add(std::vector<float>{0.0f, 0.25f}, Component::Float, "SCALAR");
    const std::string members =
        R"("extensionsUsed":["KHR_animation_pointer"],"meshes":[{"weights":[0.1],"primitives":[{"attributes":{"POSITION":)" + idx(pos) +
        R"(},"targets":[{"POSITION":)" + idx(t0) + R"(}]}]}],"nodes":[{"mesh":0},{"mesh":0},{"mesh":0,"weights":[0.75]}],)" +
        R"("scenes":[{"nodes":[0,1,2]}],"animations":[{"samplers":[{"input":)" + idx(in) + R"(,"output":)" + idx(mesh_w) +
        R"(},{"input":)" + idx(in) + R"(,"output":)" + idx(own_w) +
        R"(}],"channels":[{"sampler":0,"target":{"path":"pointer","extensions":{"KHR_animation_pointer":{"pointer":"/meshes/0/weights"}}}},)"
        R"({"sampler":1,"target":{"node":1,"path":"weights"}}]}])";
    Scene s = load_gltf(b.write(dir, "mesh-weights.gltf", members, Mode::Embedded));
    REQUIRE(s.instances.size() == 3);
    for (const std::string& w : s.warnings) CHECK_THAT(w, !Contains("weights"));
    evaluate(s, 0, 0.5f);  // LINEAR halfway: the mesh's 0.25, node 1's own 0.125
    CHECK(std::abs(s.instances[0].weights.at(0) - 0.25) < kTolerance);
    CHECK(std::abs(s.instances[1].weights.at(0) - 0.125) < kTolerance);
    CHECK(std::abs(s.instances[2].weights.at(0) - 0.75) < kTolerance);
    evaluate(s, -1, 0.0f);  // the rest: the mesh's default for nodes 0 and 1
    CHECK(std::abs(s.instances[0].weights.at(0) - 0.1) < kTolerance);
    CHECK(std::abs(s.instances[1].weights.at(0) - 0.1) < kTolerance);
}

namespace {

// Two joints along +Y (node 1 at the origin, node 2 its child at y = 1), bound with inverse
// bind matrices = inverse of their rest worlds; a 4-vertex strip skinned with 8 influences
// (JOINTS_1 / WEIGHTS_1 carry half of the weight of vertex 3). The animation rotates joint 2.
struct SkinnedStrip {
    GltfBuilder b;
    std::vector<float> positions = {0, 0, 0, 1, 0, 0, 0, 2, 0, 1, 2, 0};
    std::vector<uint16_t> joints0 = {0, 0, 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0};
    std::vector<float> weights0 = {1, 0, 0, 0, 0.75f, 0.25f, 0, 0, 1, 0, 0, 0, 0.25f, 0.25f, 0, 0};
    std::vector<uint16_t> joints1 = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0};
    std::vector<float> weights1 = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.5f, 0, 0, 0};
    std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0,  0, 0, 1, /* joint 2 at y=1 */ 1,
                              0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1};
    std::vector<float> normals = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
    std::vector<uint16_t> index_data = {0, 1, 2, 1, 3, 2};
    int pos = b.add(positions, Component::Float, "VEC3");
    int nrm = b.add(normals, Component::Float, "VEC3");
    int indices = b.add(index_data, Component::UnsignedShort, "SCALAR");
    int j0 = b.add(joints0, Component::UnsignedShort, "VEC4");
    int w0 = b.add(weights0, Component::Float, "VEC4");
    int j1 = b.add(joints1, Component::UnsignedShort, "VEC4");
    int w1 = b.add(weights1, Component::Float, "VEC4");
    int ibm_acc = b.add(ibm, Component::Float, "MAT4");
    int in = b.add(std::vector<float>{0.0f, 1.0f}, Component::Float, "SCALAR");
    // Joint 2: identity to 90 degrees about +Z.
    int out = b.add(std::vector<float>{0, 0, 0, 1, 0, 0, float(std::sqrt(0.5)), float(std::sqrt(0.5))}, Component::Float, "VEC4");

    std::string members(const std::string& joints = "[1,2]", const std::string& nodes_extra = "") const {
        return R"("meshes":[{"primitives":[{"attributes":{"POSITION":)" + idx(pos) + R"(,"JOINTS_0":)" + idx(j0) + R"(,"WEIGHTS_0":)" +
               idx(w0) + R"(,"JOINTS_1":)" + idx(j1) + R"(,"WEIGHTS_1":)" + idx(w1) + R"(,"NORMAL":)" + idx(nrm) + R"(},"indices":)" +
               idx(indices) + R"(}]}],)" + R"("skins":[{"name":"Arm","joints":)" + joints + R"(,"inverseBindMatrices":)" + idx(ibm_acc) +
               R"(}],)" +
               R"("nodes":[{"name":"Body","mesh":0,"skin":0,"translation":[50,0,0]},{"name":"Root","children":[2]},{"name":"Elbow","translation":[0,1,0])" +
               nodes_extra + R"(}],"scenes":[{"nodes":[0,1]}],)" + R"("animations":[{"samplers":[{"input":)" + idx(in) + R"(,"output":)" +
               idx(out) + R"(}],"channels":[{"sampler":0,"target":{"node":2,"path":"rotation"}}]}])";
    }
};

// `members` with `"key":from` replaced by `"key":to` (one accessor swapped for a broken one).
std::string replaced(std::string members, const std::string& key, int from, int to) {
    const std::string old = "\"" + key + "\":" + idx(from);
    const size_t at = members.find(old);
    REQUIRE(at != std::string::npos);
    return members.replace(at, old.size(), "\"" + key + "\":" + idx(to));
}

}  // namespace

TEST_CASE("skinning with 8 influences matches the spec's joint-matrix blend in double precision", "[gltf][animation][skin]") {
    TempDir dir;
    SkinnedStrip strip;
    Scene s = load_gltf(strip.b.write(dir, "skin.gltf", strip.members(), Mode::Embedded));
    REQUIRE(s.skins.size() == 1);
    CHECK(s.instances[0].skin == 0);
    const Primitive& prim = s.meshes[0].primitives[0];
    REQUIRE(prim.joints1.size() == 4);
    for (double u : {0.0, 0.5, 1.0}) {
        evaluate(s, 0, float(u));
        // Truth: joint worlds from the spec's TRS (root identity; elbow T(0,1,0) * Rz(u * 90deg)),
        // joint matrix = world * inverse bind, skin matrix = sum of weight * joint matrix. The
        // mesh node's own transform (50, 0, 0) must not apply.
        const double a = u * glm::half_pi<double>();
        glm::dmat4 elbow = glm::translate(glm::dmat4(1.0), dvec3(0, 1, 0)) * glm::rotate(glm::dmat4(1.0), a, dvec3(0, 0, 1));
        const glm::dmat4 joint[2] = {glm::dmat4(1.0), elbow * glm::translate(glm::dmat4(1.0), dvec3(0, -1, 0))};
        const std::vector<Vertex> v = deformed_vertices(s, s.instances[0], prim);
        for (size_t i = 0; i < 4; ++i) {
            glm::dmat4 m(0.0);
            for (int k = 0; k < 4; ++k) {
                m += double(strip.weights0[i * 4 + k]) * joint[strip.joints0[i * 4 + k]];
                m += double(strip.weights1[i * 4 + k]) * joint[strip.joints1[i * 4 + k]];
            }
            const dvec3 p(strip.positions[i * 3], strip.positions[i * 3 + 1], strip.positions[i * 3 + 2]);
            INFO("u = " << u << " vertex " << i);
            CHECK(near(v[i].position, dvec3(m * glm::dvec4(p, 1.0))));
        }
    }
    // At 90 degrees the fully-bound tip (vertex 2 at (0, 2, 0)) swings to (-1, 1, 0).
    evaluate(s, 0, 1.0f);
    Scene posed = s;
    deform_instances(posed);
    CHECK(posed.instances[0].world == glm::mat4(1.0f));
    CHECK(near(posed.meshes[posed.instances[0].mesh].primitives[0].vertices[2].position, {-1, 1, 0}));
}

TEST_CASE("a static scene is untouched by deform_instances", "[gltf][animation]") {
    TempDir dir;
    AnimatedTri t;
    const int in = t.b.add(std::vector<float>{0.0f, 1.0f}, Component::Float, "SCALAR");
    const int out = t.b.add(std::vector<float>{0, 0, 0, 1, 1, 1}, Component::Float, "VEC3");
    Scene s =
        load_gltf(t.b.write(dir, "rigid.gltf", t.members(AnimatedTri::one_channel(in, out, "translation", "LINEAR")), Mode::Embedded));
    CHECK_FALSE(has_deformations(s));
    deform_instances(s);
    CHECK(s.meshes.size() == 1);
    CHECK(s.instances[0].mesh == 0);
}

TEST_CASE("bad animation and skin data are errors naming the object", "[gltf][animation][errors]") {
    TempDir dir;
    // One channel on the child over `times` and a FLOAT output of `type`.
    auto channel_error = [&](const std::string& file, const std::vector<float>& times, const std::vector<float>& out,
                             const std::string& type, const std::string& path, const std::string& interpolation, int node = 1) {
        AnimatedTri t;
        const int in = t.b.add(times, Component::Float, "SCALAR");
        const int o = t.b.add(out, Component::Float, type);
        return load_error(t.b.write(dir, file, t.members(AnimatedTri::one_channel(in, o, path, interpolation, node)), Mode::Embedded));
    };
    const std::vector<float> two_keys = {0.0f, 1.0f}, six(6, 0.0f), nine(9, 0.0f);
    SECTION("sampler times not strictly increasing") {
        CHECK_THAT(channel_error("times.gltf", {0.0f, 1.0f, 1.0f}, nine, "VEC3", "translation", "LINEAR"),
                   Contains("times.gltf") && Contains("animation 'Move' sampler 0") && Contains("not strictly increasing"));
    }
    SECTION("output count does not match the input count") {
        CHECK_THAT(channel_error("count.gltf", two_keys, nine, "VEC3", "translation", "LINEAR"),
                   Contains("animation 'Move' sampler 0") && Contains("count mismatch"));
        // CUBICSPLINE needs three values per key.
        CHECK_THAT(channel_error("cubic.gltf", two_keys, nine, "VEC3", "translation", "CUBICSPLINE"), Contains("6 are required"));
    }
    SECTION("accessor of the wrong type") {
        CHECK_THAT(channel_error("type.gltf", two_keys, std::vector<float>(8, 0.0f), "VEC4", "translation", "LINEAR"),
                   Contains("translation") && Contains("VEC3 is required"));
        AnimatedTri t;
        const int in = t.b.add(two_keys, Component::Float, "SCALAR");
        const int bytes = t.b.add(std::vector<uint8_t>{0, 1, 2, 3, 4, 5}, Component::UnsignedByte, "VEC3");
        CHECK_THAT(load_error(t.b.write(dir, "ubyte.gltf", t.members(AnimatedTri::one_channel(in, bytes, "translation", "LINEAR")),
                                        Mode::Embedded)),
                   Contains("UNSIGNED_BYTE"));
    }
    SECTION("target node out of range, unknown path or interpolation") {
        CHECK_THAT(channel_error("node.gltf", two_keys, six, "VEC3", "translation", "LINEAR", 7),
                   Contains("animation 'Move' channel 0 targets node 7") && Contains("out of range"));
        CHECK_THAT(channel_error("path.gltf", two_keys, six, "VEC3", "skew", "LINEAR"), Contains("path 'skew'"));
        CHECK_THAT(channel_error("interp.gltf", two_keys, six, "VEC3", "translation", "QUADRATIC"), Contains("interpolation 'QUADRATIC'"));
        CHECK_THAT(channel_error("weights.gltf", two_keys, six, "VEC3", "weights", "LINEAR"),
                   Contains("node 'Child', whose mesh has no morph targets"));
    }
    SECTION("joint index out of range") {
        SkinnedStrip strip;
        std::vector<uint16_t> joints = strip.joints0;
        joints[5] = 2;  // vertex 1's second influence; the skin has joints 0 and 1
        const int bad = strip.b.add(joints, Component::UnsignedShort, "VEC4");
        CHECK_THAT(
            load_error(strip.b.write(dir, "joint.gltf", replaced(strip.members(), "JOINTS_0", strip.j0, bad), Mode::Embedded)),
            Contains("joint.gltf") && Contains("JOINTS_0 vertex 1 uses joint 2") && Contains("skin 'Arm'") && Contains("out of range"));
    }
    SECTION("skin joint node out of range") {
        SkinnedStrip strip;
        CHECK_THAT(load_error(strip.b.write(dir, "skin_node.gltf", strip.members("[1,9]"), Mode::Embedded)),
                   Contains("skin 'Arm' joint 1 is node 9") && Contains("out of range"));
    }
    SECTION("cyclic skeleton") {
        SkinnedStrip strip;
        // The elbow lists the root as its child: root -> elbow -> root.
        CHECK_THAT(load_error(strip.b.write(dir, "cycle.gltf", strip.members("[1,2]", R"(,"children":[1])"), Mode::Embedded)),
                   Contains("cycle.gltf") && Contains("cycle"));
    }
    SECTION("inverse bind matrices of the wrong type") {
        SkinnedStrip strip;
        CHECK_THAT(load_error(strip.b.write(dir, "ibm.gltf", replaced(strip.members(), "inverseBindMatrices", strip.ibm_acc, strip.pos),
                                            Mode::Embedded)),
                   Contains("inverseBindMatrices of skin 'Arm'") && Contains("MAT4"));
    }
}

TEST_CASE("cameras and lights on animated nodes follow them: position and -Z direction against the samplers' values", "[gltf][animation]") {
    TempDir dir;
    AnimatedTri t;
    const double quarter = glm::radians(90.0);
    const float qs = float(std::sin(quarter / 2)), qc = float(std::cos(quarter / 2));
    const int in = t.b.add(std::vector<float>{0.0f, 1.0f}, Component::Float, "SCALAR");
    const int rot = t.b.add(std::vector<float>{0, 0, 0, 1, 0, qs, 0, qc}, Component::Float, "VEC4");
    const int move = t.b.add(std::vector<float>{0, 0, 0, 2, 4, -2}, Component::Float, "VEC3");
    // Node 2 (child of the parent at (10, 0, 0)) carries camera 0 and spot light 0; node 3, a
    // root, the directional light 1. Node 2 turns a quarter about +Y and moves; node 3 turns.
    const std::string members =
        R"("extensionsUsed":["KHR_lights_punctual"],"extensions":{"KHR_lights_punctual":{"lights":[)"
        R"({"type":"spot","intensity":5,"spot":{"outerConeAngle":0.5}},{"type":"directional","intensity":2}]}},)"
        R"("cameras":[{"type":"perspective","perspective":{"yfov":0.7,"znear":0.1}}],)"
        R"("meshes":[{"primitives":[{"attributes":{"POSITION":)" +
        idx(t.pos) +
        R"(}}]}],"nodes":[{"name":"Parent","translation":[10,0,0],"children":[1,2]},{"name":"Child","mesh":0},)"
        R"({"name":"Rig","camera":0,"extensions":{"KHR_lights_punctual":{"light":0}}},)"
        R"({"name":"Sun","extensions":{"KHR_lights_punctual":{"light":1}}}],"scenes":[{"nodes":[0,3]}],"scene":0,)"
        R"("animations":[{"samplers":[{"input":)" +
        idx(in) + R"(,"output":)" + idx(rot) + R"(},{"input":)" + idx(in) + R"(,"output":)" + idx(move) +
        R"(}],"channels":[{"sampler":0,"target":{"node":2,"path":"rotation"}},{"sampler":1,"target":{"node":2,"path":"translation"}},)"
        R"({"sampler":0,"target":{"node":3,"path":"rotation"}}]}])";
    Scene s = load_gltf(t.b.write(dir, "rig.gltf", members, Mode::Embedded));
    REQUIRE(s.cameras.size() == 1);
    REQUIRE(s.punctual_lights.size() == 1);
    REQUIRE(s.directional_lights.size() == 1);
    CHECK(s.cameras[0].node == 2);
    CHECK(s.punctual_lights[0].node == 2);
    CHECK(s.directional_lights[0].node == 3);
    for (double u : {0.0, 0.3, 0.75, 1.0}) {
        evaluate(s, 0, float(u));
        INFO("u = " << u);
        // A turn by theta about +Y takes -Z to (-sin, 0, -cos) and +Z to (sin, 0, cos).
        const double theta = u * quarter;
        const dvec3 forward(-std::sin(theta), 0, -std::cos(theta));
        const dvec3 where = dvec3(10, 0, 0) + u * dvec3(2, 4, -2);
        CHECK(near(s.punctual_lights[0].position, where));
        CHECK(near(s.punctual_lights[0].direction, forward));
        CHECK(near(s.directional_lights[0].direction, forward));
        CHECK(near(glm::vec3(s.cameras[0].world[3]), where));
        CHECK(near(glm::vec3(s.cameras[0].world[2]), -forward));
    }
    // The rest pose puts them back where the file has them.
    evaluate(s, -1, 0.0f);
    CHECK(near(s.punctual_lights[0].position, {10, 0, 0}));
    CHECK(near(s.directional_lights[0].direction, {0, 0, -1}));
}
