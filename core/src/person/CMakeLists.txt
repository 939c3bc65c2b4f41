otsv_add_library(person
  SOURCES affine_motion.cc bsfs.cc control.cc face_detector.cc segmentation.cc stereo_disparity.cc
  DEPS otsv::klt otsv::image otsv::io otsv::base opencv_core Eigen3::Eigen
  PRIVATE_DEPS opencv_imgproc opencv_objdetect)
