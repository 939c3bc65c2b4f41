otsv_add_test(pathfollow_test
  SOURCES funnel_lane_test.cc roll_test.cc teach_replay_test.cc
  DEPS otsv::pathfollow otsv::sim opencv_imgproc)
