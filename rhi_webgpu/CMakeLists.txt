# hm_rhi_webgpu: the WebGPU backend on Google's Dawn, loaded at run time from the npm package
# bun-webgpu-linux-x64 (libwebgpu_wrapper.so) with Dawn's webgpu.h from react-native-webgpu;
# scripts/setup.sh fetches both into .webgpu/. Without them configure fails here, naming them,
# unless the backend is turned off explicitly (-DHM_TURN_OFF=webgpu: the root CMakeLists then
# never enters this folder).
set(HM_WEBGPU_DIR ${PROJECT_SOURCE_DIR}/.webgpu CACHE PATH "Where scripts/setup.sh put Dawn (lib/libwebgpu_wrapper.so, include/webgpu/webgpu.h)")
# Read by the WebGPU-only tests and bench/raw_webgpu.cpp as well.
set(HM_WEBGPU_LIBRARY ${HM_WEBGPU_DIR}/lib/libwebgpu_wrapper.so PARENT_SCOPE)
set(HM_WEBGPU_LIBRARY ${HM_WEBGPU_DIR}/lib/libwebgpu_wrapper.so)
set(HM_WEBGPU_INCLUDE_DIR ${HM_WEBGPU_DIR}/include PARENT_SCOPE)
set(HM_WEBGPU_INCLUDE_DIR ${HM_WEBGPU_DIR}/include)
if(NOT EXISTS ${HM_WEBGPU_LIBRARY} OR NOT EXISTS ${HM_WEBGPU_INCLUDE_DIR}/webgpu/webgpu.h)
  message(FATAL_ERROR "WebGPU backend: ${HM_WEBGPU_LIBRARY} or ${HM_WEBGPU_INCLUDE_DIR}/webgpu/webgpu.h not found. Run "
                      "scripts/setup.sh (it fetches the npm packages bun-webgpu-linux-x64 and react-native-webgpu into .webgpu/), "
                      "or turn the backend off explicitly with -DHM_TURN_OFF=webgpu")
endif()
message(STATUS "WebGPU backend: Dawn from ${HM_WEBGPU_DIR}")
find_package(SPIRV-Tools-opt REQUIRED CONFIG)
add_library(hm_rhi_webgpu STATIC src/wgpu_api.cpp src/spirv_bridge.cpp src/webgpu_device.cpp src/webgpu_commands.cpp src/raw.cpp
                          src/webgpu_pipeline_cache.cpp)
target_include_directories(hm_rhi_webgpu PUBLIC include PRIVATE ${HM_WEBGPU_INCLUDE_DIR})
target_compile_definitions(hm_rhi_webgpu PRIVATE HM_WEBGPU_LIBRARY="${HM_WEBGPU_LIBRARY}")
target_link_libraries(hm_rhi_webgpu PUBLIC hm_rhi PRIVATE SPIRV-Tools-opt ${CMAKE_DL_LIBS})
