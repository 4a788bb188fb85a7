# Each module's tests are the *_test.cpp files of tests/<module>/.
file(GLOB core_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cpp)
file(GLOB render_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*_test.cpp)
file(GLOB noise_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/noise/*_test.cpp)
file(GLOB postproc_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/postproc/*_test.cpp)
file(GLOB validation_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validation/*_test.cpp)
file(GLOB display_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/display/*_test.cpp)
file(GLOB mocks_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mocks/*_test.cpp)
file(GLOB apps_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*_test.cpp)

celestim_add_test(
  MODULE core
  SRCS ${core_test_sources}
  LINK_LIBS celestim::core opencv_imgcodecs)

celestim_add_test(
  MODULE render
  SRCS ${render_test_sources}
  LINK_LIBS celestim::render opencv_imgproc opencv_imgcodecs)

# Concurrent Render calls again, with the renderer compiled under AddressSanitizer: two threads
# on one Renderer must not touch each other's frame state.
add_executable(celestim_render_asan_tests ${CELESTIM_RENDER_SOURCES}
                                          ${CMAKE_CURRENT_SOURCE_DIR}/render/concurrent_render_test.cpp)
target_compile_options(celestim_render_asan_tests PRIVATE -fsanitize=address -fno-omit-frame-pointer)
target_link_options(celestim_render_asan_tests PRIVATE -fsanitize=address)
target_link_libraries(celestim_render_asan_tests PRIVATE celestim::core embree TBB::tbb spdlog::spdlog
                      opencv_imgproc GTest::gtest_main celestim_flags)
gtest_discover_tests(celestim_render_asan_tests TEST_PREFIX "render/asan." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS render)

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

celestim_add_test(
  MODULE apps
  SRCS ${apps_test_sources}
  LINK_LIBS opencv_imgcodecs opencv_imgproc)
add_dependencies(celestim_apps_tests celestim celestim-fake-gige)

# Modules whose tests are listed in their own folder.
foreach(module camera_drivers calibration mission dataset hil)
  add_subdirectory(${module})
endforeach()
