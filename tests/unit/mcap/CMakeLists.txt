# MCAP recording and replay (issue 7).
add_executable(mcap_format_tests test_format.cpp)
target_link_libraries(mcap_format_tests PRIVATE affordflow::mcap GTest::gtest_main affordflow_warnings)
gtest_discover_tests(mcap_format_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)
