// The loader's own reader of the "nodes" and "scenes" arrays (scene/src/gltf_nodes.h) against
// tinygltf's: what it takes it must read exactly as tinygltf does (tinygltf is the oracle), and
// what it cannot read that way it must decline (the loader then lets tinygltf read the file).
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "gltf_builder.h"
#include "gltf_nodes.h"
#include "hm/scene/gltf.h"

using namespace hm::scene;
using namespace hm::scene::test;
using gltf_detail::GltfNodes;
using gltf_detail::read_nodes;
using Mode = GltfBuilder::BufferMode;

namespace {

std::string document(const std::string& nodes, const std::string& more = "") {
    return R"({"asset":{"version":"2.0"},"nodes":)" + nodes + more + "}";
}

// tinygltf's nodes and scenes of `json`, as the loader keeps them when read_nodes declines.
GltfNodes tinygltf_nodes(const std::string& json) {
    tinygltf::TinyGLTF parser;
    parser.SetImageLoader(
        [](tinygltf::Image*, int, std::string*, std::string*, int, int, const unsigned char*, int, void*) { return true; }, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    REQUIRE(parser.LoadASCIIFromString(&model, &err, &warn, json.data(), unsigned(json.size()), ""));
    return gltf_detail::nodes_from_tinygltf(model);
}

}  // namespace

TEST_CASE("the node reader reads what it takes exactly as tinygltf does", "[gltf][nodes]") {
    const std::vector<std::string> taken = {
        document(R"([{"mesh":0,"translation":[1.5,-0,2e3]},{}])"),
        // A matrix hides translation, rotation and scale, whatever order they come in.
        document(R"([{"translation":[1,2,3],"matrix":[1,0,0,0,0,1,0,0,0,0,1,0,4,5,6,1],"scale":[2,2,2]},{"matrix":[]}])"),
        document(R"([{"name":")"
                 "h\xC3\xA9llo \xF0\x9F\x98\x80"  // UTF-8 as written
                 R"(","children":[1,2],"camera":0,"skin":-1,"weights":[0.5,0.25,-0.0]},{"name":"a"},{"name":""}])"
                 "\n"),
        // Extensions: non-object values dropped, nulls and empty members dropped, an empty
        // extension kept as an empty object; extras (escapes and all) skipped.
        document(R"([{"extensions":{"KHR_lights_punctual":{"light":0},"EXT_x":5,"EXT_empty":{},)"
                 R"("EXT_nested":{"a":[1,null,{},{"b":null},[]],"c":null,"d":{"e":1.0,"f":true,"g":"s","h":false}}},)"
                 R"("extras":{"x":["\u00e9\ud83d\ude00\n\"",1e-3,null,true]}},{"extensions":5},{"extensions":{}}])"),
        // Numbers: exponents, long integers (through double), negative zero as written.
        document(R"([{"weights":[1e-5,123456789012345678901234,0.1,-0.0,5E+2,-7,0,1.7976931348623157e308]}])"),
        document(" \t\r\n[ { \"mesh\" : 3 , \"children\" : [ ] } ]\t",
                 R"(,"scenes":[{"name":"s","nodes":[0,1]},{"extras":1},{"nodes":[]}],"scene":0)"),
        document("[]", R"(,"scenes":[])"),
        R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}]})",  // no nodes member
    };
    for (const std::string& json : taken) {
        CAPTURE(json);
        const auto read = read_nodes(json);
        REQUIRE(read.has_value());
        CHECK(read->nodes == tinygltf_nodes(json));
    }
    // The arrays' ranges are their brackets.
    const std::string json = document(R"( [{"mesh":0}] )", R"(,"scenes": [{"nodes":[0]}])");
    const auto read = read_nodes(json);
    REQUIRE(read.has_value());
    REQUIRE(read->arrays.size() == 2);
    CHECK(json.substr(read->arrays[0].begin, read->arrays[0].end - read->arrays[0].begin) == R"([{"mesh":0}])");
    CHECK(json.substr(read->arrays[1].begin, read->arrays[1].end - read->arrays[1].begin) == R"([{"nodes":[0]}])");
}

TEST_CASE("the node reader declines what it cannot read as tinygltf does", "[gltf][nodes]") {
    const std::vector<std::string> declined = {
        document(R"([{"name":"a\"b"}])"),       // an escape in a kept string
        document(R"([{"n\u0061me":"x"}])"),     // an escape in a key
        document(R"([{"mesh":1.0}])"),          // tinygltf ignores a float index
        document(R"([{"mesh":1234567890}])"),   // tinygltf truncates 10 digits
        document(R"([{"mesh":0,"mesh":1}])"),   // a repeated member
        document(R"([{"children":[1,2.5]}])"),  // tinygltf keeps the first child
        document(R"([{"rotation":"x","matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]}])"),
        document(R"([{"extensions":{"A":{"x":1},"A":{"y":2}}}])"),
        document(R"([{"extensions":{"A":{"x":1,"x":null}}}])"),
        document(R"([1])"),                                      // tinygltf's "does not contain an JSON object"
        document(R"([{"extras":"\ud800"}])"),                    // a lone surrogate
        document("[{\"extras\":\"\xC0\xAF\"}]"),                 // an overlong UTF-8 sequence
        document("[{\"extras\":\"\x01\"}]"),                     // a control character
        document(R"([{"weights":[1e400]}])"),                    // overflow: tinygltf's parser refuses it
        document(R"([])", R"(,"accessors":[{"max":[1e999]}])"),  // and anywhere else
        document(R"([{"mesh":01}])"),
        document(R"([{}],)"),
        document(R"([])", R"(,"nodes":[])"),
        "\xEF\xBB\xBF" + document("[]"),  // a byte order mark
        document("[]") + "x",
        "[]",
    };
    for (const std::string& json : declined) {
        CAPTURE(json);
        CHECK_FALSE(read_nodes(json).has_value());
    }
}

TEST_CASE("a GLB's nodes read in place keep its chunks aligned", "[gltf][nodes]") {
    // load_gltf edits the file's bytes in place (whole words of the nodes array removed, the
    // rest spaces); load_gltf_from_memory copies them. Names of 0-3 letters give every
    // remainder of the array's length mod 4, and the BIN chunk after it must still be found.
    TempDir dir;
    GltfBuilder b;
    const int pos = b.add(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, Component::Float, "VEC3");
    for (const std::string name : {"", "a", "ab", "abc"}) {
        CAPTURE(name);
        const std::string members = R"("meshes":[{"primitives":[{"attributes":{"POSITION":)" + std::to_string(pos) +
                                    R"(}}]}],"nodes":[{"mesh":0,"name":")" + name +
                                    R"(","translation":[1,2,3]},{"mesh":0,"scale":[2,2,2]}],)"
                                    R"("scenes":[{"nodes":[0,1]}])";
        const std::filesystem::path path = b.write(dir, "n.glb", members, Mode::Glb);
        const std::vector<uint8_t> bytes = read_bytes(path);
        for (const Scene& s : {load_gltf(path), load_gltf_from_memory(bytes, path)}) {
            REQUIRE(s.instances.size() == 2);
            REQUIRE(s.meshes.size() == 1);
            CHECK(s.meshes[0].primitives[0].vertices.size() == 3);
            CHECK(s.meshes[0].primitives[0].vertices[1].position.x == 1.0f);
            CHECK(s.nodes[0].name == name);
            CHECK(s.instances[0].world[3][0] == 1.0f);
            CHECK(s.instances[0].world[3][2] == 3.0f);
            CHECK(s.instances[1].world[1][1] == 2.0f);
        }
    }
}
