# Readers for the public data sets, and the simulator in sim/.
otsv_add_library(datasets
  INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/include"
  SOURCES
    src/data_root.cc
    src/image_files.cc
    src/otb_sequence.cc
    src/place_pairs.cc
    src/text_util.cc
    src/vpr_corridor.cc
    src/yolo_folder.cc
  DEPS otsv::base otsv::image opencv_core
  PRIVATE_DEPS OpenImageIO::OpenImageIO fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(otsv_datasets PRIVATE
  OTSV_DEFAULT_DATA_ROOT="${OTSV_DEFAULT_DATA_ROOT}")

# The simulator: offscreen OpenGL through OSMesa, cameras, worlds (datasets/sim).
otsv_add_library(sim
  INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/sim/include"
  SOURCES
    sim/src/contact_sheet.cc
    sim/src/door.cc
    sim/src/door_db.cc
    sim/src/person.cc
    sim/src/person_sequence.cc
    sim/src/ground.cc
    sim/src/omni_camera.cc
    sim/src/pinhole_camera.cc
    sim/src/renderer.cc
    sim/src/robot.cc
    sim/src/scenario.cc
    sim/src/scenario_corridor_doors.cc
    sim/src/scenario_people.cc
    sim/src/scenario_outdoor.cc
    sim/src/sensor.cc
    sim/src/session.cc
    sim/src/sim_camera.cc
    sim/src/teach_run.cc
    sim/src/textures.cc
    sim/src/wide_camera.cc
    sim/src/world.cc
    sim/src/world_file.cc
  DEPS otsv::base otsv::io opencv_core Eigen3::Eigen
  PRIVATE_DEPS opencv_imgproc opencv_imgcodecs PkgConfig::OSMesa fmt::fmt
               nlohmann_json::nlohmann_json GeographicLib::GeographicLib)
