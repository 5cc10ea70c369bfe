# Scene perception against the simulator's truth: the test scenes are rendered by its head
# camera, and the saved maps are read back with OctoMap itself.
find_package(octomap REQUIRED)
add_executable(scene_tests test_scene_map.cpp)
target_include_directories(scene_tests SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(scene_tests PRIVATE affordflow::scene_algorithms affordflow::sim
                                          affordflow::all_nodes ${OCTOMAP_LIBRARIES}
                                          GTest::gtest_main affordflow_warnings)
gtest_discover_tests(scene_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)

# The shipped scene-map graph end to end (10 scenes, a few seconds).
add_test(NAME scene_map_graph
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scene_map_graph_test.sh $<TARGET_FILE:affordflow>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(scene_map_graph PROPERTIES TIMEOUT 120)
