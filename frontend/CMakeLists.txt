# frontend/: what every program shares between its main and the renderer (apps/, bench/, python/).
# hm_image_compare: the parity rule's image statistics, one implementation that hm_parity and
# the parity tests share, so it is built even where the programs are not.
add_library(hm_image_compare STATIC src/image_compare.cpp)
target_include_directories(hm_image_compare PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hm_image_compare PUBLIC hm_rhi)

if(HM_BUILD_APPS)
  find_package(tinyexr REQUIRED CONFIG)
  find_package(nlohmann_json 3 REQUIRED CONFIG)
  # hm_frontend: the command-line parser, the device words, options made a RenderRequest at the
  # edge (options.cpp), scene loading and camera choice from a request (render_request.cpp), HDR
  # readback, the output writer, batch jobs and the warm renderer.
  add_library(hm_frontend STATIC src/options.cpp src/render_request.cpp src/atomic_output.cpp src/cli_parse.cpp src/device_options.cpp
                              src/batch.cpp)
  target_include_directories(hm_frontend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(hm_frontend PUBLIC hm_image_compare hm_renderer hm_rhi hm_rhi_backends PRIVATE tinyexr::tinyexr nlohmann_json::nlohmann_json
                                                                                     ${HM_STB_LIBRARY})
endif()
