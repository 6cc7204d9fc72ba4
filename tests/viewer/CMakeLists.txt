# The viewer test: hm_viewer on each backend under Xvfb (xvfb-run -a), scripted, compared with
# hm_render. Registered only when the viewer is built and xvfb-run is installed.
find_program(HM_XVFB_RUN xvfb-run)
if(TARGET hm_viewer AND HM_XVFB_RUN)
  foreach(backend vulkan gl)
    add_test(NAME "viewer: scripted session under Xvfb [${backend}]"
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh ${backend} $<TARGET_FILE:hm_render> $<TARGET_FILE:hm_viewer>
                     ${PROJECT_SOURCE_DIR}/shaders ${CMAKE_BINARY_DIR}/test-output/viewer-${backend})
    set_tests_properties("viewer: scripted session under Xvfb [${backend}]" PROPERTIES
      ENVIRONMENT "${HM_APP_TEST_ENV}" TIMEOUT 600 LABELS "viewer;${backend}")
  endforeach()
  # WebGPU (issue 30): Dawn on SwiftShader presents through a wgpuSurface of the X11 window; the
  # same script, so the presented window must equal the composite and every shot hm_render's.
  # 161 s on the 2-core box (every hm_render and viewer start JITs SwiftShader's pipelines), past
  # what CI can add: registered with HM_WEBGPU_FULL only.
  if(HM_HAVE_WEBGPU AND HM_WEBGPU_FULL)
    set(name "viewer: scripted session under Xvfb [webgpu]")
    add_test(NAME "${name}"
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh webgpu $<TARGET_FILE:hm_render> $<TARGET_FILE:hm_viewer>
                     ${PROJECT_SOURCE_DIR}/shaders ${CMAKE_BINARY_DIR}/test-output/viewer-webgpu)
    set_tests_properties("${name}" PROPERTIES
      ENVIRONMENT "XDG_CACHE_HOME=${CMAKE_BINARY_DIR}/test-output/xdg-cache;VK_ICD_FILENAMES=${HM_SWIFTSHADER_ICD};XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/test-output/xdg-runtime"
      TIMEOUT 600 LABELS "viewer;webgpu")
  endif()
endif()
