# hm_rhi_backends: rhi::create_device(), the one place that knows every backend. Apps and tests
# link this; renderer/ links only hm_rhi. It links every backend of backends.def this build has
# (the root CMakeLists added their folders) and writes built_backends.inc for the factory.
add_library(hm_rhi_backends STATIC create_device.cpp)
target_link_libraries(hm_rhi_backends PUBLIC hm_rhi)
set(hm_built_backends_inc "// Written by rhi_backends/CMakeLists.txt from rhi/include/hm/rhi/backends.def.\n")
foreach(name ${HM_BACKENDS})
  if(TARGET hm_rhi_${name})
    target_link_libraries(hm_rhi_backends PRIVATE hm_rhi_${name})
    string(APPEND hm_built_backends_inc "HM_BUILT(${HM_BACKEND_${name}_ENUM}, ${HM_BACKEND_${name}_NAMESPACE})\n")
  else()
    string(APPEND hm_built_backends_inc "HM_NOT_BUILT(${HM_BACKEND_${name}_ENUM}, ${name})\n")
  endif()
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/built_backends.inc CONTENT "${hm_built_backends_inc}")
target_include_directories(hm_rhi_backends PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
