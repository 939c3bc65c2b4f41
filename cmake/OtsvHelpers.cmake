# Small helpers so each area's CMakeLists.txt stays a list of files.

set(OTSV_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)
set(OTSV_TEST_TIMEOUT_S 300)

# otsv_add_library(<name> SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
# A static library otsv_<name> whose public headers live under <area>/include.
function(otsv_add_library name)
  cmake_parse_arguments(ARG "" "INCLUDE_DIR" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  set(target otsv_${name})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(otsv::${name} ALIAS ${target})
  if(NOT ARG_INCLUDE_DIR)
    set(ARG_INCLUDE_DIR "${PROJECT_SOURCE_DIR}/core/include")
  endif()
  target_include_directories(${target} PUBLIC "${ARG_INCLUDE_DIR}")
  target_link_libraries(${target} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(${target} PRIVATE ${OTSV_WARNING_FLAGS})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# otsv_add_test(<name> SOURCES ... [DEPS ...])
# A GoogleTest binary registered test by test with ctest, each test labelled with the
# binary's name (`ctest -L io_test`). OTSV_TEST_TIMEOUT_S: each test's limit (the sanitizer
# builds raise it, cmake/Sanitizers.cmake).
function(otsv_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE otsv_test_main ${ARG_DEPS})
  target_compile_options(${name} PRIVATE ${OTSV_WARNING_FLAGS})
  gtest_discover_tests(${name}
    DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT ${OTSV_TEST_TIMEOUT_S} LABELS ${name} SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()
