# Subcommand groups live in *_commands.cpp and register themselves (apps/command_registry.h).
file(GLOB command_group_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_commands.cpp)
add_executable(celestim main.cpp ${command_group_sources})
target_link_libraries(celestim PRIVATE celestim::core celestim::render celestim::validation celestim::noise celestim::postproc celestim::display CLI11::CLI11 spdlog::spdlog
                                       celestim_flags)
# Layer 2 and 3 modules, linked when they define a library.
foreach(module camera_drivers mocks calibration mission dataset hil)
  if(TARGET celestim_${module})
    target_link_libraries(celestim PRIVATE celestim::${module})
  endif()
endforeach()
