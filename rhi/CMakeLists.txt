# hm_rhi: the backend-neutral interface, the glslang front end and SPIR-V reflection.
add_library(hm_rhi STATIC
  src/types.cpp
  src/validation.cpp
  src/shader_compiler.cpp
  src/reflection.cpp
  src/pipeline_cache.cpp)
target_include_directories(hm_rhi PUBLIC include)
target_link_libraries(hm_rhi
  PUBLIC Threads::Threads
  PRIVATE glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits spirv-cross-core)
# 1 or 0 (the option in the top-level CMakeLists.txt); only validation.cpp reads it.
target_compile_definitions(hm_rhi PRIVATE HM_RHI_VALIDATION=$<BOOL:${HM_RHI_VALIDATION}>)
