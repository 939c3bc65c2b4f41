# The one otsv binary: a subcommand table (main.cc) and one file per group. The binary goes
# to the top of the build tree, so that users run build/otsv.
add_executable(otsv
  main.cc
  bench_commands.cc
  eval_commands.cc
  report_commands.cc
  run_commands.cc
  sim_commands.cc
  version_command.cc)
target_link_libraries(otsv PRIVATE
  otsv::base otsv::datasets otsv::eval otsv::reports
  CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json Eigen3::Eigen opencv_core)
target_compile_options(otsv PRIVATE ${OTSV_WARNING_FLAGS})
target_compile_definitions(otsv PRIVATE OTSV_VERSION="${PROJECT_VERSION}")
# `otsv version` prints the Ceres and OpenImageIO versions from their headers; the binary
# does not need their libraries, so take their include folders only. Drop the compiler's own
# folders (/usr/include): given again with -I or -isystem they break #include_next.
set(version_include_dirs "")
foreach(dep Ceres::ceres OpenImageIO::OpenImageIO)
  get_target_property(dirs ${dep} INTERFACE_INCLUDE_DIRECTORIES)
  if(dirs)
    list(APPEND version_include_dirs ${dirs})
  endif()
endforeach()
list(REMOVE_DUPLICATES version_include_dirs)
if(CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
  list(REMOVE_ITEM version_include_dirs ${CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES})
endif()
if(version_include_dirs)
  set_property(SOURCE version_command.cc APPEND PROPERTY INCLUDE_DIRECTORIES
    ${version_include_dirs})
endif()
set_target_properties(otsv PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
