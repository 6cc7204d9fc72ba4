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
endif()
