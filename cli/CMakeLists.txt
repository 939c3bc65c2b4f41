# The one otsv binary: a subcommand table (main.cc) and one file per group. The binary goes
# to the top of the build tree, so that users run build/otsv.
add_executable(otsv
  main.cc
  bench_commands.cc
  calib_commands.cc
  doors_commands.cc
  eval_commands.cc
  merge_command.cc
  eval_person_command.cc
  report_commands.cc
  run_commands.cc
  sim_commands.cc
  sim_doors_db_command.cc
  sim_person_command.cc
  version_command.cc)
target_link_libraries(otsv PRIVATE
  otsv::base otsv::datasets otsv::eval otsv::reports otsv::sim otsv::runner
  CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json Eigen3::Eigen opencv_core
  # `otsv version` reads the Ceres, OpenImageIO and GeographicLib versions from their headers.
  Ceres::ceres OpenImageIO::OpenImageIO GeographicLib::GeographicLib)
target_compile_options(otsv PRIVATE ${OTSV_WARNING_FLAGS})
target_compile_definitions(otsv PRIVATE OTSV_VERSION="${PROJECT_VERSION}")
set_target_properties(otsv PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
target_compile_definitions(otsv PRIVATE OTSV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
