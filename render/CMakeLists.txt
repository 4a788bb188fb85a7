celestim_add_library(
  NAME render
  SRCS film.cpp
       job_runner.cpp
       lunar_reference.cpp
       photometric_models.cpp
       photometry.cpp
       radiometry.cpp
       renderer.cpp
       scene_builder.cpp
       texture.cpp
  PUBLIC_LINK_LIBS celestim::core opencv_core
  PRIVATE_LINK_LIBS embree TBB::tbb spdlog::spdlog opencv_imgproc)
