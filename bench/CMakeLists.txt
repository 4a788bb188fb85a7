add_executable(celestim_bench render_bench.cpp)
target_link_libraries(celestim_bench PRIVATE celestim::render benchmark::benchmark celestim_flags)

add_executable(celestim_sampling_table sampling_table.cpp)
target_link_libraries(celestim_sampling_table PRIVATE celestim::render celestim_flags)

add_executable(celestim_validation_bench validation_bench.cpp)
target_link_libraries(celestim_validation_bench PRIVATE celestim::mission celestim::validation celestim::render
                                                       celestim_flags)
target_compile_definitions(celestim_validation_bench PRIVATE CELESTIM_SHARED_DIR="${CELESTIM_SHARED_DIR}")

add_executable(celestim_noise_bench noise_bench.cpp)
target_link_libraries(celestim_noise_bench PRIVATE celestim::noise benchmark::benchmark TBB::tbb celestim_flags)

add_executable(celestim_postproc_bench postproc_bench.cpp)
target_link_libraries(celestim_postproc_bench PRIVATE celestim::postproc celestim::render benchmark::benchmark celestim_flags)

add_executable(celestim_display_bench display_bench.cpp)
target_link_libraries(celestim_display_bench PRIVATE celestim::display celestim_flags)

add_executable(celestim_camera_bench camera_bench.cpp)
target_link_libraries(celestim_camera_bench PRIVATE celestim::camera_drivers celestim::mocks celestim_flags)

add_executable(celestim_dataset_bench dataset_bench.cpp)
target_link_libraries(celestim_dataset_bench PRIVATE celestim::dataset celestim_flags)

add_executable(celestim_calibration_bench calibration_bench.cpp)
target_link_libraries(celestim_calibration_bench PRIVATE celestim::calibration celestim::mocks celestim_flags)

add_executable(celestim_model_bench model_bench.cpp)
target_link_libraries(celestim_model_bench PRIVATE celestim::core celestim_flags)

add_executable(celestim_hil_bench hil_bench.cpp)
target_link_libraries(celestim_hil_bench PRIVATE celestim::hil celestim::hil_console celestim::calibration
                                                 PkgConfig::HTTPLIB celestim_flags)

add_executable(celestim_mission_bench mission_bench.cpp)
target_link_libraries(celestim_mission_bench PRIVATE celestim::mission celestim_flags)
target_compile_definitions(celestim_mission_bench PRIVATE CELESTIM_SHARED_DIR="${CELESTIM_SHARED_DIR}")

add_executable(celestim_realism_bench realism_bench.cpp)
target_link_libraries(celestim_realism_bench PRIVATE celestim::mission celestim_flags)
target_compile_definitions(celestim_realism_bench PRIVATE CELESTIM_SHARED_DIR="${CELESTIM_SHARED_DIR}")

add_executable(celestim_spice_bench spice_bench.cpp)
target_link_libraries(celestim_spice_bench PRIVATE celestim::spice benchmark::benchmark celestim_flags)
target_compile_definitions(celestim_spice_bench PRIVATE CELESTIM_SHARED_DIR="${CELESTIM_SHARED_DIR}")

add_executable(celestim_floor_probe floor_probe.cpp)
target_link_libraries(celestim_floor_probe PRIVATE celestim::render celestim_flags)
target_compile_definitions(celestim_floor_probe PRIVATE CELESTIM_SHARED_DIR="${CELESTIM_SHARED_DIR}")
