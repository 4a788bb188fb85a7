celestim_add_library(
  NAME display
  SRCS display_config.cpp
       display_show.cpp
       frame_marker.cpp
       glfw_display.cpp
       presentation.cpp
       x11_support.cpp
  PUBLIC_LINK_LIBS celestim::core opencv_core
  PRIVATE_LINK_LIBS glfw OpenGL::GL X11::X11 X11::Xext)
