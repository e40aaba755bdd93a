cmake_minimum_required(VERSION 3.18)
project(aerostab VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

add_compile_options(-Wall -Wextra)

option(AEROSTAB_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets (fuzz/, scripts/fuzz.sh): clang only. Every library gets
# coverage instrumentation and ASan+UBSan; only the fuzz_* executables link
# libFuzzer's main. make sanitize and make fuzz share one clang build with both
# options ON (scripts/sanitized_build.sh): the suite and the fuzz targets run
# the same instrumented objects, compiled once.
option(AEROSTAB_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(AEROSTAB_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "AEROSTAB_FUZZ needs clang (configure with CC=clang CXX=clang++)")
endif()
# AEROSTAB_WITH_SANITIZERS: the code is built with ASan + UBSan (either option);
# plugin/ and tests/ adapt the links and the host tests to it.
set(AEROSTAB_WITH_SANITIZERS OFF)
if(AEROSTAB_SANITIZE OR AEROSTAB_FUZZ)
  set(AEROSTAB_WITH_SANITIZERS ON)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AEROSTAB_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

option(AEROSTAB_BUILD_TESTS "Build the test suite" ON)

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc features2d calib3d imgcodecs video)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)

add_subdirectory(common)
add_subdirectory(media)
add_subdirectory(core)
add_subdirectory(plugin)
add_subdirectory(host)
add_subdirectory(eval)
if(AEROSTAB_FUZZ)
  add_subdirectory(fuzz)
endif()
# Micro-benchmarks of the core stages (bench/, target core_bench): optional,
# built only when Google Benchmark is found (Debian: libbenchmark-dev).
option(AEROSTAB_BUILD_BENCH "Build the core_bench micro-benchmarks when Google Benchmark is found" ON)
if(AEROSTAB_BUILD_BENCH AND NOT AEROSTAB_FUZZ)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: bench/core_bench is not built (Debian: libbenchmark-dev)")
  endif()
endif()
if(AEROSTAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
