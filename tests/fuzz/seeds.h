// The fuzzer's seed corpus: small valid glTF / GLB assets, generated (nothing binary is
// committed). Each seed exercises a different part of the loader: embedded and GLB buffers,
// data-URI and bufferView images, every index type, strips and fans, sparse and quantized
// accessors, Draco, the node hierarchy, cameras, lights and the material extensions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace hm::fuzz {

struct Seed {
    std::string name;  // file name, .gltf or .glb
    std::vector<uint8_t> bytes;
};

std::vector<Seed> make_seeds();

}  // namespace hm::fuzz
