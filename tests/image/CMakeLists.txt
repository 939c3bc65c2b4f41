otsv_add_test(image_io_test
  SOURCES image_io_test.cc
  DEPS otsv::image opencv_imgproc)

otsv_add_test(graph_segmentation_test
  SOURCES graph_segmentation_test.cc
  DEPS otsv::image opencv_imgproc opencv_ximgproc)
