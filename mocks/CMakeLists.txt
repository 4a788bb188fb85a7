celestim_add_library(
  NAME mocks
  SRCS mock_display.cpp
  PUBLIC_LINK_LIBS celestim::display celestim::core opencv_core)
