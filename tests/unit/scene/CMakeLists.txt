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
