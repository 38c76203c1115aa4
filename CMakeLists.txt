cmake_minimum_required(VERSION 3.18)
project(union_of_spheres VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(UOS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(UOS_BUILD_PYTHON "Build the pybind11 module" ON)
option(UOS_BUILD_BENCH "Build the benchmarks" ON)

list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)

add_subdirectory(native)
if(UOS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UOS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
