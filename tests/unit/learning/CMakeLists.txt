# Unit tests of the learning algorithms and nodes.
add_executable(learning_tests
  test_architectures.cpp
  test_dataset.cpp
  test_evaluation.cpp
  test_grnn.cpp
  test_hostile_files.cpp
  test_kmeans.cpp
  test_model.cpp
  test_nodes.cpp
  test_simd.cpp
  test_som.cpp
  test_svm.cpp
)
target_link_libraries(learning_tests PRIVATE affordflow::learning_algorithms affordflow::all_nodes
                                             GTest::gtest_main affordflow_warnings)
if(TARGET affordflow_sim)
  # The dataset assembly node and the simulator's executor (tool-poses from the simulator).
  target_sources(learning_tests PRIVATE test_experiment_nodes.cpp)
  target_link_libraries(learning_tests PRIVATE affordflow::sim)
endif()
gtest_discover_tests(learning_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)

# The CLI end to end (exit codes, messages, determinism).
add_test(NAME learn_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/learn_cli_test.sh $<TARGET_FILE:affordflow>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(learn_cli PROPERTIES TIMEOUT 300)

# Saved models read with NumPy alone and their predictions recomputed independently. Debian's
# python3 (python3-numpy), not whatever python3 comes first on PATH.
find_program(AFFORDFLOW_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(AFFORDFLOW_SYSTEM_PYTHON3 AND TARGET affordflow)
  add_test(NAME model_files_numpy
           COMMAND ${AFFORDFLOW_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/model_numpy_test.py
                   $<TARGET_FILE:affordflow>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(model_files_numpy PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
