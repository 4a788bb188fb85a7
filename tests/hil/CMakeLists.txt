# Tests of hil: protocol, server and clients, runner on the noise-only and mock benches.
file(GLOB hil_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# The fake GigE Vision bench runs in its own program: it enters a private network namespace
# before any test starts (tests/camera_drivers/private_network.h), which the server tests and
# the CLI runs of the other program do not need.
list(FILTER hil_test_sources EXCLUDE REGEX "fake_gige_bench_test\\.cpp$")
celestim_add_test(
  MODULE hil
  SRCS ${hil_test_sources}
  LINK_LIBS celestim::hil celestim::validation celestim::calibration opencv_imgproc
            opencv_imgcodecs)
target_compile_definitions(celestim_hil_tests PRIVATE CELESTIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(celestim_hil_tests celestim)

add_executable(celestim_hil_gige_tests fake_gige_bench_test.cpp
                                       ../camera_drivers/private_network.cpp)
target_include_directories(celestim_hil_gige_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/camera_drivers)
target_link_libraries(
  celestim_hil_gige_tests PRIVATE celestim::hil celestim::validation opencv_calib3d
                                  opencv_imgcodecs GTest::gtest_main celestim_flags)
target_compile_definitions(celestim_hil_gige_tests PRIVATE CELESTIM_SHARED_DIR="${CELESTIM_SHARED_DIR}"
                           CELESTIM_BINARY="$<TARGET_FILE:celestim>")
add_dependencies(celestim_hil_gige_tests celestim)
gtest_discover_tests(celestim_hil_gige_tests TEST_PREFIX "hil/" DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS hil)
