# libFuzzer harnesses for every reader of outside bytes (configure with CELESTIM_FUZZ=ON and
# clang; `scripts/dev fuzz` builds and runs them on the seeds of make_corpus.py). The libraries
# they link are compiled with ASan, UBSan and coverage instrumentation (cmake/CelestimHelpers.cmake).
function(celestim_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN} celestim_flags)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND CELESTIM_FUZZERS ${name})
  set(CELESTIM_FUZZERS ${CELESTIM_FUZZERS} PARENT_SCOPE)
endfunction()

celestim_add_fuzzer(config_json_fuzzer celestim::core)
celestim_add_fuzzer(mesh_fuzzer celestim::core)
celestim_add_fuzzer(pvl_fuzzer celestim::mission_readers)
celestim_add_fuzzer(mission_image_fuzzer celestim::mission_readers)
celestim_add_fuzzer(protocol_fuzzer celestim::hil_protocol)
celestim_add_fuzzer(spice_fuzzer celestim::spice)
add_custom_target(fuzzers DEPENDS ${CELESTIM_FUZZERS})
