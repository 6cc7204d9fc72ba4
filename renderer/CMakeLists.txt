# renderer/: scene upload, frame graph and passes. Depends on hm_rhi only (never a backend).
add_subdirectory(scene)

add_library(hm_renderer STATIC
  src/bvh.cpp
  src/culling.cpp
  src/camera.cpp
  src/frame_graph.cpp
  src/gpu_scene.cpp
  src/gpu_deformation.cpp
  src/material_ext.cpp
  src/ibl.cpp
  src/imgui_pass.cpp
  src/renderer.cpp
  src/settings.cpp
  src/shader_library.cpp
  passes/pass_common.cpp
  passes/depth_prepass.cpp
  passes/forward_pass.cpp
  passes/gtao_pass.cpp
  passes/path_trace_pass.cpp
  passes/contact_shadow_pass.cpp
  passes/light_cull_pass.cpp
  passes/shadow_pass.cpp
  passes/skybox_pass.cpp
  passes/tonemap_pass.cpp
  passes/msaa_resolve_pass.cpp
  passes/fxaa_pass.cpp
  passes/transmission_copy_pass.cpp
  passes/skinning_pass.cpp)
target_include_directories(hm_renderer PUBLIC include)
target_link_libraries(hm_renderer PUBLIC hm_rhi hm_scene glm::glm PRIVATE hm_shaders)
