# The WebGPU backend's own tests (tests/CMakeLists.txt includes this file; issue 30): the backend
# against the library it loads (functions, enum values), and a missing or foreign library refused
# by name. Each case in its own process (the library is loaded once per process).
add_executable(hm_webgpu_library_tests ${PROJECT_SOURCE_DIR}/rhi_webgpu/tests/webgpu_library_test.cpp)
target_link_libraries(hm_webgpu_library_tests PRIVATE hm_test_support hm_rhi_webgpu SPIRV-Tools-opt)
target_compile_definitions(hm_webgpu_library_tests PRIVATE HM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(hm_webgpu_library_tests PRIVATE ${PROJECT_SOURCE_DIR}/rhi_webgpu/src ${HM_WEBGPU_INCLUDE_DIR})
hm_backend_env(webgpu hm_webgpu_env)
set(hm_webgpu_out "HM_TEST_OUTPUT=${CMAKE_BINARY_DIR}/test-output")
foreach(name "webgpu library: every wgpu function the backend calls is exported"
             "webgpu library: each texture format value names the format the backend means"
             "webgpu raw seam: Dawn's device and entry points for a raw loop, another backend's device refused"
             "webgpu bridge: every shader's rewritten SPIR-V is valid for Vulkan 1.1")
  hm_register_case("${name}" hm_webgpu_library_tests "${name}" "${hm_webgpu_out};${hm_webgpu_env}" "webgpu")
endforeach()
set(name "webgpu library: a missing library is 'WebGPU backend unavailable' naming the file")
hm_register_case("${name}" hm_webgpu_library_tests "${name}" "${hm_webgpu_out};HM_WEBGPU_LIBRARY=${CMAKE_BINARY_DIR}/no-such-libwebgpu.so" "webgpu")
set(name "webgpu library: a library without Dawn's functions is refused, naming what it lacks")
hm_register_case("${name}" hm_webgpu_library_tests "${name}" "${hm_webgpu_out};HM_WEBGPU_LIBRARY=libm.so.6" "webgpu")

# Dawn's webgpu.h, which rhi_webgpu/src's internal headers include (test_hooks.cpp, added to
# hm_reliability_tests by tests/CMakeLists.txt).
target_include_directories(hm_reliability_tests PRIVATE ${HM_WEBGPU_INCLUDE_DIR})
# The pipeline cache's WebGPU case reads Dawn's blob table (rhi_webgpu/src/webgpu_pipeline_cache.h).
target_include_directories(hm_pipeline_cache_tests PRIVATE ${PROJECT_SOURCE_DIR}/rhi_webgpu/src ${HM_WEBGPU_INCLUDE_DIR})
target_link_libraries(hm_pipeline_cache_tests PRIVATE hm_rhi_webgpu)
target_compile_definitions(hm_pipeline_cache_tests PRIVATE HM_HAVE_WEBGPU)
