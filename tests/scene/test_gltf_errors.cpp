// load_gltf on broken assets: every one must throw LoadError naming the file and the problem.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include <sys/stat.h>

#include "gltf_builder.h"
#include "load_error.h"
#include "hm/scene/gltf.h"

using namespace hm::scene;
using namespace hm::scene::test;
using Mode = GltfBuilder::BufferMode;
using Catch::Matchers::Contains;

namespace {

const std::vector<float> kTriPositions = {0, 0, 0, 1, 0, 0, 0, 1, 0};

std::string tri_prim(int pos, const std::string& extra = "") {
    return R"({"attributes":{"POSITION":)" + std::to_string(pos) + "}" + extra + "}";
}

// A valid single-triangle asset with a textured material: the base for single corruptions.
struct TexturedTri {
    GltfBuilder b;
    int pos = b.add(kTriPositions, Component::Float, "VEC3");
    int uv = b.add(std::vector<float>{0, 0, 1, 0, 0, 1}, Component::Float, "VEC2");
    std::string prim() const {
        return R"({"attributes":{"POSITION":)" + std::to_string(pos) + R"(,"TEXCOORD_0":)" + std::to_string(uv) + R"(},"material":0})";
    }
    std::string members(const std::string& image_json) const {
        return single_mesh_members(prim(), "Tri",
                                   R"("materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],)"
                                   R"("textures":[{"source":0}],"images":[)" +
                                       image_json + "]");
    }
};

}  // namespace

TEST_CASE("the glTF file itself is missing", "[gltf][errors]") {
    TempDir dir;
    const std::string msg = load_error(dir / "nothing.gltf");
    CHECK_THAT(msg, Contains("nothing.gltf") && Contains("not found"));
}

TEST_CASE("truncated GLB", "[gltf][errors]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    const std::filesystem::path full = b.write(dir, "whole.glb", single_mesh_members(tri_prim(pos)), Mode::Glb);
    std::vector<uint8_t> bytes = read_bytes(full);
    REQUIRE_NOTHROW(load_gltf(full));
    for (size_t keep : {size_t(3), size_t(16), bytes.size() / 2, bytes.size() - 4}) {
        std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(keep));
        write_bytes(dir / "cut.glb", cut);
        const std::string msg = load_error(dir / "cut.glb");
        CHECK_THAT(msg, Contains("cut.glb"));
        CHECK((msg.find("truncated") != std::string::npos || msg.find("not a GLB") != std::string::npos));
    }
    SECTION("BIN chunk length pointing past the end") {
        // The BIN chunk header sits right after the JSON chunk; inflate its length by 8 bytes,
        // the case tinygltf itself does not catch.
        uint32_t json_len;
        std::memcpy(&json_len, bytes.data() + 12, 4);
        const size_t bin_header = 20 + json_len;
        uint32_t bin_len;
        std::memcpy(&bin_len, bytes.data() + bin_header, 4);
        bin_len += 8;
        std::memcpy(bytes.data() + bin_header, &bin_len, 4);
        write_bytes(dir / "lying.glb", bytes);
        CHECK_THAT(load_error(dir / "lying.glb"), Contains("lying.glb") && Contains("truncated"));
    }
}

TEST_CASE("invalid JSON", "[gltf][errors]") {
    TempDir dir;
    write_text(dir / "broken.gltf", R"({"asset":{"version":"2.0"}, "meshes": [ {"primitives": [}  )");
    CHECK_THAT(load_error(dir / "broken.gltf"), Contains("broken.gltf") && Contains("invalid glTF"));
}

TEST_CASE("accessor reads past its bufferView", "[gltf][errors]") {
    TempDir dir;
    GltfBuilder b;
    const int view = b.add_view(kTriPositions);  // 36 bytes
    const int pos = b.add_accessor(view, Component::Float, 30, "VEC3");
    const std::string msg = load_error(b.write(dir, "overrun.gltf", single_mesh_members(tri_prim(pos), "Cube"), Mode::Embedded));
    CHECK_THAT(msg, Contains("overrun.gltf") && Contains("accessor 0") && Contains("POSITION of mesh 'Cube' primitive 0") &&
                        Contains("reads bytes 0..360 of a 36-byte bufferView"));
}

TEST_CASE("bufferView past the end of its buffer", "[gltf][errors]") {
    TempDir dir;
    GltfBuilder b;
    b.add_view(kTriPositions);
    b.add_raw_view(R"({"buffer":0,"byteOffset":16,"byteLength":400})");
    const int pos = b.add_accessor(1, Component::Float, 3, "VEC3");
    const std::string msg = load_error(b.write(dir, "view.gltf", single_mesh_members(tri_prim(pos)), Mode::Embedded));
    CHECK_THAT(msg, Contains("view.gltf") && Contains("bufferView 1") && Contains("out of range"));
}

TEST_CASE("attribute refers to a missing accessor", "[gltf][errors]") {
    TempDir dir;
    GltfBuilder b;
    b.add(kTriPositions, Component::Float, "VEC3");
    const std::string msg = load_error(b.write(dir, "acc.gltf", single_mesh_members(tri_prim(7)), Mode::Embedded));
    CHECK_THAT(msg, Contains("acc.gltf") && Contains("accessor 7") && Contains("out of range"));
}

TEST_CASE("index value out of range", "[gltf][errors]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    const int idx = b.add(std::vector<uint16_t>{0, 1, 3}, Component::UnsignedShort, "SCALAR");
    const std::string msg =
        load_error(b.write(dir, "idx.gltf", single_mesh_members(tri_prim(pos, R"(,"indices":)" + std::to_string(idx))), Mode::Embedded));
    CHECK_THAT(msg, Contains("idx.gltf") && Contains("index 2 has value 3") && Contains("out of range for 3 vertices"));
}

TEST_CASE("missing external .bin", "[gltf][errors]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    write_text(dir / "nobin.gltf", b.json(single_mesh_members(tri_prim(pos)), Mode::External, "gone.bin"));
    CHECK_THAT(load_error(dir / "nobin.gltf"), Contains("nobin.gltf") && Contains("missing") && Contains("gone.bin"));
}

TEST_CASE("an external uri that names a directory, a pipe or a device is refused", "[gltf][errors]") {
    // The fuzzer's find: a buffer uri "." resolved to the asset's directory, whose tellg() became
    // a 2^63-byte allocation inside tinygltf's reader.
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    SECTION("a directory") {
        std::filesystem::create_directories(dir / "sub");
        write_text(dir / "dir.gltf", b.json(single_mesh_members(tri_prim(pos)), Mode::External, "sub"));
        CHECK_THAT(load_error(dir / "dir.gltf"), Contains("dir.gltf") && Contains("sub") && Contains("is a directory"));
        write_text(dir / "dot.gltf", b.json(single_mesh_members(tri_prim(pos)), Mode::External, "."));
        CHECK_THAT(load_error(dir / "dot.gltf"), Contains("dot.gltf") && Contains("is a directory"));
    }
    SECTION("a FIFO (reading it would block)") {
        REQUIRE(mkfifo((dir / "pipe.bin").c_str(), 0600) == 0);
        write_text(dir / "fifo.gltf", b.json(single_mesh_members(tri_prim(pos)), Mode::External, "pipe.bin"));
        CHECK_THAT(load_error(dir / "fifo.gltf"), Contains("fifo.gltf") && Contains("pipe.bin") && Contains("not a regular file"));
    }
    SECTION("a character device (/dev/zero never ends)") {
        std::string up;
        for (const auto& part : std::filesystem::absolute(dir.path()).relative_path()) {
            (void)part;
            up += "../";
        }
        REQUIRE(std::filesystem::exists(dir / (up + "dev/zero")));
        write_text(dir / "dev.gltf", b.json(single_mesh_members(tri_prim(pos)), Mode::External, up + "dev/zero"));
        CHECK_THAT(load_error(dir / "dev.gltf"), Contains("dev.gltf") && Contains("zero") && Contains("not a regular file"));
    }
}

TEST_CASE("external files count against the memory budget as they are read", "[gltf][errors]") {
    // One 1 MiB file named by three buffers: within a 2 MiB budget the third read is refused.
    TempDir dir;
    write_bytes(dir / "big.bin", std::vector<uint8_t>(1u << 20, 0));
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    write_bytes(dir / "tri.bin", b.bin());
    std::string members = single_mesh_members(tri_prim(pos));
    const std::string json = b.json(members, Mode::External, "tri.bin");
    const std::string extra =
        R"({"byteLength":1048576,"uri":"big.bin"},{"byteLength":1048576,"uri":"big.bin"},{"byteLength":1048576,"uri":"big.bin"},)";
    std::string many = json;
    many.insert(many.find(R"("buffers":[)") + 11, extra);
    write_text(dir / "many.gltf", many);
    try {
        (void)load_gltf(dir / "many.gltf", LoadOptions{.memory_budget = 2u << 20});
        FAIL("the third 1 MiB read was not refused");
    } catch (const LoadError& e) {
        CHECK_THAT(std::string(e.what()), Contains("many.gltf") && Contains("big.bin") && Contains("over the memory budget of 2 MiB"));
    }
    CHECK(load_gltf(dir / "many.gltf", LoadOptions{.memory_budget = 8u << 20}).meshes.size() == 1);
}

TEST_CASE("nodes and their instances count against the memory budget before they are made", "[gltf][errors]") {
    // 20,000 nodes of one triangle: each a Node, an Instance and the renderer's records of it
    // (scene.h render_cost): the nodes alone are over a 4 MiB budget, refused with their count,
    // size and bytes before any is made.
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    write_bytes(dir / "tri.bin", b.bin());
    std::string json = b.json(single_mesh_members(tri_prim(pos)), Mode::External, "tri.bin");
    constexpr int kNodes = 20000;
    std::string nodes = R"("nodes":[)", roots = R"("scenes":[{"nodes":[)";
    for (int i = 0; i < kNodes; ++i) {
        nodes += std::string(i ? "," : "") + R"({"mesh":0,"translation":[)" + std::to_string(i) + ",0,0]}";
        roots += std::string(i ? "," : "") + std::to_string(i);
    }
    json.replace(json.find(R"("nodes":[{"mesh":0}])"), std::string(R"("nodes":[{"mesh":0}])").size(), nodes + "]");
    json.replace(json.find(R"("scenes":[{"nodes":[0]}])"), std::string(R"("scenes":[{"nodes":[0]}])").size(), roots + "]}]");
    write_text(dir / "nodes.gltf", json);
    const uint64_t node_bytes = sizeof(Node) * kNodes;
    REQUIRE(node_bytes > (4u << 20));
    try {
        (void)load_gltf(dir / "nodes.gltf", LoadOptions{.memory_budget = 4u << 20});
        FAIL("20,000 nodes fit a 4 MiB budget");
    } catch (const LoadError& e) {
        CHECK_THAT(std::string(e.what()),
                   Contains("nodes.gltf") && Contains("the file's nodes: 20000 nodes of " + std::to_string(sizeof(Node)) + " bytes") &&
                       Contains("needs " + std::to_string(node_bytes >> 20) + " MiB (" + std::to_string(node_bytes) + " bytes)") &&
                       Contains("over the memory budget of 4 MiB (4194304 bytes"));
    }
    CHECK(load_gltf(dir / "nodes.gltf", LoadOptions{.memory_budget = 64u << 20}).instances.size() == kNodes);
}

TEST_CASE("missing image file", "[gltf][errors]") {
    TempDir dir;
    TexturedTri t;
    const auto path = t.b.write(dir, "noimg.gltf", t.members(R"({"uri":"textures/albedo.png","name":"Albedo"})"), Mode::Embedded);
    CHECK_THAT(load_error(path),
               Contains("noimg.gltf") && Contains("image 'Albedo'") && Contains("missing image file 'textures/albedo.png'"));
}

TEST_CASE("image that fails to decode", "[gltf][errors]") {
    TempDir dir;
    write_text(dir / "garbage.png", "this is not a png at all");
    TexturedTri t;
    const auto path = t.b.write(dir, "badimg.gltf", t.members(R"({"uri":"garbage.png"})"), Mode::Embedded);
    CHECK_THAT(load_error(path),
               Contains("badimg.gltf") && Contains("image 0") && Contains("garbage.png") && Contains("cannot decode image"));
}

TEST_CASE("absurd image size is refused before decoding", "[gltf][errors]") {
    TempDir dir;
    write_bytes(dir / "huge.png", png_header_claiming(100000, 100000));
    TexturedTri t;
    const auto path = t.b.write(dir, "huge.gltf", t.members(R"({"uri":"huge.png"})"), Mode::Embedded);
    CHECK_THAT(load_error(path), Contains("huge.gltf") && Contains("100000x100000") && Contains("too large"));
    SECTION("within the per-side limit but over the byte budget") {
        write_bytes(dir / "wide.png", png_header_claiming(16000, 16000));  // ~1 GB as RGBA8
        const auto path2 = t.b.write(dir, "wide.gltf", t.members(R"({"uri":"wide.png"})"), Mode::Embedded);
        CHECK_THAT(load_error(path2), Contains("wide.gltf") && Contains("MiB") && Contains("too large"));
    }
}

TEST_CASE("unsupported required extension", "[gltf][errors]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    const std::string more = R"("extensionsUsed":["KHR_texture_basisu"],"extensionsRequired":["KHR_texture_basisu"])";
    const auto path = b.write(dir, "ext.gltf", single_mesh_members(tri_prim(pos), "Tri", more), Mode::Embedded);
    CHECK_THAT(load_error(path), Contains("ext.gltf") && Contains("KHR_texture_basisu") && Contains("not supported"));
}

TEST_CASE("NaN and Inf positions", "[gltf][errors]") {
    TempDir dir;
    const float bad =
        GENERATE(std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity());
    GltfBuilder b;
    const int pos = b.add(std::vector<float>{0, 0, 0, 1, bad, 0, 0, 1, 0}, Component::Float, "VEC3");
    const auto path = b.write(dir, "nan.gltf", single_mesh_members(tri_prim(pos), "Spiky"), Mode::Embedded);
    CHECK_THAT(load_error(path),
               Contains("nan.gltf") && Contains("mesh 'Spiky' primitive 0") && Contains("vertex 1") && Contains("NaN or Inf"));
}

TEST_CASE("node cycle", "[gltf][errors]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    const std::string members = R"("meshes":[{"primitives":[)" + tri_prim(pos) +
                                R"(]}],"nodes":[{"children":[1]},{"children":[2],"mesh":0},{"children":[1]}],"scenes":[{"nodes":[0]}])";
    CHECK_THAT(load_error(b.write(dir, "cycle.gltf", members, Mode::Embedded)), Contains("cycle.gltf") && Contains("node"));
    const std::string self = R"("meshes":[{"primitives":[)" + tri_prim(pos) + R"(]}],"nodes":[{"children":[0]}])";
    CHECK_THAT(load_error(b.write(dir, "self.gltf", self, Mode::Embedded)), Contains("self.gltf") && Contains("cycle"));
    const std::string loop = R"("meshes":[{"primitives":[)" + tri_prim(pos) + R"(]}],"nodes":[{"children":[1]},{"children":[0]}])";
    CHECK_THAT(load_error(b.write(dir, "loop.gltf", loop, Mode::Embedded)), Contains("loop.gltf") && Contains("cycle"));
}

TEST_CASE("references out of range", "[gltf][errors]") {
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(kTriPositions, Component::Float, "VEC3");
    SECTION("material") {
        const auto path = b.write(dir, "mat.gltf", single_mesh_members(tri_prim(pos, R"(,"material":4)")), Mode::Embedded);
        CHECK_THAT(load_error(path), Contains("mat.gltf") && Contains("material 4") && Contains("out of range"));
    }
    SECTION("mesh") {
        const std::string members = R"("meshes":[{"primitives":[)" + tri_prim(pos) + R"(]}],"nodes":[{"mesh":3}])";
        CHECK_THAT(load_error(b.write(dir, "mesh.gltf", members, Mode::Embedded)),
                   Contains("mesh.gltf") && Contains("mesh 3") && Contains("out of range"));
    }
    SECTION("texture") {
        const std::string more = R"("materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":2}}}])";
        const auto path = b.write(dir, "tex.gltf", single_mesh_members(tri_prim(pos, R"(,"material":0)"), "Tri", more), Mode::Embedded);
        CHECK_THAT(load_error(path), Contains("tex.gltf") && Contains("texture 2") && Contains("out of range"));
    }
    SECTION("image and sampler") {
        const std::string more = R"("materials":[{"normalTexture":{"index":0}}],"textures":[{"source":5}])";
        const auto path = b.write(dir, "img.gltf", single_mesh_members(tri_prim(pos, R"(,"material":0)"), "Tri", more), Mode::Embedded);
        CHECK_THAT(load_error(path), Contains("img.gltf") && Contains("image 5") && Contains("out of range"));
        write_bytes(dir / "ok.png", tiny_png());
        const std::string more2 =
            R"("materials":[{"normalTexture":{"index":0}}],"textures":[{"source":0,"sampler":9}],"images":[{"uri":"ok.png"}])";
        const auto path2 = b.write(dir, "smp.gltf", single_mesh_members(tri_prim(pos, R"(,"material":0)"), "Tri", more2), Mode::Embedded);
        CHECK_THAT(load_error(path2), Contains("smp.gltf") && Contains("sampler 9") && Contains("out of range"));
    }
}

TEST_CASE("invalid accessor layouts", "[gltf][errors]") {
    TempDir dir;
    GltfBuilder b;
    SECTION("stride smaller than the element") {
        const int view = b.add_view(kTriPositions, 4);
        const int pos = b.add_accessor(view, Component::Float, 3, "VEC3");
        CHECK_THAT(load_error(b.write(dir, "stride.gltf", single_mesh_members(tri_prim(pos)), Mode::Embedded)),
                   Contains("stride.gltf") && Contains("byteStride 4"));
    }
    SECTION("POSITION with the wrong type") {
        const int pos = b.add(kTriPositions, Component::Float, "VEC2");
        CHECK_THAT(load_error(b.write(dir, "type.gltf", single_mesh_members(tri_prim(pos)), Mode::Embedded)),
                   Contains("type.gltf") && Contains("3 are required"));
    }
    SECTION("index count not a multiple of 3") {
        const int pos = b.add(kTriPositions, Component::Float, "VEC3");
        const int idx = b.add(std::vector<uint16_t>{0, 1}, Component::UnsignedShort, "SCALAR");
        CHECK_THAT(load_error(b.write(dir, "count.gltf", single_mesh_members(tri_prim(pos, R"(,"indices":)" + std::to_string(idx))),
                                      Mode::Embedded)),
                   Contains("count.gltf") && Contains("multiple of 3"));
    }
}
