# drumbeat — event-recording DEM for rotating drums, with a separate analyzer.
# Dependency direction (docs/ARCHITECTURE.md): sim -> recorder_interface (event_sink.hpp) -> schema;
# analyzer -> schema (+ recorder: live sources, the query service's socket). The analyzer never
# links the simulator; tests/scripts/check_boundaries.py checks these directions.
cmake_minimum_required(VERSION 3.20)
project(drumbeat VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(DRUMBEAT_WERROR "Treat warnings as errors" OFF)
option(DRUMBEAT_BUILD_TESTS "Build the Catch2 test suites" ${PROJECT_IS_TOP_LEVEL})
option(DRUMBEAT_BUILD_BENCH "Build the benchmarks in tools/bench" ON)

include(cmake/Dependencies.cmake)
include(cmake/Warnings.cmake)
include(cmake/Native.cmake)
include(cmake/Stages.cmake)
include(cmake/Sanitizers.cmake)

# Where the shipped scenes live, for tests and --check defaults.
set(DRUMBEAT_SOURCE_DIR ${PROJECT_SOURCE_DIR})

add_subdirectory(schema)
add_subdirectory(recorder)
add_subdirectory(sim)
add_subdirectory(analyzer)
add_subdirectory(tools)
add_subdirectory(python)

if(DRUMBEAT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
