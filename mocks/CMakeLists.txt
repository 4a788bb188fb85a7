# Mock display, mock camera, synthetic optics of the bench, fake devices (GigE Vision camera,
# V4L2 device): every *.cpp of this folder. Tools built on them live in mocks/tools/.
file(GLOB mocks_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
celestim_add_library(
  NAME mocks
  SRCS ${mocks_sources}
  PUBLIC_LINK_LIBS celestim::display celestim::camera_drivers celestim::noise celestim::core
                   opencv_core opencv_imgproc
  PRIVATE_LINK_LIBS PkgConfig::ARAVIS)

# celestim-fake-gige: the fake GigE Vision camera as a process of its own (fault tests kill it).
add_executable(celestim-fake-gige tools/fake_gige_main.cpp)
target_link_libraries(celestim-fake-gige PRIVATE celestim::mocks CLI11::CLI11 celestim_flags)
