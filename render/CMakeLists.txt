set(render_sources
    adaptive_sampling.cpp
    exposure.cpp
    film.cpp
    frame_tracer.cpp
    job_runner.cpp
    label_writers.cpp
    line_scan.cpp
    lunar_reference.cpp
    photometric_models.cpp
    photometry.cpp
    psf.cpp
    radiometry.cpp
    renderer.cpp
    scene_builder.cpp
    stars.cpp
    surface_detail.cpp
    texture.cpp)
# The AddressSanitizer build of the concurrency test compiles these sources again.
list(TRANSFORM render_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE render_paths)
set(CELESTIM_RENDER_SOURCES ${render_paths} PARENT_SCOPE)
celestim_add_library(
  NAME render
  SRCS ${render_sources}
  PUBLIC_LINK_LIBS celestim::core opencv_core
  PRIVATE_LINK_LIBS embree TBB::tbb spdlog::spdlog opencv_imgproc)
