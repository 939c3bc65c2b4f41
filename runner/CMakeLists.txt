# The real-time runner on the robot (`otsv run`): sources, robot links (simulator, UDP,
# ROS 1 with -DOTSV_WITH_ROS=ON, none), the threaded pipeline with its safety rules, and the
# recorder.
if(OTSV_WITH_ROS)
  set(ros_source)
  set(ros_deps PkgConfig::ROS)
else()
  set(ros_source src/ros_disabled.cc)
  set(ros_deps)
endif()
otsv_add_library(runner
  INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/include"
  SOURCES
    src/capability.cc
    src/clock.cc
    src/modes.cc
    src/pipeline.cc
    src/recorder.cc
    src/robot_link.cc
    src/ros_messages.cc
    ${ros_source}
    src/sim_link.cc
    src/source.cc
    src/udp.cc
  DEPS otsv::base otsv::io otsv::doors otsv::pathfollow otsv::person otsv::sim opencv_core nlohmann_json::nlohmann_json
       Threads::Threads
  PRIVATE_DEPS otsv::datasets otsv::image opencv_imgproc opencv_videoio fmt::fmt ${ros_deps})

if(OTSV_WITH_ROS)
  # The ROS node is C++17: Debian's ROS 1 messages (gencpp 0.6) use
  # std::allocator<void>::rebind, which C++20 removed. Its headers here are C++17 too.
  add_library(otsv_runner_ros OBJECT src/ros_node.cc)
  set_target_properties(otsv_runner_ros PROPERTIES CXX_STANDARD 17 POSITION_INDEPENDENT_CODE ON)
  target_include_directories(otsv_runner_ros PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/include")
  target_link_libraries(otsv_runner_ros PRIVATE otsv::base otsv::io opencv_core fmt::fmt PkgConfig::ROS)
  target_compile_options(otsv_runner_ros PRIVATE ${OTSV_WARNING_FLAGS})
  target_sources(otsv_runner PRIVATE $<TARGET_OBJECTS:otsv_runner_ros>)
endif()
