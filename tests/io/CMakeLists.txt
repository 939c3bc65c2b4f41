otsv_add_test(io_test
  SOURCES logged_run_test.cc teach_db_test.cc
  DEPS otsv::io)
