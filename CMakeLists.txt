# Himalaya: a physically based renderer that runs the same passes on Vulkan and OpenGL 4.5.
# Layering (enforced by target links): rhi <- rhi_vulkan, rhi_gl, rhi_null, rhi_webgpu <- rhi_backends;
# scene (no GPU) and rhi <- renderer <- frontend <- apps, bench, python (scripts/layout_report.py).
cmake_minimum_required(VERSION 3.25)
project(himalaya LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(HM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HM_BUILD_VIEWER "Build the GLFW viewer" ON)
option(HM_BUILD_TESTS "Build the tests" ON)
# The validation layer's per-command checks (rhi/src/validation.cpp: every CommandList call from
# set_viewport to dispatch). OFF compiles them out for release builds: the calls go straight to
# the backend. Object creation, passes and submit stay checked. The suite tests the checks, so
# OFF needs HM_BUILD_TESTS=OFF.
option(HM_RHI_VALIDATION "Compile the RHI validation layer's per-command checks in" ON)
if(NOT HM_RHI_VALIDATION AND HM_BUILD_TESTS)
  message(FATAL_ERROR "HM_RHI_VALIDATION=OFF compiles out the per-command checks that tests/conformance tests; configure with -DHM_BUILD_TESTS=OFF")
endif()
option(HM_BUILD_PYTHON "Build the himalaya Python module (pybind11; python/)" ON)
option(HM_BUILD_APPS "Build hm_render, the viewer and the benchmarks (the sanitizer and fuzz builds need only the tests)" ON)
if(HM_SANITIZE)
  # -fno-sanitize=vptr: UBSan's dynamic-type check needs RTTI of every polymorphic class it
  # sees, and Debian's glslang is built without RTTI (link fails on typeinfo for TShader).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

# Dependencies, all from Debian 12 packages. Order matters (PLATFORM.md).
find_package(Threads REQUIRED)
find_package(glslang 12 REQUIRED CONFIG)
find_package(spirv_cross_core REQUIRED CONFIG)
find_package(spirv_cross_glsl REQUIRED CONFIG)
find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)

include(HmShaders)

add_subdirectory(rhi)
# The backends: one line each in rhi/include/hm/rhi/backends.def (docs/porting.md, "Registering a
# backend"), read here and in rhi_backends/ and tests/. Each is built from its folder rhi_<name>/;
# an optional one's folder finds what it needs itself and fails configure without it (no silent
# tier), unless it is turned off explicitly (-DHM_TURN_OFF=<name>), which tiers-off.txt then lists.
set(HM_TURN_OFF "" CACHE STRING "Test devices and tiers turned off on purpose (printed in the test summary)")
set(hm_backends_def ${CMAKE_CURRENT_SOURCE_DIR}/rhi/include/hm/rhi/backends.def)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${hm_backends_def})
file(STRINGS ${hm_backends_def} hm_backend_lines REGEX "^HM_BACKEND\\(")
set(HM_BACKENDS "")
foreach(line ${hm_backend_lines})
  if(NOT line MATCHES "^HM_BACKEND\\(([A-Za-z0-9_]+), ([a-z0-9_]+), ([A-Za-z0-9_]+), (required|optional), (true|false)\\)$")
    message(FATAL_ERROR "${hm_backends_def}: cannot read '${line}': expected HM_BACKEND(Enum, name, namespace, required|optional, true|false)")
  endif()
  set(name ${CMAKE_MATCH_2})
  list(APPEND HM_BACKENDS ${name})
  set(HM_BACKEND_${name}_ENUM ${CMAKE_MATCH_1})
  set(HM_BACKEND_${name}_NAMESPACE ${CMAKE_MATCH_3})
  string(TOUPPER ${name} upper)
  if(CMAKE_MATCH_4 STREQUAL "optional" AND name IN_LIST HM_TURN_OFF)
    message(STATUS "Backend ${name}: turned off (HM_TURN_OFF)")
  else()
    add_subdirectory(rhi_${name})
    if(NOT TARGET hm_rhi_${name})
      message(FATAL_ERROR "rhi_${name}/CMakeLists.txt made no target hm_rhi_${name} (backends.def names it)")
    endif()
  endif()
  if(TARGET hm_rhi_${name})
    set(HM_HAVE_${upper} ON)
  else()
    set(HM_HAVE_${upper} OFF)
  endif()
endforeach()
add_subdirectory(rhi_backends)  # rhi::create_device, beside the backends it links (not inside rhi/)
add_subdirectory(shaders)
add_subdirectory(scene)     # glTF and images to a CPU scene; no GPU, no RHI
add_subdirectory(renderer)
add_subdirectory(frontend)  # options, jobs, batch, the warm renderer, image comparison
if(HM_BUILD_APPS)
  add_subdirectory(apps)    # only the programs' mains
  add_subdirectory(bench)
  if(HM_BUILD_PYTHON)
    add_subdirectory(python)
  endif()
endif()
if(HM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
