// Structure-aware mutation for hm_gltf_fuzzer (libFuzzer's LLVMFuzzerCustomMutator): instead of
// flipping bytes, it parses the glTF JSON (with hm_scene's literal-keeping JSON tree) (a .gltf, or the JSON chunk of a GLB), edits the
// document and serializes it again, so every mutant is well-formed JSON that reaches the
// loader's checks rather than tinygltf's parse errors. Edits, one to three per mutant:
//  - a number becomes an interesting value (0, -1, 1, 2^31-1, 2^32, 2^63, 1e30, huge digit
//    strings, near-limits of counts, offsets, strides and indices) or is scaled;
//  - an array element is duplicated, dropped, or moved to another array;
//  - a value is wrapped in several levels of arrays (nesting), or replaced by another value of
//    the document (indices that point elsewhere, node graphs with cycles);
//  - a node gains a child (hierarchy: shared children, cycles, long chains);
//  - an object gains a member taken from the glTF vocabulary (extensions included).
// A GLB is re-framed around the new JSON with its BIN chunk unchanged. One mutant in four is
// left to libFuzzer's byte mutator instead, so the parser's own robustness is still fuzzed.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "gltf_json.h"  // the loader's own JSON tree (scene/src)

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

namespace {

using hm::scene::gltf_detail::Json;
using hm::scene::gltf_detail::parse_json;
using hm::scene::gltf_detail::write_json;

// Every value of the document, for picking one uniformly.
void collect(Json& j, std::vector<Json*>& all) {
    all.push_back(&j);
    for (auto& i : j.items) collect(i, all);
    for (auto& [k, v] : j.members) collect(v, all);
}

const char* const kNumbers[] = {"0",
                                "-1",
                                "1",
                                "2",
                                "3",
                                "4",
                                "255",
                                "256",
                                "65535",
                                "65536",
                                "2147483647",
                                "2147483648",
                                "4294967295",
                                "4294967296",
                                "9223372036854775807",
                                "18446744073709551616",
                                "1e30",
                                "-1e30",
                                "1e400",
                                "0.5",
                                "-0.0",
                                "268435456",
                                "5120",
                                "5121",
                                "5122",
                                "5123",
                                "5125",
                                "5126",
                                "34962",
                                "34963",
                                "9728",
                                "9729",
                                "9986",
                                "9987",
                                "10497",
                                "33071",
                                "33648",
                                "7",
                                "12",
                                "16",
                                "36"};
const char* const kMembers[] = {
    R"("count":1000000000)", R"("byteOffset":4294967295)", R"("byteStride":255)", R"("byteLength":0)", R"("bufferView":0)", R"("buffer":0)",
    R"("children":[0])", R"("mesh":0)", R"("camera":0)", R"("skin":0)", R"("indices":0)", R"("material":0)", R"("mode":0)", R"("mode":1)",
    R"("mode":2)", R"("mode":3)", R"("mode":5)", R"("mode":6)", R"("normalized":true)", R"("type":"MAT4")", R"("componentType":5125)",
    R"("sparse":{"count":1,"indices":{"bufferView":0,"componentType":5125},"values":{"bufferView":0}})", R"("uri":".")",
    R"("uri":"../../../../../../dev/zero")", R"("uri":"data:image/png;base64,iVBORw0KGgo=")",
    R"("extensions":{"KHR_draco_mesh_compression":{"bufferView":0,"attributes":{"POSITION":0}}})",
    R"("extensions":{"KHR_texture_transform":{"scale":[1e30,0],"texCoord":7}})", R"("extensions":{"KHR_lights_punctual":{"light":99}})",
    // Issue 32's extensions, each object with a value past its range.
    R"("extensions":{"KHR_materials_pbrSpecularGlossiness":{"diffuseFactor":[2,-1,0,1],"glossinessFactor":7,"specularGlossinessTexture":{"index":99}}})",
    R"("extensions":{"EXT_mesh_gpu_instancing":{"attributes":{"TRANSLATION":0,"ROTATION":0,"SCALE":99}}})",
    R"("extensions":{"KHR_node_visibility":{"visible":0}})",
    R"("extensions":{"KHR_materials_variants":{"mappings":[{"material":99,"variants":[0,0,7]}]}})",
    R"("extensions":{"KHR_materials_variants":{"variants":[{"name":""},{"name":""}]}})",
    R"("target":{"path":"pointer","extensions":{"KHR_animation_pointer":{"pointer":"/materials/99/pbrMetallicRoughness/baseColorFactor"}}})",
    R"("target":{"path":"pointer","extensions":{"KHR_animation_pointer":{"pointer":"/cameras/0/perspective/~2zfar"}}})",
    R"("extensions":{"KHR_materials_diffuse_transmission":{"diffuseTransmissionFactor":7,"diffuseTransmissionColorFactor":[1,-2],"diffuseTransmissionTexture":{"index":99},"diffuseTransmissionColorTexture":{"index":0,"texCoord":9}}})",
    R"("extensions":{"KHR_materials_volume_scatter":{"multiscatterColorFactor":[2,-1,0],"multiscatterColor":[1,1,1],"scatterAnisotropy":-7,"multiscatterColorTexture":{"index":99}}})",
    R"("extensions":{"KHR_materials_transmission":{"transmissionFactor":1},"KHR_materials_volume":{"thicknessFactor":1e30,"attenuationDistance":0},"KHR_materials_volume_scatter":{"multiscatterColorFactor":[1,1,1],"scatterAnisotropy":1}})",
    R"("extensions":{"KHR_materials_volume_scatter":[1,1,1],"KHR_materials_clearcoat":7})",
    R"("target":{"path":"pointer","extensions":{"KHR_animation_pointer":{"pointer":"/materials/0/extensions/KHR_materials_clearcoat/clearcoatFactor"}}})",
    R"("target":{"path":"pointer","extensions":{"KHR_animation_pointer":{"pointer":"/materials/0/extensions/KHR_materials_volume_scatter/multiscatterColorFactor"}}})",
    R"("target":{"path":"pointer","extensions":{"KHR_animation_pointer":{"pointer":"/nodes/0/extensions/KHR_node_visibility/visible"}}})",
    R"("target":{"path":"pointer","extensions":{"KHR_animation_pointer":{"pointer":"/materials/0/normalTexture/extensions/KHR_texture_transform/rotation"}}})",
    R"("extensions":{"EXT_texture_webp":{"source":99}})", R"("uri":"data:image/webp;base64,UklGRgAAAABXRUJQ")",
    R"("extensions":{"EXT_meshopt_compression":{"buffer":0,"byteLength":4294967295,"byteStride":256,"count":1000000000,"mode":"TRIANGLES","filter":"OCTAHEDRAL"}})",
    R"("extensions":{"KHR_meshopt_compression":{"buffer":0,"byteOffset":3,"byteLength":1,"byteStride":6,"count":2,"mode":"ATTRIBUTES","filter":"COLOR"}})",
    R"("matrix":[0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0])", R"("scale":[0,0,0])", R"("rotation":[0,0,0,0])", R"("alphaMode":"BLEND")",
    R"("alphaCutoff":-1)", R"("extensionsRequired":["KHR_mesh_quantization"])", R"("texCoord":1)", R"("source":0)", R"("sampler":0)"};

void mutate_document(Json& root, std::mt19937& rng) {
    const int edits = 1 + int(rng() % 3);
    for (int e = 0; e < edits; ++e) {
        std::vector<Json*> all;
        collect(root, all);
        Json& v = *all[rng() % all.size()];
        switch (rng() % 7) {
            case 0:  // an interesting number
                if (v.type == Json::Type::Scalar) v.raw = kNumbers[rng() % (sizeof kNumbers / sizeof *kNumbers)];
                break;
            case 1:  // scale a number
                if (v.type == Json::Type::Scalar && !v.raw.empty() && v.raw[0] != 't' && v.raw[0] != 'f' && v.raw[0] != 'n')
                    v.raw = std::to_string((std::strtoull(v.raw.c_str(), nullptr, 10) + 1) * uint64_t(1 + rng() % 1000));  // wraps, defined
                break;
            case 2:  // duplicate or drop an element
                if (v.type == Json::Type::Array && !v.items.empty()) {
                    const size_t i = rng() % v.items.size();
                    if (rng() % 2 && v.items.size() < 4096)
                        v.items.push_back(v.items[i]);
                    else
                        v.items.erase(v.items.begin() + std::ptrdiff_t(i));
                }
                break;
            case 3: {  // nest
                const int levels = 1 + int(rng() % 64);
                Json inner = v;
                for (int l = 0; l < levels; ++l) {
                    Json wrap;
                    wrap.type = Json::Type::Array;
                    wrap.items.push_back(std::move(inner));
                    inner = std::move(wrap);
                }
                v = std::move(inner);
                break;
            }
            case 4: {  // replace by another value of the document (copied)
                const Json other = *all[rng() % all.size()];
                v = other;
                break;
            }
            case 5:  // a child for some node (hierarchy)
                if (v.type == Json::Type::Object) {
                    Json child;
                    child.type = Json::Type::Array;
                    Json index;
                    index.raw = std::to_string(rng() % 8);
                    child.items.push_back(index);
                    v.members.push_back({"\"children\"", child});
                }
                break;
            case 6:  // a member from the vocabulary
                if (v.type == Json::Type::Object) {
                    Json parsed;
                    const std::string text = std::string("{") + kMembers[rng() % (sizeof kMembers / sizeof *kMembers)] + "}";
                    if (parse_json(text, parsed)) v.members.push_back(parsed.members.front());
                }
                break;
        }
    }
}

uint32_t u32(const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

}  // namespace

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned int seed) {
    std::mt19937 rng(seed);
    if (rng() % 4 == 0) return LLVMFuzzerMutate(data, size, max_size);
    const bool glb = size >= 20 && std::memcmp(data, "glTF", 4) == 0;
    size_t json_begin = 0, json_size = size;
    if (glb) {
        json_begin = 20;
        json_size = std::min<size_t>(u32(data + 12), size - 20);
    }
    Json root;
    if (!parse_json(std::string_view(reinterpret_cast<const char*>(data) + json_begin, json_size), root))
        return LLVMFuzzerMutate(data, size, max_size);
    mutate_document(root, rng);
    std::string json;
    write_json(root, json);
    std::vector<uint8_t> out;
    if (glb) {
        while (json.size() % 4) json += ' ';
        const size_t rest_begin = json_begin + json_size;
        out.assign(data, data + 20);
        out.insert(out.end(), json.begin(), json.end());
        out.insert(out.end(), data + rest_begin, data + size);
        const uint32_t total = uint32_t(out.size()), chunk = uint32_t(json.size());
        std::memcpy(out.data() + 8, &total, 4);
        std::memcpy(out.data() + 12, &chunk, 4);
    } else {
        out.assign(json.begin(), json.end());
    }
    if (out.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
    std::memcpy(data, out.data(), out.size());
    return out.size();
}
