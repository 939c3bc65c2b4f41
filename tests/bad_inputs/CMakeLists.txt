# The bad input table: one folder per kind of bad input under cases/, each run through the
# otsv binary by one test that checks the exact message, the exit code and that nothing in
# the output folder was lost (README, "Bad input table").
otsv_add_test(bad_inputs_test
  SOURCES bad_inputs_test.cc)
target_compile_definitions(bad_inputs_test PRIVATE OTSV_BINARY="$<TARGET_FILE:otsv>"
  OTSV_BAD_INPUTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/cases"
  OTSV_README="${PROJECT_SOURCE_DIR}/README.md")
add_dependencies(bad_inputs_test otsv)
