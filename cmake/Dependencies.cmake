# Every find_package of the project, in one place. All of these come from Debian bookworm
# packages installed by scripts/setup; each gives an imported target.

find_package(OpenCV 4.6 REQUIRED
             COMPONENTS core imgproc imgcodecs video videoio features2d calib3d objdetect ximgproc tracking)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)               # Eigen3::Eigen
find_package(Ceres 2.1 REQUIRED)                          # Ceres::ceres
find_package(OpenImageIO 2.4 REQUIRED)                    # OpenImageIO::OpenImageIO
find_package(GeographicLib 2.1 REQUIRED)                  # cmake/FindGeographicLib.cmake
find_package(CLI11 2.1 REQUIRED)                          # CLI11::CLI11
find_package(nlohmann_json 3.11 REQUIRED)                 # nlohmann_json::nlohmann_json
find_package(fmt 9 REQUIRED)                              # fmt::fmt (GCC 12 has no std::format)
find_package(Threads REQUIRED)                            # Threads::Threads
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMesa REQUIRED IMPORTED_TARGET osmesa)  # PkgConfig::OSMesa (offscreen GL)
if(OTSV_WITH_ROS)
  # PkgConfig::ROS; Debian's ROS 1 (roscpp 1.15) ships pkg-config files beside its catkin
  # CMake configs, and these need no catkin workspace.
  pkg_check_modules(ROS REQUIRED IMPORTED_TARGET roscpp sensor_msgs nav_msgs geometry_msgs)
  # rosmaster runs the ROS tests' master (tests/runner/ros_test.cc).
  find_program(OTSV_ROSMASTER rosmaster)
endif()

if(OTSV_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED)                       # GTest::gtest, GTest::gmock
endif()
if(OTSV_BUILD_BENCHMARKS)
  find_package(benchmark 1.7 REQUIRED)                    # benchmark::benchmark
endif()
