# Tests of calibration: against the synthetic optics' ground truth (mocks link only here).
file(GLOB calibration_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
celestim_add_test(
  MODULE calibration
  SRCS ${calibration_test_sources}
  LINK_LIBS celestim::calibration celestim::mocks celestim::validation opencv_imgproc
            opencv_imgcodecs)
