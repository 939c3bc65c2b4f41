# Evals and benches: one Run<Eval>(options) -> result each, called by the otsv CLI.
otsv_add_library(eval
  INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/include"
  SOURCES src/output.cc src/csv_reader.cc src/klt_bench.cc src/merge.cc src/pathfollow.cc src/pathfollow_corridor.cc
          src/pathfollow_grief.cc src/tracking_metrics.cc src/person.cc src/person_baselines.cc src/person_sim.cc
          src/door_dataset.cc src/doors.cc src/doors_summary.cc src/doors_corridor.cc src/doors_open.cc src/parallel.cc
  DEPS otsv::base otsv::klt otsv::image otsv::datasets otsv::pathfollow otsv::person otsv::sim otsv::doors
       nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt opencv_video opencv_tracking opencv_imgproc opencv_features2d Threads::Threads
               GeographicLib::GeographicLib)
