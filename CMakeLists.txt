cmake_minimum_required(VERSION 3.25)
project(celestim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CELESTIM_WERROR "Treat compiler warnings as errors" OFF)
option(CELESTIM_BUILD_TESTS "Build the test suite" ON)
option(CELESTIM_BUILD_BENCH "Build the benchmarks" ON)
# Reference data (shape models, mission images) used by some tests; they skip when it is absent.
set(CELESTIM_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Reference data directory")

include(cmake/CelestimHelpers.cmake)

# Every dependency is a Debian package (scripts/packages.txt).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(glfw3 3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(X11 REQUIRED)

add_subdirectory(core)
add_subdirectory(render)
add_subdirectory(noise)
add_subdirectory(postproc)
add_subdirectory(validation)
add_subdirectory(display)
add_subdirectory(mocks)
add_subdirectory(apps)

if(CELESTIM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CELESTIM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

message(STATUS "celestim ${PROJECT_VERSION}: build type ${CMAKE_BUILD_TYPE}, Werror ${CELESTIM_WERROR}, "
               "tests ${CELESTIM_BUILD_TESTS}, bench ${CELESTIM_BUILD_BENCH}")
