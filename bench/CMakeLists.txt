add_executable(celestim_bench render_bench.cpp)
target_link_libraries(celestim_bench PRIVATE celestim::render benchmark::benchmark celestim_flags)

add_executable(celestim_sampling_table sampling_table.cpp)
target_link_libraries(celestim_sampling_table PRIVATE celestim::render celestim_flags)

add_executable(celestim_validation_bench validation_bench.cpp)
target_link_libraries(celestim_validation_bench PRIVATE celestim::validation celestim::render celestim_flags)

add_executable(celestim_noise_bench noise_bench.cpp)
target_link_libraries(celestim_noise_bench PRIVATE celestim::noise benchmark::benchmark TBB::tbb celestim_flags)

add_executable(celestim_postproc_bench postproc_bench.cpp)
target_link_libraries(celestim_postproc_bench PRIVATE celestim::postproc celestim::render benchmark::benchmark celestim_flags)

add_executable(celestim_display_bench display_bench.cpp)
target_link_libraries(celestim_display_bench PRIVATE celestim::display celestim_flags)
