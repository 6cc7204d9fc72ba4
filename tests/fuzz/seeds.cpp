#include "seeds.h"

#include <stdexcept>

#include "gltf_builder.h"

namespace hm::fuzz {
namespace {

using scene::test::Component;
using scene::test::GltfBuilder;
using Mode = GltfBuilder::BufferMode;

const std::vector<float> kQuadPos = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
const std::vector<float> kQuadNrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
const std::vector<float> kQuadUv = {0, 1, 1, 1, 1, 0, 0, 0};
const std::vector<float> kQuadTan = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};

std::string str(int i) { return std::to_string(i); }

std::vector<uint8_t> text_bytes(const std::string& s) { return {s.begin(), s.end()}; }

Seed emit(const GltfBuilder& b, const std::string& name, const std::string& members, Mode mode) {
    if (mode == Mode::Glb) return {name + ".glb", scene::test::make_glb(b.json(members, mode), b.bin())};
    return {name + ".gltf", text_bytes(b.json(members, mode))};
}

// Quad with normals, uvs and indices of the given component type.
std::string indexed_quad(GltfBuilder& b, Component index_type, const std::string& extra = "") {
    const int pos = b.add(kQuadPos, Component::Float, "VEC3");
    const int nrm = b.add(kQuadNrm, Component::Float, "VEC3");
    const int uv = b.add(kQuadUv, Component::Float, "VEC2");
    int idx = -1;
    if (index_type == Component::UnsignedByte)
        idx = b.add(std::vector<uint8_t>{0, 1, 2, 0, 2, 3}, index_type, "SCALAR");
    else if (index_type == Component::UnsignedShort)
        idx = b.add(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, index_type, "SCALAR");
    else
        idx = b.add(std::vector<uint32_t>{0, 1, 2, 0, 2, 3}, index_type, "SCALAR");
    return R"({"attributes":{"POSITION":)" + str(pos) + R"(,"NORMAL":)" + str(nrm) + R"(,"TEXCOORD_0":)" + str(uv) + R"(},"indices":)" +
           str(idx) + extra + "}";
}

const char* kFullMaterial =
    R"("materials":[{"name":"full","pbrMetallicRoughness":{"baseColorFactor":[1,0.5,0.25,1],)"
    R"("baseColorTexture":{"index":0,"extensions":{"KHR_texture_transform":{"offset":[0.5,0],"scale":[2,2],"rotation":0.3}}},)"
    R"("metallicRoughnessTexture":{"index":1},"metallicFactor":0.5,"roughnessFactor":0.7},)"
    R"("normalTexture":{"index":1,"scale":0.8},"occlusionTexture":{"index":1,"strength":0.5},)"
    R"("emissiveTexture":{"index":0},"emissiveFactor":[1,1,1],)"
    R"("extensions":{"KHR_materials_emissive_strength":{"emissiveStrength":3}},)"
    R"("alphaMode":"MASK","alphaCutoff":0.4,"doubleSided":true}],)"
    R"("samplers":[{"magFilter":9728,"minFilter":9987,"wrapS":33648,"wrapT":33071}],)"
    R"("textures":[{"source":0,"sampler":0},{"source":0}],)";

}  // namespace

std::vector<Seed> make_seeds() {
    std::vector<Seed> seeds;
    // 1-3: the same indexed quad with each index type, embedded (data: URI) and GLB.
    for (auto [type, name] : {std::pair{Component::UnsignedByte, "quad_u8"}, std::pair{Component::UnsignedShort, "quad_u16"},
                              std::pair{Component::UnsignedInt, "quad_u32"}}) {
        GltfBuilder b;
        const std::string members = scene::test::single_mesh_members(indexed_quad(b, type));
        seeds.push_back(emit(b, name, members, Mode::Embedded));
        seeds.push_back(emit(b, name, members, Mode::Glb));
    }
    // 4: textured, image as a data: URI PNG, every material slot and extension, tangents.
    {
        GltfBuilder b;
        const int tan = b.add(kQuadTan, Component::Float, "VEC4");
        const std::string prim = indexed_quad(b, Component::UnsignedShort, R"(,"material":0)");
        const std::string with_tan =
            prim.substr(0, prim.find("},\"indices\"")) + R"(,"TANGENT":)" + str(tan) + prim.substr(prim.find("},\"indices\""));
        const std::string images = R"("images":[{"uri":"data:image/png;base64,)" + scene::test::base64(scene::test::tiny_png()) + "\"}]";
        const std::string more =
            std::string(kFullMaterial) + images + R"(,"extensionsUsed":["KHR_texture_transform","KHR_materials_emissive_strength"])";
        seeds.push_back(emit(b, "textured_datauri", scene::test::single_mesh_members(with_tan, "Tex", more), Mode::Embedded));
    }
    // 5: textured GLB, image in a bufferView.
    {
        GltfBuilder b;
        const std::string prim = indexed_quad(b, Component::UnsignedShort, R"(,"material":0)");
        const int img = b.add_view(scene::test::tiny_png());
        const std::string more = std::string(kFullMaterial) + R"("images":[{"bufferView":)" + str(img) + R"(,"mimeType":"image/png"}])";
        seeds.push_back(emit(b, "textured_bufferview", scene::test::single_mesh_members(prim, "Tex", more), Mode::Glb));
    }
    // 6: non-indexed strip and fan (converted to lists), vertex colours (normalized u8), no normals.
    {
        GltfBuilder b;
        const int pos = b.add(kQuadPos, Component::Float, "VEC3");
        const int col = b.add(std::vector<uint8_t>{255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255},
                              Component::UnsignedByte, "VEC4", true);
        const std::string attrs = R"({"attributes":{"POSITION":)" + str(pos) + R"(,"COLOR_0":)" + str(col) + "}";
        const std::string prims = attrs + R"(,"mode":5},)" + attrs + R"(,"mode":6},)" + attrs + R"(,"mode":1})";
        seeds.push_back(emit(b, "strip_fan_lines", scene::test::single_mesh_members(prims, "Strips"), Mode::Embedded));
    }
    // 7: sparse accessor over a zero-initialised base, and KHR_mesh_quantization (i16 positions).
    {
        GltfBuilder b;
        const int pos_view = b.add_view(std::vector<int16_t>{0, 0, 0, 0, 32767, 0, 0, 0, 0, 32767, 0, 0});
        const int pos = b.add_accessor(pos_view, Component::Short, 3, "VEC3", true, 0, R"("min":[0,0,0],"max":[1,1,0])");
        (void)pos;
        const int sp_idx = b.add_view(std::vector<uint16_t>{1, 2});
        const int sp_val = b.add_view(std::vector<float>{1, 0, 0, 0, 1, 0});
        b.add_raw_accessor(R"({"componentType":5126,"count":3,"type":"VEC3","sparse":{"count":2,"indices":{"bufferView":)" + str(sp_idx) +
                           R"(,"componentType":5123},"values":{"bufferView":)" + str(sp_val) + "}}}");
        const std::string prims = R"({"attributes":{"POSITION":0}},{"attributes":{"POSITION":1}})";
        const std::string more = R"("extensionsUsed":["KHR_mesh_quantization"],"extensionsRequired":["KHR_mesh_quantization"])";
        seeds.push_back(emit(b, "sparse_quantized", scene::test::single_mesh_members(prims, "Sparse", more), Mode::Glb));
    }
    // 8: hierarchy (TRS and matrix), two cameras, three KHR_lights_punctual lights.
    {
        GltfBuilder b;
        const std::string prim = indexed_quad(b, Component::UnsignedShort);
        const std::string members =
            R"("meshes":[{"name":"Q","primitives":[)" + prim +
            R"(]}],)"
            R"("nodes":[{"children":[1,2,3],"translation":[1,2,3],"rotation":[0,0.7071068,0,0.7071068],"scale":[2,2,2]},)"
            R"({"mesh":0,"matrix":[1,0,0,0,0,1,0,0,0,0,1,0,5,0,0,1]},)"
            R"({"camera":0,"translation":[0,0,5],"children":[4]},{"camera":1,"extensions":{"KHR_lights_punctual":{"light":0}}},)"
            R"({"extensions":{"KHR_lights_punctual":{"light":1}},"children":[5]},{"mesh":0,"extensions":{"KHR_lights_punctual":{"light":2}}}],)"
            R"("cameras":[{"type":"perspective","perspective":{"yfov":0.8,"znear":0.1,"zfar":100,"aspectRatio":1.5}},)"
            R"({"type":"orthographic","orthographic":{"xmag":2,"ymag":2,"znear":0.1,"zfar":50}}],)"
            R"("extensions":{"KHR_lights_punctual":{"lights":[{"type":"directional","color":[1,0.9,0.8],"intensity":3},)"
            R"({"type":"point","intensity":10,"range":20},{"type":"spot","spot":{"innerConeAngle":0.2,"outerConeAngle":0.6}}]}},)"
            R"("extensionsUsed":["KHR_lights_punctual"],"scenes":[{"name":"S","nodes":[0]}],"scene":0)";
        seeds.push_back(emit(b, "hierarchy_cameras_lights", members, Mode::Embedded));
        seeds.push_back(emit(b, "hierarchy_cameras_lights", members, Mode::Glb));
    }
    // 9-10: Draco-compressed quad, GLB and embedded.
    {
        int pos_id = 0, uv_id = 0;
        const std::vector<uint8_t> encoded = scene::test::encode_draco_quad(pos_id, uv_id);
        GltfBuilder b;
        const int view = b.add_view(encoded);
        b.add_raw_accessor(R"({"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]})");
        b.add_raw_accessor(R"({"componentType":5126,"count":4,"type":"VEC2"})");
        b.add_raw_accessor(R"({"componentType":5125,"count":6,"type":"SCALAR"})");
        const std::string prim = R"({"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2,)"
                                 R"("extensions":{"KHR_draco_mesh_compression":{"bufferView":)" +
                                 str(view) + R"(,"attributes":{"POSITION":)" + str(pos_id) + R"(,"TEXCOORD_0":)" + str(uv_id) + "}}}}";
        const std::string more = R"("extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"])";
        const std::string members = scene::test::single_mesh_members(prim, "Draco", more);
        seeds.push_back(emit(b, "draco", members, Mode::Glb));
        seeds.push_back(emit(b, "draco", members, Mode::Embedded));
    }
    // 11: byteStride interleaving: positions and normals in one strided view.
    {
        GltfBuilder b;
        std::vector<float> interleaved;
        for (int v = 0; v < 4; ++v) {
            for (int k = 0; k < 3; ++k) interleaved.push_back(kQuadPos[size_t(v * 3 + k)]);
            for (int k = 0; k < 3; ++k) interleaved.push_back(kQuadNrm[size_t(v * 3 + k)]);
        }
        const int view = b.add_view(interleaved, 24);
        b.add_accessor(view, Component::Float, 4, "VEC3", false, 0, R"("min":[0,0,0],"max":[1,1,0])");
        b.add_accessor(view, Component::Float, 4, "VEC3", false, 12);
        const int idx = b.add(std::vector<uint16_t>{0, 1, 2, 0, 2, 3}, Component::UnsignedShort, "SCALAR");
        const std::string prim = R"({"attributes":{"POSITION":0,"NORMAL":1},"indices":)" + str(idx) + R"(,"material":0})";
        const std::string more = R"("materials":[{"alphaMode":"BLEND","pbrMetallicRoughness":{"baseColorFactor":[1,1,1,0.5]}}])";
        seeds.push_back(emit(b, "interleaved_blend", scene::test::single_mesh_members(prim, "Inter", more), Mode::Glb));
    }
    return seeds;
}

}  // namespace hm::fuzz
