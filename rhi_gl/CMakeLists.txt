# hm_rhi_gl: the OpenGL 4.5 core backend. The context comes from OSMesa (dlopen, so the binary
# starts where OSMesa is absent), EGL (linked: device platform or Mesa surfaceless) or an
# external window; every GL entry point is loaded at run time, libGL is never linked.
add_library(hm_rhi_gl STATIC
  src/gl_api.cpp
  src/gl_context.cpp
  src/gl_formats.cpp
  src/gl_translate.cpp
  src/gl_program_cache.cpp
  src/gl_resources.cpp
  src/gl_commands.cpp
  src/gl_swapchain.cpp
  src/gl_stubs.cpp
  src/gl_device.cpp)
target_include_directories(hm_rhi_gl PUBLIC include)
target_link_libraries(hm_rhi_gl PUBLIC hm_rhi PRIVATE spirv-cross-glsl spirv-cross-core PkgConfig::EGL ${CMAKE_DL_LIBS})
