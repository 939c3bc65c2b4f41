# otsv/reports: the figures of `otsv report` (scripts/plots.py over fixture result folders),
# the shard/merge identities and the metric regression checker.
otsv_add_test(report_plots_test
  SOURCES report_plots_test.cc
  DEPS otsv::reports)
target_compile_definitions(report_plots_test PRIVATE OTSV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
otsv_add_test(shard_merge_test
  SOURCES shard_merge_test.cc
  DEPS otsv::eval)
