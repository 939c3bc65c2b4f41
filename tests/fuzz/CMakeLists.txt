# Every input a fuzzer found a fault with (tests/fuzz_regressions/<target>/), and the hand
# seeds (fuzz/seeds/<target>/), fed to the same targets as the fuzzers; in every build.
include("${PROJECT_SOURCE_DIR}/fuzz/targets.cmake")
otsv_add_test(fuzz_regressions_test
  SOURCES fuzz_regressions_test.cc
  DEPS otsv_fuzz_targets)
target_compile_definitions(fuzz_regressions_test PRIVATE
  OTSV_FUZZ_REGRESSIONS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../fuzz_regressions"
  OTSV_FUZZ_SEEDS_DIR="${PROJECT_SOURCE_DIR}/fuzz/seeds")
