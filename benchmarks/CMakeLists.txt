# Google Benchmark micro-benchmarks (not run by ctest: timings are not tests).
add_executable(klt_benchmark klt_benchmark.cc)
target_link_libraries(klt_benchmark PRIVATE otsv::klt otsv::image benchmark::benchmark
                      opencv_video opencv_imgproc)

add_executable(sim_benchmark sim_benchmark.cc)
target_link_libraries(sim_benchmark PRIVATE otsv::sim benchmark::benchmark opencv_core)

add_executable(person_benchmark person_benchmark.cc)
target_link_libraries(person_benchmark PRIVATE otsv::person otsv::sim otsv::io otsv::image benchmark::benchmark
                      opencv_core)

add_executable(doors_benchmark doors_benchmark.cc)
target_link_libraries(doors_benchmark PRIVATE otsv::doors otsv::sim benchmark::benchmark opencv_core)
