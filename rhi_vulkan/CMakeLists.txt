# hm_rhi_vulkan: the Vulkan 1.3 backend (dynamic rendering, synchronization2).
add_library(hm_rhi_vulkan STATIC
  src/device.cpp
  src/resources.cpp
  src/pipelines.cpp
  src/pipeline_cache.cpp
  src/commands.cpp
  src/swapchain.cpp
  src/util.cpp)
target_include_directories(hm_rhi_vulkan PUBLIC include)
target_link_libraries(hm_rhi_vulkan PUBLIC hm_rhi PRIVATE Vulkan::Vulkan)
