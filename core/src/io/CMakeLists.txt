# The logged-run format (and, later, the teach database and weights files): one reader and
# one writer each, shared by the runner, the evals and the simulator.
otsv_add_library(io
  SOURCES logged_run.cc teach_db.cc
  DEPS otsv::base otsv::image opencv_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json fmt::fmt)
