celestim_add_test(
  MODULE core
  SRCS core/camera_model_test.cpp
       core/config_io_test.cpp
       core/corto_import_test.cpp
       core/image_io_test.cpp
       core/mesh_io_test.cpp
       core/mesh_test.cpp
       core/procedural_body_test.cpp
  LINK_LIBS celestim::core opencv_imgcodecs)

celestim_add_test(
  MODULE render
  SRCS render/lambert_sphere_test.cpp
       render/scene_precision_test.cpp
       render/corto_render_test.cpp
       render/render_features_test.cpp
       render/texture_test.cpp
       render/photometry_test.cpp
       render/sphere_intensity_test.cpp
       render/lunar_reference_test.cpp
       render/job_runner_test.cpp
       render/labels_test.cpp
  LINK_LIBS celestim::render opencv_imgproc opencv_imgcodecs)

celestim_add_test(
  MODULE noise
  SRCS noise/histogram_plot_test.cpp
       noise/kernels_test.cpp
       noise/noise_config_test.cpp
       noise/noise_pipeline_test.cpp
       noise/noise_runner_test.cpp
       noise/noise_steps_test.cpp
       noise/parameter_sampling_test.cpp
       noise/random_variates_test.cpp
       noise/sensor_model_test.cpp
  LINK_LIBS celestim::noise opencv_imgproc opencv_imgcodecs TBB::tbb)

celestim_add_test(
  MODULE postproc
  SRCS postproc/blobs_test.cpp
       postproc/labels_test.cpp
       postproc/pipeline_test.cpp
       postproc/rendered_sphere_test.cpp
       postproc/runner_test.cpp
       postproc/transform_test.cpp
  LINK_LIBS celestim::postproc celestim::render opencv_imgproc opencv_imgcodecs)

celestim_add_test(
  MODULE validation
  SRCS validation/metrics_test.cpp
       validation/pipeline_test.cpp
       validation/template_sources_test.cpp
  LINK_LIBS celestim::validation celestim::render opencv_imgproc)

celestim_add_test(
  MODULE display
  SRCS display/display_config_test.cpp
       display/frame_marker_test.cpp
       display/glfw_display_test.cpp
       display/presentation_test.cpp
  LINK_LIBS celestim::display celestim::mocks opencv_imgproc opencv_imgcodecs)

celestim_add_test(
  MODULE mocks
  SRCS mocks/mock_display_test.cpp
  LINK_LIBS celestim::mocks opencv_imgproc)

celestim_add_test(
  MODULE apps
  SRCS apps/cli_test.cpp
  LINK_LIBS opencv_imgcodecs opencv_imgproc)
add_dependencies(celestim_apps_tests celestim)
