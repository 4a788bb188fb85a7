# Calibration of the bench: geometric (ChArUco, phase shifting), photometric, pre-warp, files.
# See docs/calibration.md. Tests drive it with the mocks; the library itself does not link them.
find_package(OpenCV 4 REQUIRED COMPONENTS calib3d aruco)
celestim_add_library(
  NAME calibration
  SRCS calibration_file.cpp
       geometric.cpp
       patterns.cpp
       plot_axes.cpp
       photometric.cpp
       prewarp.cpp
       quality.cpp
  PUBLIC_LINK_LIBS celestim::display celestim::camera_drivers celestim::core opencv_core
                   opencv_imgproc
  PRIVATE_LINK_LIBS opencv_calib3d opencv_aruco opencv_imgcodecs nlohmann_json::nlohmann_json)
