# Tests of the mission module: readers on self-written small and malformed files and on the real
# frames and models of the shared data (skipped when it is absent).
celestim_add_test(
  MODULE mission
  SRCS pvl_test.cpp
       readers_test.cpp
       observation_test.cpp
       reproduce_test.cpp
       fit_test.cpp
  LINK_LIBS celestim::mission celestim::render PkgConfig::CFITSIO GDAL::GDAL opencv_imgcodecs
            opencv_imgproc)
