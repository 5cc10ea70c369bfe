add_executable(sim_tests
  test_camera.cpp
  test_tools.cpp
  test_physics.cpp
  test_table_actions.cpp
  test_table_scene.cpp
  test_thesis_tools.cpp
)
if(TARGET affordflow_learning_algorithms AND TARGET affordflow_scene_algorithms)
  target_sources(sim_tests PRIVATE test_table_cleaning.cpp)  # the behaviour (table_cleaning.h)
endif()
# The thesis's tool set is read through the node area's loaders (tool_loading.h).
target_link_libraries(sim_tests PRIVATE affordflow::sim affordflow_sim_nodes GTest::gtest_main
                                        affordflow_warnings)
gtest_discover_tests(sim_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)
