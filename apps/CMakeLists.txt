# apps/: the headless render command (main job) and the viewer.
find_package(tinyexr REQUIRED CONFIG)
add_library(hm_app_options STATIC options.cpp)
target_include_directories(hm_app_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hm_app_options PUBLIC hm_renderer hm_rhi PRIVATE tinyexr::tinyexr)

add_executable(hm_render render_main.cpp)
target_link_libraries(hm_render PRIVATE hm_app_options hm_renderer hm_rhi_backends ${HM_STB_LIBRARY})
