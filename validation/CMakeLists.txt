celestim_add_library(
  NAME validation
  SRCS metrics.cpp
  PUBLIC_LINK_LIBS celestim::core opencv_core
  PRIVATE_LINK_LIBS opencv_imgproc)
