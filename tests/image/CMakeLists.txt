otsv_add_test(image_io_test
  SOURCES image_io_test.cc
  DEPS otsv::image opencv_imgproc)
