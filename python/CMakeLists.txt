# The Python module `affordflow` (pybind11, the system Python 3 and its numpy). The package is
# assembled in ${CMAKE_BINARY_DIR}/python/affordflow: the pure-Python files copied from
# python/affordflow and the compiled part `_affordflow`, so that PYTHONPATH=build/python imports
# it from the build tree; `cmake --install` puts the same package in Python's site directory.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)

set(python_sources src/module.cpp src/convert.cpp src/graph_api.cpp src/python_nodes.cpp)
set(python_definitions)
set(python_libraries affordflow::engine affordflow::all_nodes affordflow::io_algorithms
                     affordflow::perception_algorithms)
if(TARGET affordflow_features_algorithms AND TARGET affordflow_learning_algorithms AND
   TARGET affordflow_sim)
  # The algorithms called directly: features, learning and the simulator.
  list(APPEND python_sources src/algorithms.cpp src/learning_api.cpp)
  list(APPEND python_libraries affordflow::features_algorithms affordflow::learning_algorithms
              affordflow::sim)
  list(APPEND python_definitions AFFORDFLOW_PY_ALGORITHMS)
endif()

# NO_EXTRAS: no link-time optimisation (it doubled the link time; the work is in the static
# libraries, which are not LTO objects anyway).
pybind11_add_module(_affordflow NO_EXTRAS ${python_sources})
target_include_directories(_affordflow PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
                                               ${PROJECT_SOURCE_DIR}/nodes ${PROJECT_SOURCE_DIR}/sim)
target_include_directories(_affordflow SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(_affordflow PRIVATE ${python_libraries} nlohmann_json::nlohmann_json
                                          ${OpenCV_LIBS} affordflow_warnings)
target_compile_definitions(_affordflow PRIVATE AFFORDFLOW_VERSION="${PROJECT_VERSION}"
                                               ${python_definitions})
set(python_package_dir ${CMAKE_BINARY_DIR}/python/affordflow)
set_target_properties(_affordflow PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${python_package_dir})

# The pure-Python part, copied on every build (a file edited in python/affordflow is picked up
# without reconfiguring).
file(GLOB python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/affordflow/*.py)
set(python_copies)
foreach(f ${python_files})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${python_package_dir}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${python_package_dir}/${name}
                     DEPENDS ${f})
  list(APPEND python_copies ${python_package_dir}/${name})
endforeach()
add_custom_target(affordflow_python ALL DEPENDS _affordflow ${python_copies})

if(NOT AFFORDFLOW_PYTHON_INSTALL_DIR)
  # Relative to the install prefix: Debian's python3 looks in PREFIX/lib/python3.X/dist-packages
  # (/usr/local/lib/python3.11/dist-packages is on its path); other Pythons in site-packages.
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
            "import sys, sysconfig; v = '%d.%d' % sys.version_info[:2]; print('lib/python' + v + ('/dist-packages' if 'deb_system' in sysconfig.get_scheme_names() else '/site-packages'))"
    OUTPUT_VARIABLE AFFORDFLOW_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
install(TARGETS _affordflow LIBRARY DESTINATION ${AFFORDFLOW_PYTHON_INSTALL_DIR}/affordflow)
install(FILES ${python_files} DESTINATION ${AFFORDFLOW_PYTHON_INSTALL_DIR}/affordflow)

if(AFFORDFLOW_BUILD_TESTS)
  # The pytest suite, against the package in the build tree and this build's CLI.
  add_test(NAME python_api
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
                   AFFORDFLOW_CLI=$<TARGET_FILE:affordflow> AFFORDFLOW_BUILD_DIR=${CMAKE_BINARY_DIR}
                   ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   --ignore=${CMAKE_CURRENT_SOURCE_DIR}/tests/examples ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_api PROPERTIES LABELS python TIMEOUT 900)
  if(TARGET affordflow_learning_nodes AND TARGET affordflow_feature_nodes AND TARGET affordflow_sim_nodes)
    # The examples on the run of the main experiment's test (tests/CMakeLists.txt): its dataset
    # and saved models.
    add_test(NAME python_examples
             COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
                     AFFORDFLOW_EXAMPLE_RUN=${CMAKE_BINARY_DIR}/test_work/main_experiment/run
                     ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/examples
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python_examples PROPERTIES LABELS python TIMEOUT 900
                                                    FIXTURES_REQUIRED main_experiment_model)
  endif()
endif()
