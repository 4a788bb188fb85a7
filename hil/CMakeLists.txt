# The HIL runner (docs/hil.md): open-loop dataset runs and the closed-loop server, with stages
# from render, noise, display, camera drivers, mocks and (when it is built) calibration.
find_package(Threads REQUIRED)
file(GLOB hil_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
celestim_add_library(
  NAME hil
  SRCS ${hil_sources}
  PUBLIC_LINK_LIBS celestim::render celestim::noise celestim::postproc celestim::display celestim::mocks
                   celestim::camera_drivers celestim::core nlohmann_json::nlohmann_json
                   opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE_LINK_LIBS spdlog::spdlog Threads::Threads)
if(TARGET celestim_calibration)
  target_link_libraries(celestim_hil PUBLIC celestim::calibration)
  target_compile_definitions(celestim_hil PUBLIC CELESTIM_HAVE_CALIBRATION=1)
endif()
