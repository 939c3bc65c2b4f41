otsv_add_test(klt_test
  SOURCES pyramid_test.cc feature_selector_test.cc tracker_test.cc
  DEPS otsv::klt otsv::image opencv_imgproc opencv_video)
otsv_add_test(klt_no_alloc_test
  SOURCES no_alloc_test.cc
  DEPS otsv::klt otsv::image)
