celestim_add_library(
  NAME postproc
  SRCS blobs.cpp
       labels.cpp
       pipeline.cpp
       recovery.cpp
       resample.cpp
       runner.cpp
       transform.cpp
  PUBLIC_LINK_LIBS celestim::core opencv_core
  PRIVATE_LINK_LIBS opencv_imgproc opencv_imgcodecs)
