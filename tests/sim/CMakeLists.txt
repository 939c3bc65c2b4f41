otsv_add_test(sim_test
  SOURCES
    door_db_test.cc
    door_test.cc
    person_sequence_test.cc
    person_test.cc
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
    world_file_test.cc
    world_test.cc
  DEPS otsv::sim otsv::datasets otsv::io otsv::klt otsv::image opencv_imgproc opencv_objdetect)
# The shipped world files (datasets/sim/worlds) are read from the source tree.
target_compile_definitions(sim_test PRIVATE OTSV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
