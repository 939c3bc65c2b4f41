# The runner: fault injection on the pipeline, the UDP protocol, the recorder under
# SIGKILL, the sources, and the closed loop with the simulator against eval pathfollow.
otsv_add_test(runner_test
  SOURCES fakes.cc pipeline_test.cc recorder_test.cc ros_messages_test.cc sources_test.cc udp_test.cc
  DEPS otsv::runner otsv::io otsv::image opencv_videoio)
otsv_add_test(runner_sim_test
  SOURCES closed_loop_test.cc
  DEPS otsv::runner otsv::eval)
otsv_add_test(runner_cli_test
  SOURCES cli_run_test.cc
  DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(runner_cli_test PRIVATE OTSV_BINARY="$<TARGET_FILE:otsv>"
                           $<$<BOOL:${OTSV_WITH_ROS}>:OTSV_WITH_ROS_BUILD>)
add_dependencies(runner_cli_test otsv)
if(OTSV_WITH_ROS)
  # The ROS node against a master of the test's own (rosmaster, Debian's python3-rosmaster).
  if(NOT OTSV_ROSMASTER)
    message(FATAL_ERROR "OTSV_WITH_ROS: the ROS tests need rosmaster (Debian package python3-rosmaster)")
  endif()
  # The test's own publishers and subscribers are C++17, as the ROS node
  # (runner/CMakeLists.txt): ROS 1's messages do not build as C++20.
  add_library(runner_ros_test_node OBJECT ros_test_node.cc)
  set_target_properties(runner_ros_test_node PROPERTIES CXX_STANDARD 17)
  target_link_libraries(runner_ros_test_node PRIVATE otsv::runner PkgConfig::ROS)
  otsv_add_test(runner_ros_test
    SOURCES fakes.cc ros_test.cc $<TARGET_OBJECTS:runner_ros_test_node>
    DEPS otsv::runner otsv::io PkgConfig::ROS)
  target_compile_definitions(runner_ros_test PRIVATE OTSV_ROSMASTER="${OTSV_ROSMASTER}")
endif()
