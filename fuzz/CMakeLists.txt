# libFuzzer targets, one per parser (README, "Developers"). Configured only with
# -DOTSV_BUILD_FUZZERS=ON under clang, which also instruments every library (root
# CMakeLists.txt); scripts/fuzz builds them into build-fuzz/ and runs them.
include(targets.cmake)

set(OTSV_FUZZ_TARGETS
    yolo_labels otb_rects otb_result grief_pairs grief_angles logged_run teach_db
    door_weights world_file udp_message image door_db)
foreach(target IN LISTS OTSV_FUZZ_TARGETS)
  add_executable(${target}_fuzzer ${target}_fuzzer.cc)
  target_link_libraries(${target}_fuzzer PRIVATE otsv_fuzz_targets)
  target_compile_options(${target}_fuzzer PRIVATE ${OTSV_WARNING_FLAGS})
  target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(fuzzers)
list(TRANSFORM OTSV_FUZZ_TARGETS APPEND _fuzzer OUTPUT_VARIABLE _fuzzer_binaries)
add_dependencies(fuzzers ${_fuzzer_binaries})
