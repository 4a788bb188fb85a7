celestim_add_library(
  NAME noise
  SRCS histogram_plot.cpp
       kernels.cpp
       noise_config.cpp
       noise_pipeline.cpp
       noise_runner.cpp
       noise_steps.cpp
       parameter_sampling.cpp
       poisson_table.cpp
       random_variates.cpp
       sensor_model.cpp
  PUBLIC_LINK_LIBS celestim::core opencv_core
  PRIVATE_LINK_LIBS opencv_imgproc opencv_imgcodecs TBB::tbb)
