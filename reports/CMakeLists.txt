# Static HTML reports over eval/bench output folders (`otsv report`).
otsv_add_library(reports
  INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/include"
  SOURCES src/html_report.cc src/plots.cc src/regression.cc
  DEPS otsv::base otsv::eval nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt)
