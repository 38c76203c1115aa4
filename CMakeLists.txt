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
option(UOS_SANITIZE "Build uos_core, the uos CLI and the C++ tests with AddressSanitizer and UBSan" OFF)
option(UOS_FUZZ "Also build the libFuzzer targets of native/fuzz (clang only; sanitizers on)" OFF)

# Sanitizers (scripts/test-sanitize.sh, scripts/fuzz.sh use build-sanitize/): uos_sanitize(t)
# adds them to a target's compile and link lines; with UOS_FUZZ the library also gets
# coverage instrumentation for libFuzzer (fuzzer-no-link; the fuzz executables link -fsanitize=fuzzer).
set(UOS_SANITIZE_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
if(UOS_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "UOS_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
function(uos_sanitize target)
  if(UOS_SANITIZE OR UOS_FUZZ)
    target_compile_options(${target} PRIVATE ${UOS_SANITIZE_FLAGS})
    target_link_options(${target} PRIVATE ${UOS_SANITIZE_FLAGS})
    if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
      # A third-party header's known false positive (oneTBB's concurrent_hash_map; see the
      # file). The path is relative to the compile folder so that ccache entries made in one
      # clone serve another (an absolute path in the flags would change every hash).
      file(RELATIVE_PATH ignorelist ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/native/fuzz/sanitizer-ignorelist.txt)
      target_compile_options(${target} PRIVATE -fsanitize-ignorelist=${ignorelist})
    endif()
  endif()
  if(UOS_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)

add_subdirectory(native)
if(UOS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UOS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
