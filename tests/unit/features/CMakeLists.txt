# Functional features: algorithms against references and hand-derived values, nodes through the
# single-node harness.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

add_executable(feature_tests
  test_feature_nodes.cpp
  test_neighbour_search.cpp
  test_normals.cpp
  test_omsegi.cpp
  test_scaler_augment.cpp
  test_shape2d.cpp
)
target_include_directories(feature_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(feature_tests PRIVATE affordflow::features_algorithms affordflow::all_nodes
                                            ${OpenCV_LIBS} GTest::gtest_main affordflow_warnings)
gtest_discover_tests(feature_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 120 DISCOVERY_TIMEOUT 60)

# The CLI end to end (lengths, closed forms, exit codes and messages).
add_test(NAME features_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/features_cli_test.sh $<TARGET_FILE:affordflow>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(features_cli PROPERTIES TIMEOUT 120)
