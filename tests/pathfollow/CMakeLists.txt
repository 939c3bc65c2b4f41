otsv_add_test(pathfollow_test
  SOURCES funnel_lane_test.cc
  DEPS otsv::pathfollow)
