# otsv/base: atomic output files, input errors, number parsing, progress lines.
otsv_add_test(base_test
  SOURCES atomic_file_test.cc error_test.cc json_file_test.cc memory_test.cc number_test.cc progress_test.cc
  DEPS otsv::base)
