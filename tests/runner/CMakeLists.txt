# The runner: fault injection on the pipeline, the UDP protocol, the recorder under
# SIGKILL, the sources, and the closed loop with the simulator against eval pathfollow.
otsv_add_test(runner_test
  SOURCES fakes.cc pipeline_test.cc recorder_test.cc sources_test.cc udp_test.cc
  DEPS otsv::runner otsv::io otsv::image opencv_videoio)
otsv_add_test(runner_sim_test
  SOURCES closed_loop_test.cc
  DEPS otsv::runner otsv::eval)
otsv_add_test(runner_cli_test
  SOURCES cli_run_test.cc
  DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(runner_cli_test PRIVATE OTSV_BINARY="$<TARGET_FILE:otsv>")
add_dependencies(runner_cli_test otsv)
