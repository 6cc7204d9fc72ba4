# hm_scene_tests: the scene layer's tests. Every input asset is generated at run time.
find_package(Catch2 2 REQUIRED)
find_package(tinyexr REQUIRED CONFIG)
find_package(draco REQUIRED CONFIG)
include(Catch)

add_executable(hm_scene_tests
  gltf_builder.cpp
  test_animation.cpp
  test_animation_pointer.cpp
  test_builtin.cpp
  test_draco.cpp
  test_gltf_errors.cpp
  test_gltf_load.cpp
  test_image.cpp
  test_gltf_load_ext.cpp
  test_gltf_nodes.cpp
  test_material_ext.cpp
)
# stb (image writing), tinyexr (EXR writing) and draco (encoding) are used directly by the
# tests to author inputs; hm_scene itself keeps them private. TinyGLTF must precede the static
# draco here too (see scene/CMakeLists.txt): otherwise draco's bundled tinygltf
# object is pulled in and shadows libtinygltf.
find_package(TinyGLTF REQUIRED CONFIG)
# scene/src: the node reader's test (test_gltf_nodes.cpp) calls it directly.
target_include_directories(hm_scene_tests PRIVATE ${HM_STB_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/scene/src)
target_link_libraries(hm_scene_tests PRIVATE hm_catch_main hm_scene hm_test_files Catch2::Catch2 ${HM_STB_LIBRARY} tinyexr::tinyexr
  TinyGLTF::TinyGLTF draco::draco_static)
# libwebp's encoder authors the EXT_texture_webp inputs (hm_scene links only its decoder).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HM_WEBP_TEST REQUIRED IMPORTED_TARGET libwebp)
target_link_libraries(hm_scene_tests PRIVATE PkgConfig::HM_WEBP_TEST)
# meshoptimizer's encoder authors the EXT_meshopt_compression inputs.
find_package(meshoptimizer REQUIRED CONFIG)
target_link_libraries(hm_scene_tests PRIVATE meshoptimizer::meshoptimizer)
hm_add_catch_tests(hm_scene_tests)
