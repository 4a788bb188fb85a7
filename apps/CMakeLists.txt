add_executable(celestim main.cpp)
target_link_libraries(celestim PRIVATE celestim::core celestim::render CLI11::CLI11 spdlog::spdlog
                                       celestim_flags)
