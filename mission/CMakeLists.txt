# Flown-mission images (docs/mission.md): readers for ISIS3, FITS, PDS3, PDS4 and TIFF/PNG
# frames, geometry from their metadata turned into celestim scenes, and the reproduction of a
# real image with the validation pipeline.
# The readers need only core: the fuzzers (tests/fuzz) link them without the renderer.
celestim_add_library(
  NAME mission_readers
  SRCS pvl.cpp
       gdal_raster.cpp
       isis_cube.cpp
       mission_image.cpp
       pds_fits_image.cpp
       keyword_geometry.cpp
       observation.cpp
  PUBLIC_LINK_LIBS celestim::core Eigen3::Eigen opencv_core nlohmann_json::nlohmann_json
  PRIVATE_LINK_LIBS PkgConfig::CFITSIO GDAL::GDAL LibXml2::LibXml2 opencv_imgproc opencv_imgcodecs)
# Geometry of a mission image from SPICE kernels (mission import --kernels).
celestim_add_library(
  NAME mission_kernels
  SRCS kernel_observation.cpp
  PUBLIC_LINK_LIBS celestim::mission_readers
  PRIVATE_LINK_LIBS celestim::spice)
celestim_add_library(
  NAME mission
  SRCS reproduce.cpp
       fit.cpp
  PUBLIC_LINK_LIBS celestim::mission_readers celestim::mission_kernels celestim::core celestim::render celestim::validation
                   celestim::noise Eigen3::Eigen opencv_core nlohmann_json::nlohmann_json
  PRIVATE_LINK_LIBS opencv_imgproc opencv_imgcodecs)
