otsv_add_test(sim_test
  SOURCES renderer_test.cc
  DEPS otsv::sim opencv_imgproc)
