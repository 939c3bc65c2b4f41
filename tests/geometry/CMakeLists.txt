otsv_add_test(geometry_test
  SOURCES homography_test.cc
  DEPS otsv::geometry Eigen3::Eigen)
