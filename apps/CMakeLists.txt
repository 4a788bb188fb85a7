# Subcommand groups live in *_commands.cpp and register themselves (apps/command_registry.h).
add_executable(
  celestim calibrate_commands.cpp
           console_commands.cpp
           camera_commands.cpp
           dataset_commands.cpp
           display_commands.cpp
           hil_commands.cpp
           main.cpp
           mission_commands.cpp
           model_commands.cpp
           noise_commands.cpp
           postproc_commands.cpp
           render_commands.cpp
           spice_commands.cpp
           validate_commands.cpp)
target_link_libraries(
  celestim PRIVATE celestim::core celestim::render celestim::validation celestim::noise
                   celestim::postproc celestim::display celestim::camera_drivers celestim::mocks
                   celestim::calibration celestim::spice celestim::mission celestim::dataset celestim::hil celestim::hil_console
                   CLI11::CLI11 spdlog::spdlog celestim_flags)
