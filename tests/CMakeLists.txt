# Tests: Catch2 v2 through ctest. Every conformance case is registered once per backend
# (suffix [vulkan], [gl-osmesa], [gl-egl]); HM_TEST_BACKEND tells the process which.
find_package(Catch2 2 REQUIRED)
include(Catch)

set(HM_SWIFTSHADER_ICD /usr/lib/chromium/vk_swiftshader_icd.json CACHE FILEPATH "SwiftShader's Vulkan ICD file")
set(HM_LAVAPIPE_ICD /usr/share/vulkan/icd.d/lvp_icd.x86_64.json CACHE FILEPATH "lavapipe's Vulkan ICD file")
set(HM_TEST_ENV "VK_ICD_FILENAMES=${HM_LAVAPIPE_ICD}" CACHE STRING
    "Environment for every test (lavapipe ICD only: halves instance creation time)")

# The test devices. Each backend of backends.def this build has declares its own in
# rhi_<name>/test_devices.cmake, with
#   hm_test_device(<device> BACKEND <Enum> [GL_CONTEXT Osmesa|Egl] [ADAPTER <name filter>]
#                  [ADAPTER_ENV <variable that overrides it>] [FAMILY <family, default mesa>]
#                  [ENV <VAR=value>... (default HM_TEST_ENV)] [REQUIRES <file>] [ALIAS <word>]
#                  [CONTRACT_ONLY])
# FAMILY: devices of one implementation family must agree bit for bit (tests/support/harness.h).
# CONTRACT_ONLY: a device that draws nothing runs only the cases tagged [contract]. The harness
# reads the same table (test_devices.inc, written below). No silent tier (issue 36): a device whose
# REQUIRES file is missing fails the configure step unless it is turned off explicitly, by
# -DHM_TEST_BACKENDS=<list without it> or -DHM_TURN_OFF=<name;...>. Every turned-off device or
# tier is written to tiers-off.txt, which scripts/test.sh prints in its summary.
set(HM_TURN_OFF "" CACHE STRING "Test devices and tiers turned off on purpose (printed in the test summary)")
set(hm_full_matrix "")
set(hm_test_devices_inc "// Written by tests/CMakeLists.txt from the backends' test_devices.cmake.\n")
function(hm_test_device device)
  cmake_parse_arguments(PARSE_ARGV 1 arg "CONTRACT_ONLY" "BACKEND;GL_CONTEXT;ADAPTER;ADAPTER_ENV;FAMILY;REQUIRES;ALIAS" "ENV")
  if(NOT arg_BACKEND OR arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "hm_test_device(${device}): needs BACKEND <Enum>; cannot read '${arg_UNPARSED_ARGUMENTS}'")
  endif()
  foreach(field GL_CONTEXT:Osmesa FAMILY:mesa)
    string(REPLACE ":" ";" field ${field})
    list(GET field 0 key)
    list(GET field 1 default)
    if(NOT arg_${key})
      set(arg_${key} ${default})
    endif()
  endforeach()
  if(arg_REQUIRES AND NOT EXISTS "${arg_REQUIRES}" AND NOT DEFINED CACHE{HM_TEST_BACKENDS} AND NOT device IN_LIST HM_TURN_OFF)
    message(FATAL_ERROR "${arg_REQUIRES} not found: the ${device} test device would drop out of the matrix. "
                        "Install it (scripts/setup.sh does) or turn it off explicitly with -DHM_TURN_OFF=${device}")
  endif()
  set(hm_full_matrix ${hm_full_matrix} ${device} PARENT_SCOPE)
  if(arg_ENV)
    set(hm_device_env_${device} "${arg_ENV}" PARENT_SCOPE)
  endif()
  set(hm_device_contract_only_${device} ${arg_CONTRACT_ONLY} PARENT_SCOPE)
  foreach(word ${device} ${arg_ALIAS})
    string(APPEND hm_test_devices_inc "HM_TEST_DEVICE(\"${word}\", \"${device}\", ${arg_BACKEND}, ${arg_GL_CONTEXT}, "
           "\"${arg_ADAPTER}\", \"${arg_ADAPTER_ENV}\", \"${arg_FAMILY}\")\n")
  endforeach()
  set(hm_test_devices_inc "${hm_test_devices_inc}" PARENT_SCOPE)
endfunction()
foreach(hm_backend ${HM_BACKENDS})
  if(TARGET hm_rhi_${hm_backend})
    include(${PROJECT_SOURCE_DIR}/rhi_${hm_backend}/test_devices.cmake)
  else()
    list(APPEND hm_tiers_off_early "devices of backend ${hm_backend} (HM_TURN_OFF=${hm_backend})")
  endif()
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test_devices.inc CONTENT "${hm_test_devices_inc}")
set(hm_default_backends ${hm_full_matrix})
list(REMOVE_ITEM hm_default_backends ${HM_TURN_OFF})
set(HM_TEST_BACKENDS ${hm_default_backends} CACHE STRING "Backends every test runs on")
set(hm_tiers_off ${hm_tiers_off_early})
foreach(device ${hm_full_matrix})
  if(NOT device IN_LIST HM_TEST_BACKENDS)
    list(APPEND hm_tiers_off "device ${device}")
  endif()
endforeach()
# hm_tier_missing(<name> <why>): a test tier whose tool is missing. Fails the configure step
# unless <name> is in HM_TURN_OFF; then it is recorded as turned off.
function(hm_tier_missing name why)
  if(NOT name IN_LIST HM_TURN_OFF)
    message(FATAL_ERROR "${why}: the '${name}' tests would not be registered. Install it (scripts/setup.sh does) or turn "
                        "the tier off explicitly with -DHM_TURN_OFF=${name}")
  endif()
  set(hm_tiers_off ${hm_tiers_off} "tier ${name} (${why})" PARENT_SCOPE)
endfunction()
# The programs' pipeline cache (hm_render, its batch mode, the viewer) is on by default in
# $XDG_CACHE_HOME/himalaya: every test that runs them caches into the build tree instead of the
# user's cache. The harness's own devices have the cache off (rhi::DeviceDesc::pipeline_cache_dir).
set(HM_APP_TEST_ENV ${HM_TEST_ENV} "XDG_CACHE_HOME=${CMAKE_BINARY_DIR}/test-output/xdg-cache")
# hm_backend_env(<device> <out>): the environment its device declared, else HM_TEST_ENV.
function(hm_backend_env backend out)
  if(DEFINED hm_device_env_${backend})
    set(${out} "${hm_device_env_${backend}}" PARENT_SCOPE)
  else()
    set(${out} "${HM_TEST_ENV}" PARENT_SCOPE)
  endif()
endfunction()

file(GLOB test_shader_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.vert
     ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.frag ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.comp)
hm_add_shader_library(hm_test_shaders FUNCTION test_shader SOURCES ${test_shader_sources}
                      INCLUDE_DIRS ${PROJECT_SOURCE_DIR}/shaders/common)

# Temporary directories and whole files (support/files.h): every test executable's, device or not.
add_library(hm_test_files STATIC support/files.cpp)
target_include_directories(hm_test_files PUBLIC support)

# The one Catch2 main (support/main.cpp, with Catch's implementation: about 30 s to compile) is
# compiled once and linked into every test executable, in every build (main, sanitize, fuzz).
add_library(hm_catch_main OBJECT support/main.cpp)
# The RHI's headers (rhi::Error and its codes, header-only; nothing of hm_rhi is linked): an
# Unsupported error that escapes a case makes it a skip (issue 28).
target_include_directories(hm_catch_main PUBLIC support ${PROJECT_SOURCE_DIR}/rhi/include)
target_link_libraries(hm_catch_main PUBLIC Catch2::Catch2)

add_library(hm_test_support STATIC support/harness.cpp support/reference.cpp)
target_link_libraries(hm_test_support PUBLIC hm_catch_main)
target_include_directories(hm_test_support PUBLIC support PRIVATE ${CMAKE_CURRENT_BINARY_DIR})  # test_devices.inc
target_link_libraries(hm_test_support PUBLIC hm_test_files hm_image_compare)
# Stored reference images (issue 19, tests/support/reference.h): read from, and with
# HM_UPDATE_REFERENCES=1 written to, the source tree.
target_compile_definitions(hm_test_support PRIVATE HM_REFERENCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/reference"
                                                   HM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hm_test_support PUBLIC hm_rhi hm_rhi_backends hm_test_shaders Catch2::Catch2 ${HM_STB_LIBRARY})

# Registration (issue 36: no test may pass by matching nothing).
# hm_catch_spec(<name> <out>): the Catch2 test spec that matches exactly the case <name>. Every
# character Catch's spec parser treats specially (',', '[', ']', '"', '~', '\') is escaped; names
# it cannot express exactly ('*' or a space at either end) are refused here.
function(hm_catch_spec name out)
  if(name MATCHES "^[* ]" OR name MATCHES "[* ]$")
    message(FATAL_ERROR "test case '${name}' starts or ends with '*' or a space, which a Catch2 test spec cannot match exactly")
  endif()
  set(spec "${name}")
  foreach(char "\\" "," "[" "]" "\"" "~")
    string(REPLACE "${char}" "\\${char}" spec "${spec}")
  endforeach()
  set(${out} "${spec}" PARENT_SCOPE)
endfunction()

# hm_catch_cases(<out> <contract_out> sources...): the TEST_CASE names in the sources (a
# TEST_CASE(" at the start of a line), and those of them tagged [contract].
# scripts/check_test_ran.py checks the names against each binary's own.
function(hm_catch_cases out contract_out)
  set(cases)
  set(contract)
  foreach(src ${ARGN})
    # A case whose name does not start on the TEST_CASE line would never be registered (the name
    # is read from that line): refuse it, so that no written case silently never runs.
    file(STRINGS ${src} unnamed REGEX "^TEST_CASE\\( *$")
    if(unnamed)
      message(FATAL_ERROR "${src}: a TEST_CASE( with its name on the next line is never registered: shorten the name to fit "
                          "the TEST_CASE line (clang-format wraps a name that does not fit)")
    endif()
    file(STRINGS ${src} lines REGEX "^TEST_CASE\\(\"")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${src})
    foreach(line ${lines})
      string(REGEX REPLACE "^TEST_CASE\\(\"([^\"]+)\".*" "\\1" name "${line}")
      if(name MATCHES ";")
        message(FATAL_ERROR "${src}: test case '${name}' contains ';', which CMake splits into two tests")
      endif()
      if(name MATCHES "\\\\")
        message(FATAL_ERROR "${src}: test case '${name}' contains a backslash: the name read from source would not be the name "
                            "Catch2 sees (write it without escapes)")
      endif()
      list(APPEND cases "${name}")
      if(line MATCHES "\\[contract\\]")
        list(APPEND contract "${name}")
      endif()
    endforeach()
  endforeach()
  set(${out} "${cases}" PARENT_SCOPE)
  set(${contract_out} "${contract}" PARENT_SCOPE)
endfunction()

# hm_register_case(<test name> <target> <case> <environment>): one ctest test running one case.
# '-w NoTests' and support/main.cpp both make a spec that matches nothing fail; main.cpp also
# logs the case it ran (HM_TEST_RAN_LOG) and exits 77, which ctest shows as skipped, when the
# case reported a capability the device lacks (test::skip). Label 'catch' marks these tests for
# scripts/check_test_ran.py.
function(hm_register_case test target name env labels)
  hm_catch_spec("${name}" spec)
  add_test(NAME "${test}" COMMAND ${target} "${spec}" -w NoTests)
  set_tests_properties("${test}" PROPERTIES ENVIRONMENT "${env}" TIMEOUT 300 LABELS "catch;${labels}" SKIP_RETURN_CODE 77)
endfunction()

# hm_add_catch_tests(<target>): a device-free Catch binary; each case registered once, by name.
function(hm_add_catch_tests target)
  get_target_property(srcs ${target} SOURCES)
  get_target_property(dir ${target} SOURCE_DIR)
  set(abs)
  foreach(src ${srcs})
    get_filename_component(a "${src}" ABSOLUTE BASE_DIR "${dir}")
    list(APPEND abs "${a}")
  endforeach()
  hm_catch_cases(cases unused_contract ${abs})
  foreach(name ${cases})
    hm_register_case("${name}" ${target} "${name}" "HM_TEST_OUTPUT=${CMAKE_BINARY_DIR}/test-output" "device-free")
  endforeach()
endfunction()

# hm_add_backend_tests(<target> sources...): one executable; each TEST_CASE found in the
# sources is registered once per backend as "<case> [<backend>]". (Catch2 v2's
# catch_discover_tests cannot register one target twice, so the cases are read from source.)
# The webgpu devices (Dawn on SwiftShader, Dawn's Null backend) run the conformance suite and the
# renderer tests by default; HM_WEBGPU_FULL registers every device test on them (issue 30: the
# other binaries need features WebGPU core lacks or cost more minutes than CI has, docs/porting.md).
option(HM_WEBGPU_FULL "Register every device test on the webgpu devices, not only conformance and renderer tests" OFF)
# hm_pipeline_cache_tests: Dawn's blob cache (5 cases, 19 s together on a loaded box).
set(hm_webgpu_targets hm_conformance hm_renderer_tests hm_path_trace_tests hm_pipeline_cache_tests)
# The renderer and path-tracer cases the webgpu device runs by default: a representative set (the
# demo's passes, shadows, blending, skinning, frames in flight, the frame graph, the IBL bake, the
# path tracer). The whole renderer set costs
# about 11 minutes on Dawn + SwiftShader on the 2-core box (issue 30: 656 s at -j2), past CI's
# budget; bench/run_device.sh runs all of it on Dawn-on-NVIDIA, and HM_WEBGPU_FULL here.
set(hm_webgpu_renderer_cases
    "demo scene renders every pass it needs, identically on both backends"
    "no shadow-casting light: no shadow pass and no shadow map"
    "an empty scene clears to the background"
    "defect 2: a blended quad keeps its colour over the sky"
    "a bent two-joint skinned cylinder renders with parity, its arm where the skinning equation puts it"
    "frames in flight 1, 2 and 3 render identical images, each frame its own"
    "frame graph: a write makes a new version, and reading or writing an older one is refused"
    "texture pool: the generation changes exactly when the texture is re-created"
    # 1 s: SwiftShader's cube borders under Dawn (rhi_webgpu refresh_cube_borders); without the
    # refresh the prefiltered mips 1-4 of a uniform 0.5 sky came out 0.395 .. 0.493.
    "a uniform environment stays uniform through the bake: every cube and prefiltered texel is its radiance"
    # The path-traced reference on WebGPU (its sums in r32f layers, its scene in four buffers):
    # two short analytic cases, 11 s each on a loaded box (hm_path_trace_tests).
    "path tracer: a scene with no geometry shows its background everywhere"
    "path tracer: an emissive quad seen directly shows its emission exactly")
# The path tracer's long cases (9-120 s each on SwiftShader, about 400 s of the suite
# there) run the same SPIR-V on lavapipe, on llvmpipe through EGL, and on NVIDIA in
# bench/run_device.sh; SwiftShader keeps the tracer's short analytic cases. The loop-limiter case
# is about Mesa's limiter, which SwiftShader does not have.
set(hm_swiftshader_long_cases
    "raster against the path tracer: the reference preset is within its named error of the truth, and an effect turned off is not"
    "path tracer: a dispatch Mesa's loop limiter cuts is detected and retried, and the image does not depend on the batching"
    "path tracer: a white metal sphere in a uniform environment equals its background within 1 %"
    # 18 s on SwiftShader on a loaded box, 2 s on lavapipe (it passed there once: 0 of 240 pixels off).
    "path tracer: textures at the camera hit are the pixel footprint's average, not a ray cone's mip"
    # 18 s on SwiftShader (0.0521 there, as on lavapipe and llvmpipe: 0.0520).
    "raster against the path tracer: shadow visibility is within its named RMSE of the traced one, and contact shadows alone are not"
    # 20 s on SwiftShader on a loaded box (0.0240 there; lavapipe and llvmpipe 0.0236, 5 s each).
    "raster against the path tracer: GTAO under a holed sheet is within its RMSE of the traced AO, a height field is not"
    # CI time (2026-12-24): 11.6 s on SwiftShader for its two scenes (0.0433 there against
    # lavapipe's and llvmpipe's 0.0434), and the normal-mapped plane 5-7 s (-0.026 there, as on
    # lavapipe and llvmpipe); both keep running on vulkan and gl-egl.
    "raster against the path tracer: GTAO is within its named RMSE of the traced ambient occlusion, and AO off is not"
    "raster against the path tracer: a far normal-mapped plane's diffuse light is its bumps' mean cosine"
    # Issue 35's irradiance probes: 18.6 s on SwiftShader (-0.217 there, as on lavapipe and llvmpipe).
    "raster against the path tracer: irradiance probes bring the light surfaces reflect where the sun does not reach"
    "material extensions: the path-traced clearcoat and sheen in a uniform environment equal the equations' albedo"
    "material extensions: the path-traced reference's spheres under a directional light equal the extensions' equations"
    "diffuse transmission: the path tracer's sheets lit from behind and in uniform light equal the text and the raster"
    "path tracer: light scattered once in a KHR_materials_volume_scatter slab equals the text's single-scattering integral"
    "path tracer: a non-absorbing KHR_materials_volume_scatter slab (multi-scatter albedo 1) returns the uniform environment"
    "material extension textures: the path tracer samples them and each traced pixel equals its half's factor-only trace"
    "animation pointers: an animated KHR_texture_transform equals the static transform at a sample time, raster and traced"
    "path tracer: a KHR_materials_volume slab entered through diffuse transmission attenuates as 2 Le E3(sigma d)"
    # 34-42 s each on SwiftShader in the clean-clone run of d1d9362 (the suite's three longest cases there).
    "path tracer: a thin-walled transmissive slab passes t x base colour x (1 - F) of the emitter behind it"
    "path tracer: a volume slab attenuates by exp(-sigma d / cos theta_t) with sigma = -ln(colour) / distance"
    "path tracer: a dispersive volume slab at 60 degrees gives each channel the path length of its own IOR"
    # Issue 31: the memory budget's loader figures are device-independent; vulkan, gl-egl and null render the file.
    "memory budget: 10^4 instances are refused naming the instance buffer, and load above the total")
if("vulkan-swiftshader" IN_LIST HM_TEST_BACKENDS)
  list(LENGTH hm_swiftshader_long_cases hm_n)
  list(APPEND hm_tiers_off "vulkan-swiftshader: ${hm_n} long path-tracer convergence cases and the memory-budget case (they run on vulkan and gl-egl)")
endif()
# gl-osmesa runs the device-level binaries (conformance, reliability, pipeline cache). The
# renderer-level ones run on gl-egl, the same GL backend code with another context provider, and
# every render_parity case registered on vulkan renders on llvmpipe through OSMesa as its parity
# device, bit for bit: on gl-osmesa they would repeat both (about 65 s of the suite at -j2).
set(hm_osmesa_targets hm_conformance hm_reliability_tests hm_pipeline_cache_tests)
if("gl-osmesa" IN_LIST HM_TEST_BACKENDS)
  string(REPLACE ";" ", " hm_osmesa_list "${hm_osmesa_targets}")
  list(APPEND hm_tiers_off "gl-osmesa: device-level tests only (${hm_osmesa_list}): the renderer-level ones run on gl-egl, and OSMesa renders as the vulkan cases' parity device")
endif()
if(HM_HAVE_WEBGPU AND NOT HM_WEBGPU_FULL)
  list(APPEND hm_tiers_off "webgpu devices: conformance, the pipeline cache and a representative renderer and path-tracer subset only; no webgpu viewer session (HM_WEBGPU_FULL=OFF)")
endif()
function(hm_add_backend_tests target)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE hm_test_support)
  target_compile_definitions(${target} PRIVATE HM_TEST_SHADER_DIR="${CMAKE_CURRENT_SOURCE_DIR}/shaders"
                                               HM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  hm_catch_cases(cases contract_cases ${ARGN})
  foreach(backend ${HM_TEST_BACKENDS})
    if(backend MATCHES "^webgpu" AND NOT HM_WEBGPU_FULL AND NOT target IN_LIST hm_webgpu_targets)
      continue()
    endif()
    if(backend STREQUAL "gl-osmesa" AND NOT target IN_LIST hm_osmesa_targets)
      continue()
    endif()
    hm_backend_env(${backend} backend_env)
    # The null backend draws nothing: it runs only the cases tagged [contract] (no image).
    set(backend_cases ${cases})
    if(hm_device_contract_only_${backend})
      set(backend_cases ${contract_cases})
    endif()
    foreach(name ${backend_cases})
      if(backend STREQUAL "webgpu" AND target MATCHES "^hm_(renderer|path_trace)_tests$" AND NOT HM_WEBGPU_FULL
         AND NOT name IN_LIST hm_webgpu_renderer_cases)
        continue()
      endif()
      # Soaks measure our code's leaks and growth over thousands of frames: they run once per
      # backend implementation, on lavapipe (Vulkan) and on llvmpipe through EGL (GL). On
      # SwiftShader (and Dawn on it) they would only add minutes of its JIT (no image is compared), and gl-osmesa
      # runs the same GL backend code as gl-egl with another context provider, which every other
      # test exercises (about 50 s of the suite).
      if((backend MATCHES "^(vulkan-swiftshader|webgpu)" OR backend STREQUAL "gl-osmesa") AND name MATCHES "^soak")
        continue()
      endif()
      if(backend STREQUAL "vulkan-swiftshader" AND name IN_LIST hm_swiftshader_long_cases)
        continue()
      endif()
      hm_register_case("${name} [${backend}]" ${target} "${name}"
                       "HM_TEST_BACKEND=${backend};HM_TEST_OUTPUT=${CMAKE_BINARY_DIR}/test-output;${backend_env}" "${backend}")
    endforeach()
  endforeach()
endfunction()

hm_add_backend_tests(hm_conformance
  conformance/conformance_draw.cpp
  conformance/conformance_resources.cpp
  conformance/conformance_errors.cpp
  conformance/conformance_misuse.cpp
  conformance/conformance_msaa.cpp
  conformance/conformance_contract.cpp
  conformance/conformance_submissions.cpp
  conformance/conformance_indirect.cpp
  conformance/conformance_texture_array.cpp)

# Scenes through the renderer (support/render_scene.h): the renderer-level tests' frame helper.
add_library(hm_test_render_support STATIC support/render_scene.cpp)
target_link_libraries(hm_test_render_support PUBLIC hm_test_support hm_renderer)

hm_add_backend_tests(hm_renderer_tests renderer/renderer_test.cpp renderer/ibl_test.cpp renderer/correctness_test.cpp
  renderer/antialiasing_test.cpp renderer/frame_graph_test.cpp renderer/transparency_test.cpp renderer/skinning_test.cpp
  renderer/animated_lights_test.cpp
  renderer/material_ext_test.cpp renderer/transmission_test.cpp renderer/diffuse_transmission_test.cpp renderer/frames_in_flight_test.cpp
  renderer/primitive_modes_test.cpp)
target_link_libraries(hm_renderer_tests PRIVATE hm_test_render_support)

# Issue 15: the path-traced reference against analytic answers, and raster against it.
hm_add_backend_tests(hm_path_trace_tests renderer/path_trace_test.cpp renderer/path_trace_transmission_test.cpp
  renderer/volume_scatter_test.cpp)
target_link_libraries(hm_path_trace_tests PRIVATE hm_test_render_support)

# Issue 16: KHR_lights_punctual point and spot lights, their culling and shadows.
hm_add_backend_tests(hm_punctual_tests renderer/punctual_test.cpp)
target_link_libraries(hm_punctual_tests PRIVATE hm_test_render_support)

# Issue 31: per-view culling (counts from placed boxes; culled image = unculled image).
hm_add_backend_tests(hm_culling_tests renderer/culling_test.cpp renderer/gpu_cull_test.cpp renderer/bindless_test.cpp
  renderer/memory_budget_test.cpp)
target_link_libraries(hm_culling_tests PRIVATE hm_test_render_support)

# Layout checks need no device: registered once.
find_package(SPIRV-Tools-opt REQUIRED CONFIG)  # the specialisation case runs its dead-code passes
add_executable(hm_layout_tests renderer/layout_test.cpp)
target_link_libraries(hm_layout_tests PRIVATE hm_catch_main hm_renderer hm_shaders hm_rhi Catch2::Catch2 SPIRV-Tools-opt)
hm_add_catch_tests(hm_layout_tests)

# Quality presets need no device either.
add_executable(hm_settings_tests renderer/settings_test.cpp renderer/bvh_test.cpp)
target_link_libraries(hm_settings_tests PRIVATE hm_catch_main hm_renderer Catch2::Catch2)
hm_add_catch_tests(hm_settings_tests)

# hm_compare's fidelity metric (hm/frontend/image_compare.h) against hand-computed values: no device.
add_executable(hm_compare_metric_tests apps/compare_metric_test.cpp)
target_link_libraries(hm_compare_metric_tests PRIVATE hm_catch_main hm_image_compare Catch2::Catch2)
hm_add_catch_tests(hm_compare_metric_tests)

add_subdirectory(scene)

# ---- Reliability (issue 9): fuzz target + seeds, fuzz regressions, soak / failure paths /
# validation self-checks on every backend. docs/reliability.md describes them.
find_package(TinyGLTF REQUIRED CONFIG)
find_package(draco REQUIRED CONFIG)
add_subdirectory(fuzz)

add_executable(hm_fuzz_regressions reliability/fuzz_regressions_test.cpp)
target_compile_definitions(hm_fuzz_regressions PRIVATE HM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hm_fuzz_regressions PRIVATE hm_catch_main hm_scene hm_fuzz_seeds hm_test_files Catch2::Catch2 TinyGLTF::TinyGLTF ${HM_STB_LIBRARY} draco::draco_static)
hm_add_catch_tests(hm_fuzz_regressions)

# Issue 18: the loader against generated hostile inputs, each in a forked child with its time
# and memory bound asserted.
add_executable(hm_hostile_input_tests reliability/hostile_input_test.cpp)
target_link_libraries(hm_hostile_input_tests PRIVATE hm_catch_main hm_scene Catch2::Catch2 TinyGLTF::TinyGLTF ${HM_STB_LIBRARY} draco::draco_static)
hm_add_catch_tests(hm_hostile_input_tests)

hm_add_backend_tests(hm_reliability_tests
  reliability/soak_test.cpp
  reliability/failure_test.cpp
  reliability/validation_test.cpp)
# validation_test.cpp reaches into every backend (a deliberate error below the RHI, fabricated
# debug messages) through the hooks each backend adds from its own folder
# (rhi_<name>/tests/test_hooks.cpp, tests/support/backend_hooks.h): the loop below.
target_link_libraries(hm_reliability_tests PRIVATE hm_renderer hm_scene hm_rhi_null hm_fuzz_seeds
  TinyGLTF::TinyGLTF ${HM_STB_LIBRARY} draco::draco_static)
foreach(hm_backend ${HM_BACKENDS})
  if(TARGET hm_rhi_${hm_backend} AND EXISTS ${PROJECT_SOURCE_DIR}/rhi_${hm_backend}/tests/test_hooks.cpp)
    target_sources(hm_reliability_tests PRIVATE ${PROJECT_SOURCE_DIR}/rhi_${hm_backend}/tests/test_hooks.cpp)
    target_include_directories(hm_reliability_tests PRIVATE ${PROJECT_SOURCE_DIR}/rhi_${hm_backend}/src)
    target_link_libraries(hm_reliability_tests PRIVATE hm_rhi_${hm_backend})
  endif()
endforeach()

# Issue 29: the on-disk pipeline cache on every device (warm = cold, damaged files ignored with a
# warning, concurrent writers). It reads the GL backend's program table (rhi_gl/src).
hm_add_backend_tests(hm_pipeline_cache_tests reliability/pipeline_cache_test.cpp)
target_include_directories(hm_pipeline_cache_tests PRIVATE ${PROJECT_SOURCE_DIR}/rhi_gl/src)
target_link_libraries(hm_pipeline_cache_tests PRIVATE hm_test_render_support hm_rhi_gl)
# Issue 34: what the GL backend asks of the driver between passes (glMemoryBarrier calls and
# bits, counted through its stubs, hm/rhi_gl/gl_device.h). Registered on the GL devices only.
if(TARGET hm_rhi_gl)
  add_executable(hm_gl_backend_tests reliability/gl_barrier_test.cpp)
  target_link_libraries(hm_gl_backend_tests PRIVATE hm_test_support hm_rhi_gl)
  hm_catch_cases(hm_gl_cases hm_gl_unused ${CMAKE_CURRENT_SOURCE_DIR}/reliability/gl_barrier_test.cpp)
  foreach(backend ${HM_TEST_BACKENDS})
    if(NOT backend MATCHES "^gl-")
      continue()
    endif()
    hm_backend_env(${backend} backend_env)
    foreach(name ${hm_gl_cases})
      hm_register_case("${name} [${backend}]" hm_gl_backend_tests "${name}"
                       "HM_TEST_BACKEND=${backend};HM_TEST_OUTPUT=${CMAKE_BINARY_DIR}/test-output;${backend_env}" "${backend}")
    endforeach()
  endforeach()
endif()
# Issue 31: the GL backend's ARB_bindless_texture GLSL (handle block, glslang compiles it); no device.
if(TARGET hm_rhi_gl)
  add_executable(hm_gl_bindless_translate_tests reliability/gl_bindless_translate_test.cpp)
  target_include_directories(hm_gl_bindless_translate_tests PRIVATE ${PROJECT_SOURCE_DIR}/rhi_gl/src)
  target_link_libraries(hm_gl_bindless_translate_tests PRIVATE hm_catch_main hm_rhi_gl hm_rhi hm_shaders hm_test_shaders Catch2::Catch2 glslang::glslang
                                                               glslang::glslang-default-resource-limits)
  hm_add_catch_tests(hm_gl_bindless_translate_tests)
endif()
# The cache file alone (no device): envelope, atomic replace under racing writers, XDG.
add_executable(hm_pipeline_cache_file_tests reliability/pipeline_cache_file_test.cpp)
target_link_libraries(hm_pipeline_cache_file_tests PRIVATE hm_catch_main hm_rhi hm_test_files Catch2::Catch2)
hm_add_catch_tests(hm_pipeline_cache_file_tests)

# Issue 7: numerics harness (real shaders/common functions in compute, double references) and
# hard-case scenes through the renderer, on every backend.
hm_add_backend_tests(hm_numerics_tests numerics/numerics_common.cpp numerics/numerics_shader_test.cpp numerics/numerics_scene_test.cpp
                      numerics/numerics_material_ext_test.cpp)
target_link_libraries(hm_numerics_tests PRIVATE hm_test_render_support)
add_subdirectory(viewer)
if(TARGET hm_render AND NOT HM_BUILD_VIEWER)
  list(APPEND hm_tiers_off "tier viewer (HM_BUILD_VIEWER=OFF)")
elseif(TARGET hm_render AND NOT (TARGET hm_viewer AND HM_XVFB_RUN))
  hm_tier_missing(viewer "the viewer or xvfb-run is missing")
endif()

# Issue 5: GTAO (bent normals) and contact shadows: parity, plausibility, culling, debug modes.
hm_add_backend_tests(hm_screen_space_tests renderer/screen_space_test.cpp)
target_link_libraries(hm_screen_space_tests PRIVATE hm_test_render_support)

# Issue 14: hm_render's user-facing options and warnings (needs ImageMagick's convert).
find_program(HM_CONVERT convert)
find_program(HM_PYTHON3 python3)
if(NOT TARGET hm_render)
  list(APPEND hm_tiers_off "tier apps (HM_BUILD_APPS=OFF: hm_render, hm_parity, python and viewer tests)")
elseif(NOT HM_CONVERT)
  hm_tier_missing(hm-render-cli "ImageMagick's convert not found")
elseif(NOT HM_PYTHON3)
  hm_tier_missing(hm-render-python "python3 not found")
endif()
if(TARGET hm_render AND HM_CONVERT)
  add_test(NAME "hm_render: debug modes in --help, ignored content reported, --tonemap none, --no-shadows, usage errors"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/hm_render_cli_test.sh $<TARGET_FILE:hm_render> ${CMAKE_BINARY_DIR}/test-output/hm_render_cli)
  set_tests_properties("hm_render: debug modes in --help, ignored content reported, --tonemap none, --no-shadows, usage errors" PROPERTIES
    ENVIRONMENT "${HM_APP_TEST_ENV}" TIMEOUT 300 LABELS "apps")
endif()
# Issue 18: hostile use of hm_render (atomic outputs, malformed environments, strict numbers).
if(TARGET hm_render AND HM_PYTHON3)
  add_test(NAME "hm_render: outputs all or none, malformed environments refused, strict numbers, unmatched adapters"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/hm_render_hostile_test.sh $<TARGET_FILE:hm_render> ${CMAKE_BINARY_DIR}/test-output/hm_render_hostile)
  set_tests_properties("hm_render: outputs all or none, malformed environments refused, strict numbers, unmatched adapters" PROPERTIES
    ENVIRONMENT "${HM_APP_TEST_ENV}" TIMEOUT 300 LABELS "apps")
endif()
# Issue 29: hm_render's pipeline cache: --no-pipeline-cache writes nothing, warm image = cold image,
# XDG_CACHE_HOME / HOME, an unwritable directory is a warning, concurrent runs leave a valid file.
if(TARGET hm_render)
  add_test(NAME "hm_render: pipeline cache in XDG_CACHE_HOME, warm image equals cold, --no-pipeline-cache writes nothing, unwritable is a warning"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/hm_render_pipeline_cache_test.sh $<TARGET_FILE:hm_render> ${CMAKE_BINARY_DIR}/test-output/hm_render_pipeline_cache)
  set_tests_properties("hm_render: pipeline cache in XDG_CACHE_HOME, warm image equals cold, --no-pipeline-cache writes nothing, unwritable is a warning" PROPERTIES
    ENVIRONMENT "${HM_APP_TEST_ENV}" TIMEOUT 300 LABELS "apps")
endif()
# Issue 21: hm_render --jobs (batch mode: warm device and scenes, manifest, bad jobs fail alone).
if(TARGET hm_render AND HM_PYTHON3)
  add_test(NAME "hm_render --jobs: batch images equal single runs, manifest and checksums, bad jobs fail alone, cache eviction"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/hm_render_batch_test.sh $<TARGET_FILE:hm_render> ${CMAKE_BINARY_DIR}/test-output/hm_render_batch)
  set_tests_properties("hm_render --jobs: batch images equal single runs, manifest and checksums, bad jobs fail alone, cache eviction" PROPERTIES
    ENVIRONMENT "${HM_APP_TEST_ENV}" TIMEOUT 300 LABELS "apps")
endif()
# Issue 21: hm_parity (agreeing devices pass, an impossible rule fails naming the pair, a corpus,
# missing scenes). The strict case needs SwiftShader, an implementation that differs from Mesa.
if(TARGET hm_parity AND HM_PYTHON3)
  # Without the SwiftShader device (turned off explicitly, and so listed in tiers-off.txt) the
  # strict case has no second implementation to fail against.
  set(hm_parity_swiftshader "")
  if("vulkan-swiftshader" IN_LIST HM_TEST_BACKENDS)
    set(hm_parity_swiftshader swiftshader)
  else()
    list(APPEND hm_tiers_off "case hm_parity strict (needs the vulkan-swiftshader device)")
  endif()
  add_test(NAME "hm_parity: agreeing devices pass, an impossible tolerance fails naming the pair, corpus, missing scene"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/hm_parity_test.sh $<TARGET_FILE:hm_parity> ${CMAKE_BINARY_DIR}/test-output/hm_parity
                   ${hm_parity_swiftshader})
  set_tests_properties("hm_parity: agreeing devices pass, an impossible tolerance fails naming the pair, corpus, missing scene" PROPERTIES
    ENVIRONMENT "${HM_APP_TEST_ENV};HM_SWIFTSHADER_ICD=${HM_SWIFTSHADER_ICD}" TIMEOUT 300 LABELS "apps")
endif()
# Issue 33: hm_compare's failure paths (usage, files refused before a browser starts, and in
# Chromium: a file the Sample Viewer cannot load, one that hangs it, the browser always shut down).
if(TARGET hm_compare AND HM_PYTHON3)
  add_test(NAME "hm_compare: usage errors, refused files named before any browser, the Sample Viewer's bad and hanging files bounded, browser gone"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/hm_compare_test.sh $<TARGET_FILE:hm_compare> ${PROJECT_SOURCE_DIR}/apps/compare
                   ${CMAKE_BINARY_DIR}/test-output/hm_compare)
  set_tests_properties("hm_compare: usage errors, refused files named before any browser, the Sample Viewer's bad and hanging files bounded, browser gone"
    PROPERTIES ENVIRONMENT "${HM_APP_TEST_ENV}" TIMEOUT 300 LABELS "apps" SKIP_RETURN_CODE 77)
endif()
# Issue 21: the himalaya Python module (python/), imported from the build tree, on lavapipe.
if(TARGET hm_render AND NOT TARGET hm_python)
  hm_tier_missing(python "the himalaya Python module is not built (python3-dev, pybind11-dev)")
endif()
if(TARGET hm_python)
  add_test(NAME "python: himalaya.Renderer images equal hm_render's, analytic background, scene handles, errors as exceptions [vulkan]"
           COMMAND ${HM_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_himalaya.py)
  set_tests_properties("python: himalaya.Renderer images equal hm_render's, analytic background, scene handles, errors as exceptions [vulkan]"
    PROPERTIES ENVIRONMENT "HM_TEST_BACKEND=vulkan;PYTHONPATH=${HM_PYTHON_DIR};HM_RENDER=$<TARGET_FILE:hm_render>;${HM_APP_TEST_ENV}"
    TIMEOUT 300 LABELS "python;vulkan")
  # python3 -m himalaya.dask_render on a local cluster of 2 workers (Debian's python3-distributed).
  execute_process(COMMAND ${HM_PYTHON_EXECUTABLE} -c "import distributed" RESULT_VARIABLE hm_no_distributed OUTPUT_QUIET ERROR_QUIET)
  if(hm_no_distributed EQUAL 0)
    add_test(NAME "python: dask_render on a local cluster of 2 workers: sharded, dead worker replaced and retried, bounded retries [vulkan]"
             COMMAND ${HM_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_dask_render.py)
    set_tests_properties("python: dask_render on a local cluster of 2 workers: sharded, dead worker replaced and retried, bounded retries [vulkan]"
      PROPERTIES ENVIRONMENT "PYTHONPATH=${HM_PYTHON_DIR};HM_RENDER=$<TARGET_FILE:hm_render>;${HM_APP_TEST_ENV}" TIMEOUT 300 LABELS "python;vulkan")
  else()
    hm_tier_missing(dask "python3-distributed not found")
  endif()
endif()
# Issue 19: the house style (.clang-format) holds for every tracked C++ file.
find_program(HM_CLANG_FORMAT clang-format)
if(HM_CLANG_FORMAT)
  add_test(NAME "format: every C++ file follows .clang-format" COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
  set_tests_properties("format: every C++ file follows .clang-format" PROPERTIES TIMEOUT 300 LABELS "style")
else()
  hm_tier_missing(format "clang-format not found")
endif()

# Issue 36: the harness's own honesty. A case whose name holds every character Catch's spec
# parser treats specially must run; a spec that matches nothing must fail (WILL_FAIL); and the
# ran-versus-registered check must fail on a case that did not run.
add_executable(hm_harness_selftest support/harness_selftest.cpp)
target_include_directories(hm_harness_selftest PRIVATE support)
target_link_libraries(hm_harness_selftest PRIVATE hm_catch_main Catch2::Catch2)
hm_add_catch_tests(hm_harness_selftest)
add_test(NAME "harness: an Unsupported rhi::Error escaping a case is a skip naming the feature, any other error a failure"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/support/unsupported_probe.sh $<TARGET_FILE:hm_harness_selftest>)
set_tests_properties("harness: an Unsupported rhi::Error escaping a case is a skip naming the feature, any other error a failure"
                     PROPERTIES LABELS "device-free")
add_test(NAME "harness: a spec that matches no case fails" COMMAND hm_harness_selftest "no case has this name" -w NoTests)
set_tests_properties("harness: a spec that matches no case fails" PROPERTIES WILL_FAIL TRUE LABELS "device-free")
add_test(NAME "harness: the ran-versus-registered check fails on a registered case that did not run"
         COMMAND ${HM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_test_ran.py --self-test)
set_tests_properties("harness: the ran-versus-registered check fails on a registered case that did not run" PROPERTIES LABELS "device-free")

file(WRITE ${CMAKE_BINARY_DIR}/tiers-off.txt "")
foreach(t ${hm_tiers_off})
  file(APPEND ${CMAKE_BINARY_DIR}/tiers-off.txt "${t}\n")
endforeach()
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test-output/xdg-runtime)

# A backend's own tests (its library, its private seams), where its folder has them:
# rhi_<name>/tests.cmake, read here so that hm_register_case and the test-case flags apply.
foreach(hm_backend ${HM_BACKENDS})
  if(TARGET hm_rhi_${hm_backend} AND EXISTS ${PROJECT_SOURCE_DIR}/rhi_${hm_backend}/tests.cmake)
    include(${PROJECT_SOURCE_DIR}/rhi_${hm_backend}/tests.cmake)
  endif()
endforeach()

# CI time (2 cores): the Catch test-case sources compile at -Og -g1 instead of the build type's
# flags (-O2 -g for RelWithDebInfo: 7.1 s against 3.6 s for tests/renderer/ibl_test.cpp here).
# Their own code is assertions and scene set-up; what runs long in a test is the renderer, the
# drivers and tests/support (harness, image comparison, references), which keep the build's
# flags, as do the fuzz targets. -g1 keeps line tables for backtraces. HM_TEST_CASE_FLAGS= (empty)
# compiles them like the rest.
set(HM_TEST_CASE_FLAGS "-Og;-g1" CACHE STRING "Compile options for the test-case sources (not tests/support, not the fuzzers)")
function(hm_test_case_flags dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t ${targets})
    get_target_property(type ${t} TYPE)
    if(NOT type STREQUAL "EXECUTABLE")
      continue()
    endif()
    get_target_property(srcs ${t} SOURCES)
    get_target_property(src_dir ${t} SOURCE_DIR)
    foreach(s ${srcs})
      if(NOT IS_ABSOLUTE "${s}")
        set(s "${src_dir}/${s}")
      endif()
      if(s MATCHES "\\.cpp$" AND NOT s MATCHES "/tests/support/")
        set_source_files_properties(${s} TARGET_DIRECTORY ${t} PROPERTIES COMPILE_OPTIONS "${HM_TEST_CASE_FLAGS}")
      endif()
    endforeach()
  endforeach()
endfunction()
if(HM_TEST_CASE_FLAGS AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  foreach(dir ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/scene)
    hm_test_case_flags(${dir})
  endforeach()
endif()
