otsv_add_library(pathfollow
  SOURCES funnel_lane.cc replay.cc roll.cc teach.cc
  DEPS otsv::klt otsv::image otsv::io opencv_core Eigen3::Eigen
  PRIVATE_DEPS opencv_imgproc fmt::fmt)
