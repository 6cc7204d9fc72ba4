# Fuzzing the scene loader (issue 9). hm_fuzz_seeds / hm_make_seeds: the generated seed corpus
# (any compiler; the regression test also loads every seed). hm_gltf_fuzzer: the libFuzzer
# target, only with clang; scripts/fuzz.sh configures build-fuzz with clang, HM_SANITIZE=ON and
# -fsanitize=fuzzer-no-link (coverage for hm_scene) and runs it for a bounded time.
find_package(TinyGLTF REQUIRED CONFIG)
find_package(draco REQUIRED CONFIG)

add_library(hm_fuzz_seeds STATIC seeds.cpp ${PROJECT_SOURCE_DIR}/tests/scene/gltf_builder.cpp)
target_include_directories(hm_fuzz_seeds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/scene
                           PRIVATE ${HM_STB_INCLUDE_DIR})
# TinyGLTF before the static draco (see scene/CMakeLists.txt).
target_link_libraries(hm_fuzz_seeds PUBLIC hm_test_files TinyGLTF::TinyGLTF ${HM_STB_LIBRARY} draco::draco_static)

add_executable(hm_make_seeds make_seeds.cpp)
target_link_libraries(hm_make_seeds PRIVATE hm_fuzz_seeds TinyGLTF::TinyGLTF ${HM_STB_LIBRARY} draco::draco_static)
# libwebp's encoder writes the WebP image seeds (hm_scene links only its decoder).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HM_WEBP_SEEDS REQUIRED IMPORTED_TARGET libwebp)
target_link_libraries(hm_make_seeds PRIVATE PkgConfig::HM_WEBP_SEEDS)

if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # gltf_mutator.cpp: the structure-aware mutator (edits the parsed JSON, re-serializes it).
  add_executable(hm_gltf_fuzzer gltf_fuzzer.cpp gltf_mutator.cpp)
  target_compile_options(hm_gltf_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(hm_gltf_fuzzer PRIVATE -fsanitize=fuzzer)
  # libstb before the static draco: otherwise stbi_* (hm_scene image.cpp) resolves to the copy in
  # draco's tiny_gltf_utils.o, which drags in draco's incompatible tinygltf.
  target_include_directories(hm_gltf_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/scene/src)  # gltf_json.h
  target_link_libraries(hm_gltf_fuzzer PRIVATE hm_scene TinyGLTF::TinyGLTF ${HM_STB_LIBRARY} draco::draco_static)
endif()

if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # The image decoders and the command-line number parser (issue 18).
  add_executable(hm_image_fuzzer image_fuzzer.cpp)
  target_compile_options(hm_image_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(hm_image_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_libraries(hm_image_fuzzer PRIVATE hm_scene TinyGLTF::TinyGLTF ${HM_STB_LIBRARY} draco::draco_static)
  add_executable(hm_cli_fuzzer cli_fuzzer.cpp)
  target_include_directories(hm_cli_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/frontend/include)
  target_compile_options(hm_cli_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(hm_cli_fuzzer PRIVATE -fsanitize=fuzzer)
endif()
