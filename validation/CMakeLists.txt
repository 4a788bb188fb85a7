celestim_add_library(
  NAME validation
  SRCS metrics.cpp
       pipeline.cpp
       realism.cpp
       template_sources.cpp
  PUBLIC_LINK_LIBS celestim::core opencv_core
  PRIVATE_LINK_LIBS celestim::noise celestim::render opencv_imgproc TBB::tbb)
