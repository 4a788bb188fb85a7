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
option(CELESTIM_BUILD_PYTHON "Build the Python package (pybind11)" ON)
# Sanitizers for every celestim target, e.g. "address;undefined" (docs/architecture.md).
set(CELESTIM_SANITIZE "" CACHE STRING "Sanitizers to build with (address, undefined, ...)")
# libFuzzer harnesses for the input readers (tests/fuzz); needs clang, implies address;undefined.
option(CELESTIM_FUZZ "Build the libFuzzer harnesses (clang only)" OFF)
# Reference data (shape models, mission images) used by some tests; they skip when it is absent.
set(CELESTIM_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Reference data directory")

# The Python extension links the static module libraries into a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(cmake/CelestimHelpers.cmake)
include(cmake/EmbedFiles.cmake)

# Every dependency is a Debian package (scripts/packages.txt).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF 2.7 REQUIRED)
find_package(glfw3 3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(X11 REQUIRED)
if(NOT X11_Xext_FOUND)
  # The display reads the X screen back through MIT-SHM (display/x11_support.h).
  message(FATAL_ERROR "libXext not found (Debian: apt-get install libxext-dev)")
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8>=0.8.26)
pkg_check_modules(LIBV4L2 REQUIRED IMPORTED_TARGET libv4l2)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(CFITSIO REQUIRED IMPORTED_TARGET cfitsio)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib>=0.11)
find_package(LibXml2 REQUIRED)
find_package(GDAL 3 REQUIRED)
if(CELESTIM_BUILD_PYTHON)
  # Debian's interpreter, which python3-numpy and python3-pytest serve, unless one is named: an
  # interpreter first on PATH (pyenv, a venv) may lack them.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)
  # Where `cmake --install` puts the package: Debian's site directory under the prefix
  # (/usr/local/lib/python3.X/dist-packages is on Debian's sys.path).
  set(CELESTIM_PYTHON_INSTALL_DIR
      "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
      CACHE STRING "Install folder of the Python package, relative to the prefix")
endif()

add_subdirectory(core)
add_subdirectory(spice)
add_subdirectory(render)
add_subdirectory(noise)
add_subdirectory(postproc)
add_subdirectory(validation)
add_subdirectory(display)
add_subdirectory(camera_drivers)
add_subdirectory(mocks)
add_subdirectory(calibration)
add_subdirectory(mission)
add_subdirectory(dataset)
add_subdirectory(hil)
add_subdirectory(apps)
if(CELESTIM_BUILD_PYTHON)
  add_subdirectory(python)
endif()
install(TARGETS celestim RUNTIME DESTINATION bin)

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
if(CELESTIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

message(STATUS "celestim ${PROJECT_VERSION}: build type ${CMAKE_BUILD_TYPE}, Werror ${CELESTIM_WERROR}, "
               "tests ${CELESTIM_BUILD_TESTS}, bench ${CELESTIM_BUILD_BENCH}, python ${CELESTIM_BUILD_PYTHON}, "
               "sanitize '${CELESTIM_SANITIZE}', fuzz ${CELESTIM_FUZZ}")
