add_executable(celestim_bench render_bench.cpp)
target_link_libraries(celestim_bench PRIVATE celestim::render benchmark::benchmark celestim_flags)
