otsv_add_library(base
  SOURCES atomic_file.cc error.cc json_file.cc memory.cc progress.cc
  DEPS nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt)
