// load_gltf's error message, for the tests of broken assets.
#pragma once

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "hm/scene/gltf.h"

namespace hm::scene::test {

// Runs load_gltf and returns the LoadError message; fails the test if nothing (or something
// else) is thrown.
inline std::string load_error(const std::filesystem::path& path) {
    try {
        load_gltf(path);
    } catch (const LoadError& e) {
        return e.what();
    }
    FAIL("load_gltf(" << path << ") did not throw LoadError");
    return {};
}

}  // namespace hm::scene::test
