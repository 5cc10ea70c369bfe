add_executable(perception_tests test_incorporation.cpp)
target_link_libraries(perception_tests PRIVATE affordflow_perception_algorithms affordflow::sim
                                               GTest::gtest_main affordflow_warnings)
gtest_discover_tests(perception_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)
