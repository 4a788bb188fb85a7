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

# celestim_add_test(MODULE module SRCS ... LINK_LIBS ...)
# One GoogleTest executable per module; CTest names are "<module>/<Suite>.<Test>".
function(celestim_add_test)
  cmake_parse_arguments(ARG "" "MODULE" "SRCS;LINK_LIBS" ${ARGN})
  set(target celestim_${ARG_MODULE}_tests)
  add_executable(${target} ${ARG_SRCS})
  # Shared test helpers are included as "tests/support/<file>.h".
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARG_LINK_LIBS} GTest::gmock GTest::gtest_main
                                          celestim_flags)
  target_compile_definitions(
    ${target} PRIVATE CELESTIM_SHARED_DIR="${CELESTIM_SHARED_DIR}"
                      CELESTIM_BINARY="$<TARGET_FILE:celestim>")
  gtest_discover_tests(${target} TEST_PREFIX "${ARG_MODULE}/" DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${ARG_MODULE})
endfunction()
