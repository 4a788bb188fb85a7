# celestim_dataset: datasets at scale (see docs/dataset.md and docs/architecture.md)
# The software version in dataset cards: PROJECT_VERSION and `git describe` at configure time.
execute_process(
  COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE CELESTIM_GIT_DESCRIBE
  OUTPUT_STRIP_TRAILING_WHITESPACE
  ERROR_QUIET)
celestim_add_library(
  NAME dataset
  SRCS dataset_config.cpp viewpoint.cpp generator.cpp assemble.cpp slurm.cpp
  PUBLIC_LINK_LIBS celestim::render celestim::noise celestim::postproc celestim::core
  PRIVATE_LINK_LIBS opencv_imgproc spdlog::spdlog)
set_source_files_properties(
  assemble.cpp PROPERTIES COMPILE_DEFINITIONS
  "CELESTIM_VERSION=\"${PROJECT_VERSION}\";CELESTIM_GIT_DESCRIBE=\"${CELESTIM_GIT_DESCRIBE}\"")
