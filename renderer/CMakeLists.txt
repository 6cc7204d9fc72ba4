# renderer/: three libraries, each above the one before it (no include runs up; the links
# enforce it). Depends on hm_rhi and hm_scene, never on a backend.
# - foundations/: the frame graph, GPU scene and deformation, shader library, IBL bakes, camera,
#   BVH, settings: what passes are written with.
# - passes/: one class per pass (setup / record), each over the foundations; private to the
#   renderer (only the orchestrator includes them).
# - orchestrator/: Renderer, a facade over its jobs (each a class over one FrameContext: scene
#   residency, the raster frame, the path-traced reference), which build frames from the passes.

add_library(hm_renderer_foundations STATIC
  foundations/src/bvh.cpp
  foundations/src/culling.cpp
  foundations/src/camera.cpp
  foundations/src/frame_graph.cpp
  foundations/src/gpu_scene.cpp
  foundations/src/gpu_cull.cpp
  foundations/src/gpu_deformation.cpp
  foundations/src/material_ext.cpp
  foundations/src/ibl.cpp
  foundations/src/imgui_pass.cpp
  foundations/src/settings.cpp
  foundations/src/shader_library.cpp)
target_include_directories(hm_renderer_foundations PUBLIC foundations/include)
find_package(SPIRV-Tools-opt REQUIRED CONFIG)  # ShaderLibrary's specialisation (Debian: spirv-tools)
target_link_libraries(hm_renderer_foundations PUBLIC hm_rhi hm_scene glm::glm PRIVATE hm_shaders SPIRV-Tools-opt)

add_library(hm_renderer_passes STATIC
  passes/pass_common.cpp
  passes/depth_prepass.cpp
  passes/instance_cull_pass.cpp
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
target_include_directories(hm_renderer_passes PUBLIC passes)
target_link_libraries(hm_renderer_passes PUBLIC hm_renderer_foundations PRIVATE hm_shaders)

add_library(hm_renderer STATIC
  orchestrator/src/renderer.cpp
  orchestrator/src/frame_context.cpp
  orchestrator/src/frame_inputs.cpp
  orchestrator/src/scene_residency.cpp
  orchestrator/src/raster_frame.cpp
  orchestrator/src/reference_renderer.cpp
  orchestrator/src/probe_volume.cpp
  orchestrator/src/pass_table.cpp)
target_include_directories(hm_renderer PUBLIC orchestrator/include)
target_link_libraries(hm_renderer PUBLIC hm_renderer_foundations PRIVATE hm_renderer_passes hm_shaders)
