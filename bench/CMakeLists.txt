# bench/: hm_bench, the GPU benchmark (issue 10). Not part of the renderer: the raw baselines
# (raw_vulkan.cpp, raw_gl.cpp) call Vulkan and GL directly; raw_gl.cpp takes only its context
# from the GL backend's providers, through its public seam (hm/rhi_gl/context.h).
add_executable(hm_bench bench_main.cpp grid.cpp raw_vulkan.cpp raw_gl.cpp stats.cpp)
target_include_directories(hm_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hm_bench PRIVATE hm_frontend hm_renderer hm_rhi_backends hm_rhi_gl hm_rhi Vulkan::Vulkan)

# hm_sweep (issue 6): accuracy against time per quality knob, against a supersampled reference.
add_executable(hm_sweep sweep_main.cpp stats.cpp)
target_link_libraries(hm_sweep PRIVATE hm_frontend hm_renderer hm_rhi_backends hm_rhi)

# hm_skin_bench (issue 17): per-frame cost of animating skinned instances (CPU skinning and
# upload) against a static frame of the same scene.
add_executable(hm_skin_bench skin_bench.cpp)
target_link_libraries(hm_skin_bench PRIVATE hm_frontend hm_renderer hm_rhi_backends hm_rhi)
