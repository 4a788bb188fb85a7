# tests of camera_drivers: the Aravis backend against the fake GigE Vision camera (in-process and
# as a process that is killed), the V4L2 backend against the fake V4L2 device, pixel unpacking.
# GigE Vision tests run in a private network namespace (private_network.h).
set(camera_drivers_test_sources
    gige_camera_test.cpp gige_fault_test.cpp pixel_unpack_test.cpp private_network.cpp
    v4l2_camera_test.cpp)
celestim_add_test(
  MODULE camera_drivers
  SRCS ${camera_drivers_test_sources}
  LINK_LIBS celestim::camera_drivers celestim::mocks opencv_imgcodecs opencv_imgproc)
target_compile_definitions(celestim_camera_drivers_tests
                           PRIVATE CELESTIM_FAKE_GIGE="$<TARGET_FILE:celestim-fake-gige>")
add_dependencies(celestim_camera_drivers_tests celestim-fake-gige)

# The fault tests again, with the driver and the fakes compiled under AddressSanitizer (leak
# checking on): a vanished camera must not crash or leak.
set(asan_sources ${CELESTIM_CAMERA_DRIVERS_SOURCES}
    ${PROJECT_SOURCE_DIR}/mocks/fake_gige_camera.cpp ${PROJECT_SOURCE_DIR}/mocks/fake_v4l2_device.cpp
    gige_fault_test.cpp private_network.cpp v4l2_camera_test.cpp)
add_executable(celestim_camera_drivers_asan_tests ${asan_sources})
target_include_directories(celestim_camera_drivers_asan_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(celestim_camera_drivers_asan_tests PRIVATE -fsanitize=address
                                                                  -fno-omit-frame-pointer -g)
target_link_options(celestim_camera_drivers_asan_tests PRIVATE -fsanitize=address)
target_link_libraries(
  celestim_camera_drivers_asan_tests
  PRIVATE celestim::core opencv_core opencv_imgproc opencv_imgcodecs PkgConfig::ARAVIS
          PkgConfig::LIBV4L2 GTest::gtest_main celestim_flags)
target_compile_definitions(
  celestim_camera_drivers_asan_tests PRIVATE CELESTIM_FAKE_GIGE="$<TARGET_FILE:celestim-fake-gige>"
                                             CELESTIM_SHARED_DIR="${CELESTIM_SHARED_DIR}")
add_dependencies(celestim_camera_drivers_asan_tests celestim-fake-gige)
gtest_discover_tests(
  celestim_camera_drivers_asan_tests
  TEST_PREFIX "camera_drivers/asan."
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS camera_drivers ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")
