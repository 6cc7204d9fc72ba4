// KHR_draco_mesh_compression: a mesh is encoded with libdraco's encoder at run time, wrapped in
// a GLB, and decoded by load_gltf.
#include <catch2/catch.hpp>

#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include "gltf_builder.h"
#include "hm/scene/gltf.h"

using namespace hm::scene;
using namespace hm::scene::test;
using Catch::Matchers::Contains;

namespace {

// A quad (two triangles) with positions and uvs; returns the encoded bytes and attribute ids.
std::vector<uint8_t> encode_quad(int& position_id, int& uv_id) {
    draco::Mesh mesh;
    const float positions[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const float uvs[4][2] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    mesh.set_num_points(4);
    draco::GeometryAttribute pos;
    pos.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, sizeof(float) * 3, 0);
    const int pos_att = mesh.AddAttribute(pos, true, 4);
    draco::GeometryAttribute tex;
    tex.Init(draco::GeometryAttribute::TEX_COORD, nullptr, 2, draco::DT_FLOAT32, false, sizeof(float) * 2, 0);
    const int uv_att = mesh.AddAttribute(tex, true, 4);
    for (uint32_t i = 0; i < 4; ++i) {
        mesh.attribute(pos_att)->SetAttributeValue(draco::AttributeValueIndex(i), positions[i]);
        mesh.attribute(uv_att)->SetAttributeValue(draco::AttributeValueIndex(i), uvs[i]);
    }
    mesh.AddFace({draco::PointIndex(0), draco::PointIndex(1), draco::PointIndex(2)});
    mesh.AddFace({draco::PointIndex(0), draco::PointIndex(2), draco::PointIndex(3)});
    position_id = int(mesh.attribute(pos_att)->unique_id());
    uv_id = int(mesh.attribute(uv_att)->unique_id());

    draco::Encoder encoder;
    encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
    encoder.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, 12);
    draco::EncoderBuffer buffer;
    const draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
    REQUIRE(status.ok());
    return {reinterpret_cast<const uint8_t*>(buffer.data()), reinterpret_cast<const uint8_t*>(buffer.data()) + buffer.size()};
}

}  // namespace

TEST_CASE("Draco-compressed primitive decodes", "[gltf][draco]") {
    TempDir dir;
    int pos_id = 0, uv_id = 0;
    const std::vector<uint8_t> encoded = encode_quad(pos_id, uv_id);
    GltfBuilder b;
    const int view = b.add_view(encoded);
    // Draco accessors carry no bufferView: count/type/componentType describe the decoded data.
    b.add_raw_accessor(R"({"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]})");
    b.add_raw_accessor(R"({"componentType":5126,"count":4,"type":"VEC2"})");
    b.add_raw_accessor(R"({"componentType":5125,"count":6,"type":"SCALAR"})");
    const std::string prim = R"({"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2,)"
                             R"("extensions":{"KHR_draco_mesh_compression":{"bufferView":)" + std::to_string(view) +
                             R"(,"attributes":{"POSITION":)" + std::to_string(pos_id) + R"(,"TEXCOORD_0":)" +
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
                                  R"("extensions":{"KHR_draco_mesh_compression":{"bufferView":)" + std::to_string(v2) +
                                  R"(,"attributes":{"POSITION":)" + std::to_string(pos_id) + "}}}}";
        const auto path = c.write(dir, "bad_draco.glb", single_mesh_members(prim2, "Squashed", more), GltfBuilder::BufferMode::Glb);
        try {
            load_gltf(path);
            FAIL("no LoadError");
        } catch (const LoadError& e) {
            CHECK_THAT(std::string(e.what()), Contains("bad_draco.glb") && Contains("Draco"));
        }
    }
}
