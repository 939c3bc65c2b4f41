otsv_add_test(person_test
  SOURCES
    affine_motion_test.cc
    bsfs_sim_test.cc
    control_test.cc
    face_detector_test.cc
    segmentation_test.cc
    stereo_disparity_test.cc
  DEPS otsv::person otsv::sim otsv::image opencv_imgproc)
otsv_add_test(person_eval_test
  SOURCES person_eval_test.cc tracking_metrics_test.cc
  DEPS otsv::eval otsv::sim otsv::datasets opencv_imgproc)
