// KHR_draco_mesh_compression: a mesh is encoded with libdraco's encoder at run time, wrapped in
// a GLB, and decoded by load_gltf.
#include <catch2/catch.hpp>

#include "gltf_builder.h"
#include "hm/scene/gltf.h"

using namespace hm::scene;
using namespace hm::scene::test;
using Catch::Matchers::Contains;

TEST_CASE("Draco-compressed primitive decodes", "[gltf][draco]") {
    TempDir dir;
    int pos_id = 0, uv_id = 0;
    const std::vector<uint8_t> encoded = encode_draco_quad(pos_id, uv_id);
    GltfBuilder b;
    const int view = b.add_view(encoded);
    // Draco accessors carry no bufferView: count/type/componentType describe the decoded data.
    b.add_raw_accessor(R"({"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]})");
    b.add_raw_accessor(R"({"componentType":5126,"count":4,"type":"VEC2"})");
    b.add_raw_accessor(R"({"componentType":5125,"count":6,"type":"SCALAR"})");
    const std::string prim = R"({"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2,)"
                             R"("extensions":{"KHR_draco_mesh_compression":{"bufferView":)" +
                             std::to_string(view) + R"(,"attributes":{"POSITION":)" + std::to_string(pos_id) + R"(,"TEXCOORD_0":)" +
                             std::to_string(uv_id) + "}}}}";
    const std::string more = R"("extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"])";
    // Both containers: the .gltf path goes through the JSON fix-up for tinygltf 2.7.0, which
    // otherwise rejects the index accessor without a bufferView.
    const bool glb = GENERATE(true, false);
    const Scene s = load_gltf(b.write(dir, glb ? "draco.glb" : "draco.gltf", single_mesh_members(prim, "Squashed", more),
                                      glb ? GltfBuilder::BufferMode::Glb : GltfBuilder::BufferMode::Embedded));
    const Primitive& p = s.meshes[0].primitives[0];
    // No NORMAL: flat normals un-index the two triangles.
    REQUIRE(p.indices.size() == 6);
    REQUIRE(p.vertices.size() == 6);
    for (const Vertex& v : p.vertices) {
        CHECK(glm::length(v.normal - glm::vec3(0, 0, 1)) < 1e-4f);
        // Each corner's uv still maps to its position: u = x, v = 1 - y.
        CHECK(v.uv0.x == Approx(v.position.x).margin(1e-3));
        CHECK(v.uv0.y == Approx(1.0f - v.position.y).margin(1e-3));
    }
    CHECK(s.bounds_max.x == Approx(1.0f).margin(1e-3));
    CHECK(s.bounds_max.y == Approx(1.0f).margin(1e-3));

    SECTION("corrupt Draco data is a LoadError") {
        std::vector<uint8_t> broken = encoded;
        broken.resize(broken.size() / 2);
        GltfBuilder c;
        const int v2 = c.add_view(broken);
        c.add_raw_accessor(R"({"componentType":5126,"count":4,"type":"VEC3"})");
        c.add_raw_accessor(R"({"componentType":5126,"count":4,"type":"VEC2"})");
        c.add_raw_accessor(R"({"componentType":5125,"count":6,"type":"SCALAR"})");
        const std::string prim2 = R"({"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2,)"
                                  R"("extensions":{"KHR_draco_mesh_compression":{"bufferView":)" +
                                  std::to_string(v2) + R"(,"attributes":{"POSITION":)" + std::to_string(pos_id) + "}}}}";
        const auto path = c.write(dir, "bad_draco.glb", single_mesh_members(prim2, "Squashed", more), GltfBuilder::BufferMode::Glb);
        try {
            load_gltf(path);
            FAIL("no LoadError");
        } catch (const LoadError& e) {
            CHECK_THAT(std::string(e.what()), Contains("bad_draco.glb") && Contains("Draco"));
        }
    }
}
