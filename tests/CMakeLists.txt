# GoogleTest suite, one folder per area. Data-dependent tests skip with a message when the
# data root (../shared/data, or OTSV_DATA) is missing.
add_library(otsv_test_main STATIC test_main.cc test_util.cc)
target_include_directories(otsv_test_main PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(otsv_test_main PUBLIC GTest::gtest GTest::gmock otsv::datasets)

add_subdirectory(base)
add_subdirectory(image)
add_subdirectory(io)
add_subdirectory(klt)
add_subdirectory(pathfollow)
add_subdirectory(geometry)
add_subdirectory(doors)
add_subdirectory(datasets)
add_subdirectory(eval)
add_subdirectory(sim)
add_subdirectory(cli)
