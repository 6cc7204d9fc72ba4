# hm_scene: the CPU-side scene layer. glTF / image loading and built-in scenes into plain data;
# no GPU code and no RHI dependency (the renderer uploads what this produces).
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED CONFIG)
find_package(tinyexr REQUIRED CONFIG)
find_package(OpenEXR REQUIRED CONFIG)
find_package(draco REQUIRED CONFIG)
# stb ships no CMake package on Debian: the header lives in /usr/include/stb, the compiled
# implementation (stb_image, stb_image_write) in libstb.
find_path(HM_STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
find_library(HM_STB_LIBRARY stb REQUIRED)
# EXT_texture_webp: Debian's libwebp-dev (pkg-config only).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HM_WEBP REQUIRED IMPORTED_TARGET GLOBAL libwebp)
# EXT_ / KHR_meshopt_compression: Debian's libmeshoptimizer-dev (0.18, shared).
find_package(meshoptimizer REQUIRED CONFIG)

add_library(hm_scene STATIC
  src/animation.cpp
  src/builtin_scenes.cpp
  src/file_io.cpp
  src/geometry.cpp
  src/gltf.cpp
  src/gltf_accessor.cpp
  src/gltf_animation.cpp
  src/gltf_json.cpp
  src/gltf_json_patch.cpp
  src/gltf_material.cpp
  src/gltf_mesh.cpp
  src/gltf_meshopt.cpp
  src/gltf_nodes.cpp
  src/image.cpp
  src/scene.cpp
)
target_compile_features(hm_scene PUBLIC cxx_std_20)
target_include_directories(hm_scene
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${HM_STB_INCLUDE_DIR})
# Link order matters: Debian's libdraco bundles its own, incompatible build of tinygltf
# (draco's glTF transcoder) and exports those symbols. Linking libdraco.so would let them
# interpose libtinygltf's and corrupt memory. So draco is linked statically, after TinyGLTF:
# the linker then takes tinygltf from libtinygltf.so and pulls only draco's decoder objects,
# never its tiny_gltf_utils.o. load_gltf also checks at run time where tinygltf resolved.
# Never link draco::draco (shared) into a binary that uses hm_scene.
target_link_libraries(hm_scene
  PUBLIC glm::glm
  PRIVATE TinyGLTF::TinyGLTF OpenEXR::OpenEXR tinyexr::tinyexr draco::draco_static ${HM_STB_LIBRARY} PkgConfig::HM_WEBP meshoptimizer::meshoptimizer ${CMAKE_DL_LIBS})
