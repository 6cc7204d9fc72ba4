# apps/: the programs' mains only: the headless render command, the parity report and the viewer.
# What they share is the front-end library (frontend/, hm_frontend).
find_package(nlohmann_json 3 REQUIRED CONFIG)

add_executable(hm_render render_main.cpp)
target_link_libraries(hm_render PRIVATE hm_frontend hm_renderer hm_rhi_backends ${HM_STB_LIBRARY})

# hm_parity: the parity report of any scene on several devices (each in an hm_render process).
add_executable(hm_parity parity_main.cpp)
target_link_libraries(hm_parity PRIVATE hm_frontend hm_image_compare nlohmann_json::nlohmann_json ${HM_STB_LIBRARY})
add_dependencies(hm_parity hm_render)

# hm_compare: Himalaya against the Khronos glTF Sample Viewer (issue 33): an hm_render process and
# the Sample Viewer's engine in headless Chromium, driven by apps/compare/sample_viewer.mjs.
add_executable(hm_compare compare_main.cpp)
target_link_libraries(hm_compare PRIVATE hm_frontend hm_image_compare nlohmann_json::nlohmann_json ${HM_STB_LIBRARY})
target_compile_definitions(hm_compare PRIVATE HM_COMPARE_DRIVER_DIR="${CMAKE_CURRENT_SOURCE_DIR}/compare")
add_dependencies(hm_compare hm_render)

# hm_viewer: the desktop viewer (GLFW + Dear ImGui from Debian). Only the viewer links GLFW;
# hm_render stays headless.
if(HM_BUILD_VIEWER)
  find_package(glfw3 3.3 QUIET)
  pkg_check_modules(IMGUI IMPORTED_TARGET imgui)
  if(glfw3_FOUND AND IMGUI_FOUND)
    add_executable(hm_viewer viewer/main.cpp viewer/viewer.cpp viewer/script.cpp viewer/window.cpp viewer/camera_controller.cpp)
    target_include_directories(hm_viewer PRIVATE viewer)
    target_compile_definitions(hm_viewer PRIVATE HM_VIEWER_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders")
    # Vulkan headers only (glfwCreateWindowSurface's types): the backend links the loader.
    target_link_libraries(hm_viewer PRIVATE hm_frontend hm_renderer hm_rhi_backends glfw PkgConfig::IMGUI Vulkan::Headers
                                            ${HM_STB_LIBRARY})
  else()
    message(STATUS "hm_viewer not built: needs GLFW 3.3 (libglfw3-dev) and Dear ImGui (libimgui-dev)")
  endif()
endif()
