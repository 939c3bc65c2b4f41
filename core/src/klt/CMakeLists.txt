otsv_add_library(klt
  SOURCES feature_selector.cc tracker.cc
  DEPS otsv::image opencv_core
  PRIVATE_DEPS opencv_imgproc Eigen3::Eigen)
