# hm_rhi_backends: rhi::create_device(), the one place that knows every backend. Apps and tests
# link this; renderer/ links only hm_rhi.
add_library(hm_rhi_backends STATIC create_device.cpp)
target_link_libraries(hm_rhi_backends PUBLIC hm_rhi PRIVATE hm_rhi_vulkan hm_rhi_gl hm_rhi_null)
if(HM_HAVE_WEBGPU)
  target_link_libraries(hm_rhi_backends PRIVATE hm_rhi_webgpu)
  target_compile_definitions(hm_rhi_backends PRIVATE HM_HAVE_WEBGPU=1)
endif()
