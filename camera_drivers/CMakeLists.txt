# The bench camera: Camera interface (camera.h), Aravis backend (GigE Vision, USB3 Vision), V4L2.
celestim_add_library(
  NAME camera_drivers
  SRCS camera.cpp
  PUBLIC_LINK_LIBS celestim::core opencv_core)
