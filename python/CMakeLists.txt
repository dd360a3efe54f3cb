# The Python package `drumbeat` (docs/PYTHON.md): build/python/drumbeat/ holds __init__.py and the
# compiled core _core*.so, for /usr/bin/python3 (PYTHONPATH=build/python). Optional: without
# pybind11 (Debian pybind11-dev) and the Python headers (python3-dev) the rest still builds.
option(DRUMBEAT_BUILD_PYTHON "Build the Python module drumbeat (needs pybind11-dev, python3-dev)"
       ON)
if(NOT DRUMBEAT_BUILD_PYTHON)
  return()
endif()
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "drumbeat: Python module not built (needs pybind11-dev and python3-dev)")
  return()
endif()

set(_pkg ${CMAKE_BINARY_DIR}/python/drumbeat)
pybind11_add_module(drumbeat_python MODULE NO_EXTRAS src/module.cpp src/convert.cpp src/core_run.cpp
                    src/core_run_frames.cpp src/live_stream.cpp)
target_link_libraries(drumbeat_python PRIVATE drumbeat::analyzer fmt::fmt
                      nlohmann_json::nlohmann_json drumbeat_warnings)
set_target_properties(drumbeat_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${_pkg})
# The pure-Python part, copied next to the core whenever it changes.
file(GLOB _py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/drumbeat/*.py)
set(_copies)
foreach(_f ${_py})
  get_filename_component(_name ${_f} NAME)
  add_custom_command(OUTPUT ${_pkg}/${_name} COMMAND ${CMAKE_COMMAND} -E copy ${_f} ${_pkg}/${_name}
                     DEPENDS ${_f})
  list(APPEND _copies ${_pkg}/${_name})
endforeach()
add_custom_target(drumbeat_python_files ALL DEPENDS ${_copies})
add_dependencies(drumbeat_python drumbeat_python_files)
