# hdrcast: plays Radiance RGBE frame sequences to browsers as tone-mapped MJPEG.
cmake_minimum_required(VERSION 3.25)
project(hdrcast VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(HDRCAST_SANITIZE "" CACHE STRING "Sanitizers to build with: address,undefined or thread (empty: none)")
option(HDRCAST_BUILD_TESTS "Build hdrcast_tests" ON)
option(HDRCAST_BUILD_BENCH "Build hdrcast_bench" ON)

include(cmake/warnings.cmake)
include(cmake/options.cmake)
include(cmake/dependencies.cmake)

add_subdirectory(core)
add_subdirectory(server)
if(HDRCAST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HDRCAST_BUILD_BENCH)
  add_subdirectory(bench)
endif()
