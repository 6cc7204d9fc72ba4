// Writes the fuzzer's seed corpus (seeds.cpp) into the directory given as argv[1].
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "seeds.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s <output-dir>\n", argv[0]);
        return 2;
    }
    std::filesystem::create_directories(argv[1]);
    for (const auto& s : hm::fuzz::make_seeds()) {
        std::ofstream(std::filesystem::path(argv[1]) / s.name, std::ios::binary)
            .write(reinterpret_cast<const char*>(s.bytes.data()), std::streamsize(s.bytes.size()));
    }
    std::printf("%zu seeds written to %s\n", hm::fuzz::make_seeds().size(), argv[1]);
    return 0;
}
