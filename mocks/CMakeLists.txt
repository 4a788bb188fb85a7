# Mock display, mock camera, synthetic optics of the bench, fake devices (GigE Vision camera,
# V4L2 device). Tools built on them live in mocks/tools/.
celestim_add_library(
  NAME mocks
  SRCS fake_gige_camera.cpp
       fake_v4l2_device.cpp
       mock_camera.cpp
       mock_display.cpp
       synthetic_optics.cpp
  PUBLIC_LINK_LIBS celestim::display celestim::camera_drivers celestim::noise celestim::core
                   opencv_core opencv_imgproc
  PRIVATE_LINK_LIBS PkgConfig::ARAVIS)

# celestim-fake-gige: the fake GigE Vision camera as a process of its own (fault tests kill it).
add_executable(celestim-fake-gige tools/fake_gige_main.cpp)
target_link_libraries(celestim-fake-gige PRIVATE celestim::mocks CLI11::CLI11 celestim_flags)
