# The real-time runner on the robot (`otsv run`): sources, robot links (simulator, UDP,
# none), the threaded pipeline with its safety rules, and the recorder.
otsv_add_library(runner
  INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/include"
  SOURCES
    src/capability.cc
    src/clock.cc
    src/modes.cc
    src/pipeline.cc
    src/recorder.cc
    src/robot_link.cc
    src/sim_link.cc
    src/source.cc
    src/udp.cc
  DEPS otsv::base otsv::io otsv::doors otsv::pathfollow otsv::person otsv::sim opencv_core nlohmann_json::nlohmann_json
       Threads::Threads
  PRIVATE_DEPS otsv::datasets otsv::image opencv_imgproc opencv_videoio fmt::fmt)
