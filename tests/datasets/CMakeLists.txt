otsv_add_test(datasets_test
  SOURCES
    otb_sequence_test.cc
    place_pairs_test.cc
    vpr_corridor_test.cc
    yolo_folder_test.cc
  DEPS otsv::datasets otsv::image)
