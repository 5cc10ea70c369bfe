find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)  # the segmentation test's reference
add_executable(perception_tests test_incorporation.cpp test_recognition.cpp test_canonize.cpp)
target_link_libraries(perception_tests PRIVATE affordflow::perception_algorithms affordflow::sim
                                               ${OpenCV_LIBS} GTest::gtest_main affordflow_warnings)
# Recognition trains on views the simulator renders (recognition_training.h, sim/nodes).
target_link_libraries(perception_tests PRIVATE affordflow_sim_nodes)
target_include_directories(perception_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
gtest_discover_tests(perception_tests WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)
