otsv_add_library(geometry
  SOURCES homography.cc
  DEPS Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres)
