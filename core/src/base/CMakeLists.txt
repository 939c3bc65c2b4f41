otsv_add_library(base
  SOURCES atomic_file.cc error.cc progress.cc
  PRIVATE_DEPS fmt::fmt)
