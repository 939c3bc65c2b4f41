otsv_add_library(image
  SOURCES graph_segmentation.cc image_io.cc pyramid.cc synthetic.cc
  DEPS otsv::base opencv_core
  PRIVATE_DEPS opencv_imgproc OpenImageIO::OpenImageIO fmt::fmt)
