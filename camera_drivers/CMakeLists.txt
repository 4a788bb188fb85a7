# The bench camera: Camera interface (camera.h), Aravis backend (GigE Vision, USB3 Vision), V4L2
# backend behind a system-call seam (v4l2_system.h), and the options they open with
# (open_options.h). Cameras are chosen by id in the device registry (hil/device_registry.h).
set(camera_drivers_sources
    aravis_camera.cpp
    camera.cpp
    frame_pool.cpp
    gobject_release.cpp
    gvcp_probe.cpp
    pixel_unpack.cpp
    v4l2_camera.cpp
    v4l2_system.cpp)
# The AddressSanitizer build of the fault tests compiles these sources again.
list(TRANSFORM camera_drivers_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE
     camera_drivers_paths)
set(CELESTIM_CAMERA_DRIVERS_SOURCES ${camera_drivers_paths} PARENT_SCOPE)
celestim_add_library(
  NAME camera_drivers
  SRCS ${camera_drivers_sources}
  PUBLIC_LINK_LIBS celestim::core opencv_core
  PRIVATE_LINK_LIBS PkgConfig::ARAVIS PkgConfig::LIBV4L2 opencv_imgcodecs)
