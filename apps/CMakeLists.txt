add_executable(celestim main.cpp)
target_link_libraries(celestim PRIVATE celestim::core celestim::render celestim::validation celestim::noise celestim::postproc celestim::display CLI11::CLI11 spdlog::spdlog
                                       celestim_flags)
