# hm_rhi_webgpu: the WebGPU backend on Google's Dawn, loaded at run time from the npm package
# bun-webgpu-linux-x64 (libwebgpu_wrapper.so) with Dawn's webgpu.h from react-native-webgpu;
# scripts/setup.sh fetches both into .webgpu/ (the root CMakeLists finds them).
find_package(SPIRV-Tools-opt REQUIRED CONFIG)
add_library(hm_rhi_webgpu STATIC src/wgpu_api.cpp src/spirv_bridge.cpp src/webgpu_device.cpp src/webgpu_commands.cpp src/raw.cpp
                          src/webgpu_pipeline_cache.cpp)
target_include_directories(hm_rhi_webgpu PUBLIC include PRIVATE ${HM_WEBGPU_INCLUDE_DIR})
target_compile_definitions(hm_rhi_webgpu PRIVATE HM_WEBGPU_LIBRARY="${HM_WEBGPU_LIBRARY}")
target_link_libraries(hm_rhi_webgpu PUBLIC hm_rhi PRIVATE SPIRV-Tools-opt ${CMAKE_DL_LIBS})
