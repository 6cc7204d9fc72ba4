# hm_shaders: every pass shader, compiled once at build time to SPIR-V and embedded.
# Lookup: hm::shaders::builtin_shader("forward.frag"). Sources stay in this folder for hot reload.
file(GLOB pass_shaders CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.vert ${CMAKE_CURRENT_SOURCE_DIR}/*.frag
     ${CMAKE_CURRENT_SOURCE_DIR}/*.comp)
hm_add_shader_library(hm_shaders FUNCTION builtin_shader SOURCES ${pass_shaders}
                      INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/common
                      VARIANTS forward.frag:forward_ext.frag:HM_MATERIAL_EXT
                               forward.frag:forward_transmission.frag:HM_MATERIAL_TRANSMISSION
                               forward.frag:forward_ext_tex.frag:HM_MATERIAL_EXT_TEXTURES
                               forward.frag:forward_transmission_tex.frag:HM_MATERIAL_TRANSMISSION_TEXTURES
                               path_trace.comp:path_trace_ext.comp:HM_MATERIAL_EXT
                               depth_prepass.vert:depth_prepass_gpu_cull.vert:HM_GPU_CULL
                               forward.vert:forward_gpu_cull.vert:HM_GPU_CULL
                               shadow.vert:shadow_gpu_cull.vert:HM_GPU_CULL
                               forward.frag:forward_bindless.frag:HM_BINDLESS
                               forward.frag:forward_ext_bindless.frag:HM_MATERIAL_EXT+HM_BINDLESS
                               forward.frag:forward_transmission_bindless.frag:HM_MATERIAL_TRANSMISSION+HM_BINDLESS
                               forward.frag:forward_ext_tex_bindless.frag:HM_MATERIAL_EXT_TEXTURES+HM_BINDLESS
                               forward.frag:forward_transmission_tex_bindless.frag:HM_MATERIAL_TRANSMISSION_TEXTURES+HM_BINDLESS
                               depth_prepass.frag:depth_prepass_bindless.frag:HM_BINDLESS
                               depth_prepass_masked.frag:depth_prepass_masked_bindless.frag:HM_BINDLESS
                               shadow_masked.frag:shadow_masked_bindless.frag:HM_BINDLESS)
