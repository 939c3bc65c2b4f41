otsv_add_test(sim_test
  SOURCES
    ground_test.cc
    omni_camera_test.cc
    outdoor_scenario_test.cc
    renderer_test.cc
    robot_test.cc
    scenario_test.cc
    sensor_test.cc
    teach_run_test.cc
    textures_test.cc
    wide_camera_test.cc
    world_test.cc
  DEPS otsv::sim otsv::io otsv::klt otsv::image opencv_imgproc)
