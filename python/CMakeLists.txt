# The Python package `celestim` (docs/python.md): the extension celestim._celestim (pybind11) and
# the package files, laid out in the build tree as build/python/celestim/ so that
# PYTHONPATH=build/python imports it, and installed by `cmake --install` into
# CELESTIM_PYTHON_INSTALL_DIR.
pybind11_add_module(
  _celestim MODULE module.cpp py_support.cpp bind_render.cpp bind_processing.cpp bind_runs.cpp)
target_include_directories(_celestim PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(_celestim PRIVATE CELESTIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(
  _celestim PRIVATE celestim::core celestim::render celestim::noise celestim::postproc
                    celestim::validation celestim::dataset celestim::spice celestim::hil
                    spdlog::spdlog celestim_flags)
set(package_dir ${CMAKE_BINARY_DIR}/python/celestim)
set_target_properties(_celestim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

# The pure-Python files beside the extension, copied whenever they change.
set(package_files __init__.py __init__.pyi spice.pyi py.typed)
set(copied_files)
foreach(file ${package_files})
  add_custom_command(
    OUTPUT ${package_dir}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/celestim/${file}
            ${package_dir}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/celestim/${file})
  list(APPEND copied_files ${package_dir}/${file})
endforeach()
add_custom_target(celestim_python_package ALL DEPENDS ${copied_files})
add_dependencies(_celestim celestim_python_package)

install(TARGETS _celestim LIBRARY DESTINATION ${CELESTIM_PYTHON_INSTALL_DIR}/celestim
        COMPONENT python)
list(TRANSFORM package_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/celestim/)
install(FILES ${package_files} DESTINATION ${CELESTIM_PYTHON_INSTALL_DIR}/celestim COMPONENT python)
