# otsv/reports: the figures of `otsv report` (scripts/plots.py over fixture result folders),
# the shard/merge identities and the metric regression checker.
otsv_add_test(report_plots_test
  SOURCES report_plots_test.cc
  DEPS otsv::reports opencv_imgcodecs opencv_core)
target_compile_definitions(report_plots_test PRIVATE OTSV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
otsv_add_test(shard_merge_test
  SOURCES shard_merge_test.cc
  DEPS otsv::eval)
otsv_add_test(regression_check_test
  SOURCES regression_check_test.cc
  DEPS otsv::reports)
target_compile_definitions(regression_check_test PRIVATE OTSV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The metric regression check of CI: runs the quick evals of reports/baselines.json (a few
# minutes on 2 cores; the data-root ones only when ../shared/data is there) and fails when a
# metric is worse than its baseline beyond its tolerance.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME metric_regression
  COMMAND "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/scripts/regression"
          --otsv "$<TARGET_FILE:otsv>" --out "${CMAKE_BINARY_DIR}/regression")
set_tests_properties(metric_regression PROPERTIES LABELS regression TIMEOUT 900)
