# The Python package gtrs_bench: the scoring engine as an extension module
# (pybind11 over gtrs_core, gtrs_metrics and the vocabulary reader; no
# simulator, renderer or libtorch). Built into build/python/gtrs_bench, so
# PYTHONPATH=build/python imports it; `cmake --install` puts it under
# lib/python3/dist-packages.
find_package(pybind11 2.10 CONFIG REQUIRED)

pybind11_add_module(gtrs_python_engine MODULE engine_module.cc)
set_target_properties(gtrs_python_engine PROPERTIES
  OUTPUT_NAME _engine
  LIBRARY_OUTPUT_DIRECTORY ${GTRS_PYTHON_PACKAGE_DIR})
target_include_directories(gtrs_python_engine PRIVATE ${GTRS_ROOT})
# A shared module links the engine's static libraries: they are built
# position-independent (thread-locals then take the general-dynamic model).
set_target_properties(gtrs_core gtrs_metrics gtrs_planner_data PROPERTIES
  POSITION_INDEPENDENT_CODE ON)
target_link_libraries(gtrs_python_engine PRIVATE gtrs_metrics gtrs_core gtrs_planner_data)

# The package's Python files, copied next to the module at build time.
file(GLOB GTRS_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gtrs_bench/*.py)
foreach(src ${GTRS_PYTHON_SOURCES})
  get_filename_component(name ${src} NAME)
  configure_file(${src} ${GTRS_PYTHON_PACKAGE_DIR}/${name} COPYONLY)
endforeach()

install(TARGETS gtrs_python_engine LIBRARY DESTINATION lib/python3/dist-packages/gtrs_bench)
install(FILES ${GTRS_PYTHON_SOURCES} DESTINATION lib/python3/dist-packages/gtrs_bench)
