# tests of dataset
celestim_add_test(
  MODULE dataset
  SRCS viewpoint_test.cpp dataset_config_test.cpp generator_test.cpp slurm_test.cpp
  LINK_LIBS celestim::dataset opencv_imgcodecs)
# The SIGKILL and Slurm tests run the celestim command.
add_dependencies(celestim_dataset_tests celestim)
