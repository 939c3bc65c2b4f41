# OTSV_SANITIZE: build everything with sanitizers (scripts/sanitize, README "Developers").
#
#   -DOTSV_SANITIZE=                   # default: no sanitizer
#   -DOTSV_SANITIZE=address,undefined  # AddressSanitizer (with LeakSanitizer) + UBSan
#   -DOTSV_SANITIZE=thread             # ThreadSanitizer
#
# The code is built -O1 -g -fno-omit-frame-pointer (readable stacks, tolerable speed) and
# every report ends the process (-fno-sanitize-recover=all), so a report fails its test.
# The runtime options and suppression files are compiled into every executable
# (cmake/sanitizers/options.cc), so the binaries behave the same under ctest, under the
# build-time gtest_discover_tests, as child processes of tests and when run by hand; the
# ASAN_OPTIONS / UBSAN_OPTIONS / LSAN_OPTIONS / TSAN_OPTIONS environment variables still
# override them.

set(OTSV_SANITIZE "" CACHE STRING "Sanitizers: empty, address,undefined or thread")
set_property(CACHE OTSV_SANITIZE PROPERTY STRINGS "" "address,undefined" "thread")

if(OTSV_SANITIZE STREQUAL "")
  return()
endif()
if(NOT OTSV_SANITIZE MATCHES "^(address,undefined|thread)$")
  message(FATAL_ERROR
    "OTSV_SANITIZE='${OTSV_SANITIZE}': expected empty, 'address,undefined' or 'thread'")
endif()

set(_otsv_sanitize ${OTSV_SANITIZE})
if(OTSV_SANITIZE MATCHES "undefined")
  # GCC leaves float-to-integer conversions out of range out of "undefined"; they are UB too.
  # (Float division by zero is not: it gives inf or NaN by IEEE 754, which the code uses.)
  string(APPEND _otsv_sanitize ",float-cast-overflow")
endif()
set(_otsv_sanitize_flags -fsanitize=${_otsv_sanitize} -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g)
# After CMAKE_CXX_FLAGS_<CONFIG> on the command line, so -O1 replaces the build type's -O.
add_compile_options(${_otsv_sanitize_flags})
add_link_options(-fsanitize=${_otsv_sanitize})

# Sanitized code runs several times slower (ThreadSanitizer 5-15 times).
set(OTSV_TEST_TIMEOUT_S 1200)

# The default runtime options, linked into every executable defined after this point.
set(_otsv_sanitizer_dir "${CMAKE_CURRENT_LIST_DIR}/sanitizers")
add_library(otsv_sanitizer_options OBJECT "${_otsv_sanitizer_dir}/options.cc")
target_compile_definitions(otsv_sanitizer_options PRIVATE
  OTSV_SANITIZER_SUPPRESSIONS_DIR="${_otsv_sanitizer_dir}")
link_libraries($<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,EXECUTABLE>:otsv_sanitizer_options>)
message(STATUS "otsv: sanitizers ${OTSV_SANITIZE}")
