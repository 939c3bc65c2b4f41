otsv_add_test(doors_test
  SOURCES lines_test.cc cues_test.cc weights_test.cc boosted_trees_test.cc detector_test.cc tracker_test.cc color_model_test.cc open_door_test.cc
          floor_calibration_test.cc
  DEPS otsv::doors otsv::sim opencv_imgproc)
otsv_add_test(eval_doors_test
  SOURCES eval_doors_test.cc
  DEPS otsv::eval otsv::doors otsv::image)
