# The HIL runner (docs/hil.md): open-loop dataset runs and the closed-loop server, with stages
# from render, noise, display, camera drivers, mocks and calibration.
find_package(Threads REQUIRED)
# The wire protocol needs only core: the protocol fuzzer (tests/fuzz) links it alone.
celestim_add_library(
  NAME hil_protocol
  SRCS protocol.cpp
  PUBLIC_LINK_LIBS celestim::core nlohmann_json::nlohmann_json opencv_core
  PRIVATE_LINK_LIBS opencv_imgcodecs)
celestim_add_library(
  NAME hil
  SRCS bench.cpp
       client.cpp
       dataset_sink.cpp
       device_registry.cpp
       fake_gige_bench.cpp
       net.cpp
       monitored_devices.cpp
       open_loop.cpp
       postproc_stage.cpp
       run_monitor.cpp
       server.cpp
       stages.cpp
       timing.cpp
  PUBLIC_LINK_LIBS celestim::hil_protocol celestim::render celestim::noise celestim::postproc celestim::display celestim::mocks
                   celestim::camera_drivers celestim::calibration celestim::core
                   nlohmann_json::nlohmann_json
                   opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE_LINK_LIBS spdlog::spdlog Threads::Threads opencv_calib3d)

# The operator console (docs/console.md): HTTP on cpp-httplib, the page embedded in the binary.
set(console_page_files ${CMAKE_CURRENT_SOURCE_DIR}/console_page/console.html
                       ${CMAKE_CURRENT_SOURCE_DIR}/console_page/console.js
                       ${CMAKE_CURRENT_SOURCE_DIR}/console_page/console.css)
celestim_embed_files(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/console_page.cpp NAMESPACE celestim
                     FUNCTION ConsolePageFile HEADER hil/console_page.h FILES ${console_page_files})
celestim_add_library(
  NAME hil_console
  SRCS console.cpp ${CMAKE_CURRENT_BINARY_DIR}/console_page.cpp
  PUBLIC_LINK_LIBS celestim::hil
  PRIVATE_LINK_LIBS PkgConfig::HTTPLIB spdlog::spdlog opencv_imgproc opencv_imgcodecs Threads::Threads)
