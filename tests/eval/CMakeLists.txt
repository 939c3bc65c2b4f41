# otsv/eval: the output files every eval and bench writes.
otsv_add_test(eval_output_test
  SOURCES output_test.cc
  DEPS otsv::eval)
otsv_add_test(klt_bench_test
  SOURCES klt_bench_test.cc
  DEPS otsv::eval)
otsv_add_test(pathfollow_grief_test
  SOURCES pathfollow_grief_test.cc
  DEPS otsv::eval otsv::image)
otsv_add_test(pathfollow_runs_test
  SOURCES pathfollow_runs_test.cc
  DEPS otsv::eval otsv::io GeographicLib::GeographicLib)
otsv_add_test(pathfollow_corridor_test
  SOURCES pathfollow_corridor_test.cc
  DEPS otsv::eval otsv::sim opencv_imgproc)
