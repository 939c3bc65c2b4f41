# otsv_fuzz_targets: the fuzz targets as functions (targets.h), linked by the libFuzzer
# binaries in fuzz/ and by the regression test in tests/fuzz/. Included from both.
if(NOT TARGET otsv_fuzz_targets)
  add_library(otsv_fuzz_targets STATIC "${CMAKE_CURRENT_LIST_DIR}/targets.cc")
  target_include_directories(otsv_fuzz_targets PUBLIC "${CMAKE_CURRENT_LIST_DIR}")
  target_link_libraries(otsv_fuzz_targets PUBLIC otsv::datasets otsv::io otsv::doors otsv::sim
                                                 otsv::runner otsv::image otsv::eval)
  target_compile_options(otsv_fuzz_targets PRIVATE ${OTSV_WARNING_FLAGS})
endif()
