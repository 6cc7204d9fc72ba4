# The Python module (issue 21): himalaya (python/himalaya/, pure Python) over _himalaya (pybind11,
# himalaya_module.cpp), assembled in <build>/python/himalaya so that PYTHONPATH=<build>/python
# imports it (the tests do). Debian's python3 (not another one on PATH): pybind11-dev and
# python3-numpy / python3-distributed are its packages.
set(HM_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the himalaya module is built for (Debian's python3)")
set(Python3_EXECUTABLE ${HM_PYTHON_EXECUTABLE})
find_package(Python3 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(WARNING "the himalaya Python module is not built: needs python3-dev and pybind11-dev (scripts/setup.sh installs them)")
  return()
endif()
set(HM_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "where the himalaya package is assembled")
pybind11_add_module(_himalaya MODULE himalaya_module.cpp)
# libstb named here, as hm_render does, so it precedes the static draco on the link line: otherwise
# stbi_* resolves to draco's bundled tiny_gltf_utils.o, which brings draco's tinygltf along and
# load_gltf refuses to parse (scene/CMakeLists.txt).
target_link_libraries(_himalaya PRIVATE hm_frontend ${HM_STB_LIBRARY})
set_target_properties(_himalaya PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${HM_PYTHON_DIR}/himalaya)
file(GLOB hm_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/himalaya/*.py)
set(hm_python_copies)
foreach(src ${hm_python_sources})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${HM_PYTHON_DIR}/himalaya/${name} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${HM_PYTHON_DIR}/himalaya/${name}
                     DEPENDS ${src} COMMENT "himalaya/${name}")
  list(APPEND hm_python_copies ${HM_PYTHON_DIR}/himalaya/${name})
endforeach()
add_custom_target(hm_python ALL DEPENDS ${hm_python_copies} _himalaya)
