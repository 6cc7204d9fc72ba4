# bench/: hm_bench, the GPU benchmark (issue 10). Not part of the renderer: the raw baselines
# (raw_vulkan.cpp, raw_gl.cpp, raw_webgpu.cpp) call Vulkan, GL and WebGPU directly; raw_gl.cpp
# takes only its context from the GL backend's providers, through its public seam
# (hm/rhi_gl/context.h), and raw_webgpu.cpp only Dawn's device (hm/rhi_webgpu/raw.h).
add_executable(hm_bench bench_main.cpp grid.cpp raw_vulkan.cpp raw_gl.cpp stats.cpp)
target_include_directories(hm_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hm_bench PRIVATE hm_frontend hm_renderer hm_rhi_backends hm_rhi_gl hm_rhi Vulkan::Vulkan)
# raw_webgpu.cpp: the raw WebGPU loop (issue 30), on Dawn's device from the WebGPU backend,
# through its public seam (hm/rhi_webgpu/raw.h; Dawn's webgpu.h from HM_WEBGPU_INCLUDE_DIR).
if(HM_HAVE_WEBGPU)
  target_sources(hm_bench PRIVATE raw_webgpu.cpp)
  target_include_directories(hm_bench PRIVATE ${HM_WEBGPU_INCLUDE_DIR})
  target_link_libraries(hm_bench PRIVATE hm_rhi_webgpu)
else()
  target_sources(hm_bench PRIVATE raw_webgpu_missing.cpp)
endif()

# hm_sweep (issue 6): accuracy against time per quality knob, against a supersampled reference.
add_executable(hm_sweep sweep_main.cpp stats.cpp)
target_link_libraries(hm_sweep PRIVATE hm_frontend hm_renderer hm_rhi_backends hm_rhi)

# hm_skin_bench (issue 17): per-frame cost of animating skinned instances (CPU skinning and
# upload) against a static frame of the same scene.
add_executable(hm_skin_bench skin_bench.cpp)
target_link_libraries(hm_skin_bench PRIVATE hm_frontend hm_renderer hm_rhi_backends hm_rhi)
