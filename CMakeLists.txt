cmake_minimum_required(VERSION 3.25)
project(otsv VERSION 0.1.0 LANGUAGES C CXX)

# Off-the-shelf vision: KLT tracking, funnel-lane path following, BSFS person following
# and door detection. See README.md for the layout and the two set-up commands.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OTSV_BUILD_TESTS "Build the GoogleTest suite" ON)
option(OTSV_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(OTSV_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only; see scripts/fuzz)" OFF)
option(OTSV_WITH_ROS "Build the runner's ROS 1 node (Debian's roscpp; `otsv run --ros-image`, `--robot ros`)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(Dependencies)
include(OtsvHelpers)
include(Sanitizers)

# The default data root is ../shared/data next to the repository (README, "Data").
set(OTSV_DEFAULT_DATA_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data")

if(OTSV_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# libFuzzer needs every library instrumented for coverage, and the fuzzers find memory
# errors and undefined behaviour only where ASan and UBSan are compiled in.
if(OTSV_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "OTSV_BUILD_FUZZERS needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(datasets)
add_subdirectory(eval)
add_subdirectory(runner)
add_subdirectory(reports)
add_subdirectory(cli)

if(OTSV_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(OTSV_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(OTSV_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
