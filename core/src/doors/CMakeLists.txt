# The shipped weights are compiled in (default_weights.h); editing a .json re-runs CMake.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/default_weights_calibrated.json" OTSV_DOOR_WEIGHTS_CALIBRATED)
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/default_weights_uncalibrated.json" OTSV_DOOR_WEIGHTS_UNCALIBRATED)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/default_weights_calibrated.json"
  "${CMAKE_CURRENT_SOURCE_DIR}/default_weights_uncalibrated.json")
configure_file(default_weights.cc.in "${CMAKE_CURRENT_BINARY_DIR}/default_weights.cc" @ONLY)

otsv_add_library(doors
  SOURCES lines.cc door_model.cc cues.cc weights.cc adaboost.cc boosted_trees.cc detector.cc tracker.cc color_model.cc open_door.cc
          floor_calibration.cc
          "${CMAKE_CURRENT_BINARY_DIR}/default_weights.cc"
  DEPS otsv::base otsv::geometry otsv::image otsv::klt opencv_core Eigen3::Eigen
  PRIVATE_DEPS opencv_imgproc nlohmann_json::nlohmann_json fmt::fmt)
