# One helper per target kind, so that warnings and include paths are set in one place.

# Flags every celestim target compiles with: warnings (-Werror when CELESTIM_WERROR is ON), and no
# contraction of a*b+c into fused multiply-adds, so that procedural meshes and renders are the
# same bit for bit on machines with and without FMA.
add_library(celestim_flags INTERFACE)
target_compile_options(celestim_flags INTERFACE -ffp-contract=off)
target_compile_options(celestim_flags INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${CELESTIM_WERROR}>:-Werror>)
# GCC 12 reports false -Wrestrict positives inside std::string at -O3 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(celestim_flags INTERFACE -Wno-restrict)
endif()

# Sanitized builds: CELESTIM_SANITIZE lists sanitizers for every target; CELESTIM_FUZZ adds
# libFuzzer's coverage instrumentation (the harnesses link the fuzzer's main themselves). UBSan
# stops at its first report, so a fuzzer or the mutation run counts it as a crash.
if(CELESTIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CELESTIM_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  list(APPEND CELESTIM_SANITIZE address undefined)
  list(REMOVE_DUPLICATES CELESTIM_SANITIZE)
  target_compile_options(celestim_flags INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(CELESTIM_SANITIZE)
  list(JOIN CELESTIM_SANITIZE "," celestim_sanitizers)
  target_compile_options(celestim_flags INTERFACE -fsanitize=${celestim_sanitizers}
                         -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  target_link_options(celestim_flags INTERFACE -fsanitize=${celestim_sanitizers})
endif()

# celestim_add_library(NAME name SRCS ... [PUBLIC_LINK_LIBS ...] [PRIVATE_LINK_LIBS ...])
# Builds celestim_<name> (alias celestim::<name>). Headers are included as "<module>/<file>.h".
function(celestim_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;PUBLIC_LINK_LIBS;PRIVATE_LINK_LIBS" ${ARGN})
  set(target celestim_${ARG_NAME})
  add_library(${target} STATIC ${ARG_SRCS})
  add_library(celestim::${ARG_NAME} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_LINK_LIBS} PRIVATE ${ARG_PRIVATE_LINK_LIBS}
                                         celestim_flags)
endfunction()

# celestim_add_test(MODULE module [VARIANT name] SRCS ... LINK_LIBS ... [DEFINITIONS ...]
#                   [DEPENDS target ...] [ENVIRONMENT VAR=value ...] [ADDRESS_SANITIZER])
# One GoogleTest executable per module, celestim_<module>_tests, with CTest names
# "<module>/<Suite>.<Test>". A VARIANT is a second executable of the same module's tests
# (celestim_<module>_<variant>_tests, CTest names "<module>/<variant>.<Suite>.<Test>" for
# ADDRESS_SANITIZER builds, "<module>/<Suite>.<Test>" otherwise): e.g. sources compiled again
# under AddressSanitizer, or tests that must run in a process of their own.
function(celestim_add_test)
  cmake_parse_arguments(ARG "ADDRESS_SANITIZER" "MODULE;VARIANT"
                        "SRCS;LINK_LIBS;DEFINITIONS;DEPENDS;ENVIRONMENT" ${ARGN})
  set(target celestim_${ARG_MODULE}_tests)
  set(prefix "${ARG_MODULE}/")
  if(ARG_VARIANT)
    set(target celestim_${ARG_MODULE}_${ARG_VARIANT}_tests)
    if(ARG_ADDRESS_SANITIZER)
      set(prefix "${ARG_MODULE}/${ARG_VARIANT}.")
    endif()
  endif()
  add_executable(${target} ${ARG_SRCS})
  # Shared test helpers are included as "tests/support/<file>.h".
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARG_LINK_LIBS} GTest::gmock GTest::gtest_main
                                          celestim_flags)
  target_compile_definitions(
    ${target} PRIVATE CELESTIM_SHARED_DIR="${CELESTIM_SHARED_DIR}"
                      CELESTIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                      CELESTIM_BINARY="$<TARGET_FILE:celestim>" ${ARG_DEFINITIONS})
  if(ARG_ADDRESS_SANITIZER)
    target_compile_options(${target} PRIVATE -fsanitize=address -fno-omit-frame-pointer -g)
    target_link_options(${target} PRIVATE -fsanitize=address)
  endif()
  if(ARG_DEPENDS)
    add_dependencies(${target} ${ARG_DEPENDS})
  endif()
  set(properties LABELS ${ARG_MODULE})
  if(ARG_ENVIRONMENT)
    list(APPEND properties ENVIRONMENT "${ARG_ENVIRONMENT}")
  endif()
  gtest_discover_tests(${target} TEST_PREFIX "${prefix}" DISCOVERY_TIMEOUT 60
                       PROPERTIES ${properties})
endfunction()
