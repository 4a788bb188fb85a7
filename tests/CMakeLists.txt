# Every module's tests are the *_test.cpp files of tests/<module>/, one GoogleTest executable per
# module registered by celestim_add_test (cmake/CelestimHelpers.cmake); a module links only what
# its tests use. Variants (sources compiled again under AddressSanitizer, tests that need a
# process of their own) are registered the same way.
foreach(module core spice render noise postproc validation display mocks apps camera_drivers calibration
               mission dataset hil)
  file(GLOB ${module}_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
endforeach()

celestim_add_test(
  MODULE core
  SRCS ${core_test_sources}
  LINK_LIBS celestim::core opencv_imgcodecs)

celestim_add_test(
  MODULE spice
  SRCS ${spice_test_sources}
  LINK_LIBS celestim::spice)

celestim_add_test(
  MODULE render
  SRCS ${render_test_sources}
  LINK_LIBS celestim::render opencv_imgproc opencv_imgcodecs)

# Concurrent Render calls again, with the renderer compiled under AddressSanitizer: two threads
# on one Renderer must not touch each other's frame state.
celestim_add_test(
  MODULE render
  VARIANT asan
  ADDRESS_SANITIZER
  SRCS ${CELESTIM_RENDER_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/render/concurrent_render_test.cpp
  LINK_LIBS celestim::core embree TBB::tbb spdlog::spdlog opencv_imgproc)

celestim_add_test(
  MODULE noise
  SRCS ${noise_test_sources}
  LINK_LIBS celestim::noise opencv_imgproc opencv_imgcodecs TBB::tbb)

celestim_add_test(
  MODULE postproc
  SRCS ${postproc_test_sources}
  LINK_LIBS celestim::postproc celestim::render opencv_imgproc opencv_imgcodecs)

celestim_add_test(
  MODULE validation
  SRCS ${validation_test_sources}
  LINK_LIBS celestim::validation celestim::render opencv_imgproc)

celestim_add_test(
  MODULE display
  SRCS ${display_test_sources}
  LINK_LIBS celestim::display celestim::mocks opencv_imgproc opencv_imgcodecs)

celestim_add_test(
  MODULE mocks
  SRCS ${mocks_test_sources}
  LINK_LIBS celestim::mocks opencv_imgproc)

# The CLI tests run the celestim command and the fake GigE Vision camera process.
celestim_add_test(
  MODULE apps
  SRCS ${apps_test_sources}
  LINK_LIBS opencv_imgcodecs opencv_imgproc
  DEPENDS celestim celestim-fake-gige)

# The Aravis backend against the fake GigE Vision camera (in-process and as a process that is
# killed), the V4L2 backend against the fake V4L2 device, pixel unpacking. GigE Vision tests run
# in a private network namespace (camera_drivers/private_network.h).
set(fake_gige_definition CELESTIM_FAKE_GIGE="$<TARGET_FILE:celestim-fake-gige>")
celestim_add_test(
  MODULE camera_drivers
  SRCS ${camera_drivers_test_sources} ${CMAKE_CURRENT_SOURCE_DIR}/camera_drivers/private_network.cpp
  LINK_LIBS celestim::camera_drivers celestim::mocks opencv_imgcodecs opencv_imgproc
            PkgConfig::ARAVIS
  DEFINITIONS ${fake_gige_definition}
  DEPENDS celestim-fake-gige)

# The fault tests again, with the driver and the fakes compiled under AddressSanitizer (leak
# checking on): a vanished camera must not crash or leak.
celestim_add_test(
  MODULE camera_drivers
  VARIANT asan
  ADDRESS_SANITIZER
  SRCS ${CELESTIM_CAMERA_DRIVERS_SOURCES} ${PROJECT_SOURCE_DIR}/mocks/fake_gige_camera.cpp
       ${PROJECT_SOURCE_DIR}/mocks/fake_v4l2_device.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/camera_drivers/gige_fault_test.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/camera_drivers/private_network.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/camera_drivers/v4l2_camera_test.cpp
  LINK_LIBS celestim::core opencv_core opencv_imgproc opencv_imgcodecs PkgConfig::ARAVIS
            PkgConfig::LIBV4L2
  DEFINITIONS ${fake_gige_definition}
  DEPENDS celestim-fake-gige
  ENVIRONMENT ASAN_OPTIONS=detect_leaks=1)

# Calibration against the synthetic optics' ground truth (mocks link only here).
celestim_add_test(
  MODULE calibration
  SRCS ${calibration_test_sources}
  LINK_LIBS celestim::calibration celestim::mocks celestim::validation opencv_imgproc
            opencv_imgcodecs)

# Mission readers on self-written small and malformed files and on the real frames and models of
# the shared data (skipped when it is absent, unless required).
celestim_add_test(
  MODULE mission
  SRCS ${mission_test_sources}
  LINK_LIBS celestim::mission celestim::spice celestim::render PkgConfig::CFITSIO GDAL::GDAL opencv_imgcodecs
            opencv_imgproc)

# The SIGKILL and Slurm tests run the celestim command.
celestim_add_test(
  MODULE dataset
  SRCS ${dataset_test_sources}
  LINK_LIBS celestim::dataset opencv_imgcodecs
  DEPENDS celestim)

# hil: protocol, server and clients, the device registry, the runner on the noise-only and mock
# benches. The fake GigE Vision bench runs in a program of its own: it enters a private network
# namespace before any test starts, which the server tests and the CLI runs of the other program
# do not need.
list(FILTER hil_test_sources EXCLUDE REGEX "(fake_gige_bench|camera_reconnect|console_browser)_test\\.cpp$")
celestim_add_test(
  MODULE hil
  SRCS ${hil_test_sources}
  LINK_LIBS celestim::hil celestim::hil_console celestim::validation celestim::calibration
            PkgConfig::HTTPLIB opencv_imgproc opencv_imgcodecs
  DEPENDS celestim)
celestim_add_test(
  MODULE hil
  VARIANT gige
  SRCS ${CMAKE_CURRENT_SOURCE_DIR}/hil/fake_gige_bench_test.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/hil/camera_reconnect_test.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/camera_drivers/private_network.cpp
  LINK_LIBS celestim::hil celestim::validation opencv_calib3d opencv_imgcodecs
  DEFINITIONS ${fake_gige_definition}
  DEPENDS celestim celestim-fake-gige)
# The operator console in headless Chromium: a program of its own, in a private network
# namespace (only loopback: the browser cannot reach another host).
celestim_add_test(
  MODULE hil
  VARIANT browser
  SRCS ${CMAKE_CURRENT_SOURCE_DIR}/hil/console_browser_test.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/camera_drivers/private_network.cpp
  LINK_LIBS celestim::hil PkgConfig::HTTPLIB opencv_imgcodecs
  DEPENDS celestim)

# The Python package (python/): each tests/python/test_*.py file is one ctest running pytest with
# the build tree's package, the celestim command and the reference data. The examples they run
# live in examples/python/.
if(CELESTIM_BUILD_PYTHON)
  file(GLOB python_test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(test_file ${python_test_files})
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME python/${test_name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider --rootdir
                     ${CMAKE_CURRENT_SOURCE_DIR}/python ${test_file})
    set_tests_properties(
      python/${test_name}
      PROPERTIES LABELS python
                 ENVIRONMENT
                 "PYTHONPATH=${CMAKE_BINARY_DIR}/python;CELESTIM_EXE=$<TARGET_FILE:celestim>;CELESTIM_SHARED_DIR=${CELESTIM_SHARED_DIR};CELESTIM_BUILD_DIR=${CMAKE_BINARY_DIR};CELESTIM_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
